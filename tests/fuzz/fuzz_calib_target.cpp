// libFuzzer harness: TARGET.yaml parsing (target/target.h, through OpenCV's FileStorage and
// zoomcal's validation). Any input must give a Target or a zc::InputError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cli/command.h"
#include "target/target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    try {
        zc::Target t = zc::parse_target(std::string(reinterpret_cast<const char *>(data), size), "fuzz.yaml");
        if (t.points.empty())
            __builtin_trap(); // every valid target has control points
    } catch (const zc::InputError &) {
    }
    return 0;
}
