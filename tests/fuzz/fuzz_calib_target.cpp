// libFuzzer harness: TARGET.yaml parsing (target/target.h: zoomcal's line parser and the
// target's validation). Any input must give a Target or a zc::InputError, nothing else; the
// corpus keeps the inputs on which OpenCV's YAML reader, used before, threw std::length_error
// or looped forever.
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
