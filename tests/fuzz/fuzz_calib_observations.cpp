// libFuzzer harness for the observations CSV parser (calibrate/io/observations.h) and the
// adjustment's input checks on what it accepts: any bytes must give either observations or
// a zc::InputError, never a crash, a hang or another exception.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "adjust/adjustment.h"
#include "adjust/from_observations.h"
#include "io/limits.h"
#include "io/observations.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const std::string text(reinterpret_cast<const char *>(data), size);
    // The limits in force, lowered so that they are reached by inputs of the fuzzer's size.
    zc::io::InputLimits &lim = zc::io::input_limits();
    lim.max_input_bytes = 1 << 16;
    lim.max_line_bytes = 512;
    lim.max_records = 200;
    lim.max_images = 20;
    try {
        zc::ObservationSet set = zc::parse_observation_set(text, "fuzz.csv");
        const std::vector<zc::Observation> &obs = set.observations;
        // Round trip (RFC 4180 quoting of any name, the image_size comment): what was accepted
        // formats and parses back to the same values.
        lim.max_line_bytes = 1 << 16;
        zc::ObservationSet again_set = zc::parse_observation_set(
            zc::format_observations(obs, set.image_width, set.image_height), "fuzz2.csv");
        const std::vector<zc::Observation> &again = again_set.observations;
        if (again.size() != obs.size() || again_set.image_width != set.image_width ||
            again_set.image_height != set.image_height)
            std::abort();
        for (size_t k = 0; k < obs.size(); k++)
            if (again[k].image != obs[k].image || again[k].point != obs[k].point || again[k].x != obs[k].x ||
                again[k].y != obs[k].y || again[k].X != obs[k].X)
                std::abort();
        zc::adjust::Problem p = zc::adjust::problem_from_observations(obs, "fuzz.csv", 200);
        zc::adjust::validate(p, zc::adjust::Options());
    } catch (const zc::InputError &) {
    }
    return 0;
}
