// libFuzzer harness for the observations CSV parser (calibrate/io/observations.h) and the
// adjustment's input checks on what it accepts: any bytes must give either observations or
// a zc::InputError, never a crash, a hang or another exception.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "adjust/adjustment.h"
#include "adjust/from_observations.h"
#include "io/observations.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const std::string text(reinterpret_cast<const char *>(data), size);
    try {
        std::vector<zc::Observation> obs = zc::parse_observations(text, "fuzz.csv");
        // Round trip: what was accepted formats and parses back to the same values.
        std::vector<zc::Observation> again = zc::parse_observations(zc::format_observations(obs), "fuzz2.csv");
        if (again.size() != obs.size())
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
