// libFuzzer harness for the YAML files zoomcal reads with OpenCV's FileStorage (io/yaml_read.h):
// RESULT.yaml as `zoomcal export` (exporting::read_result_export) and `zoomcal report`
// (report::read_result) read it, and an OpenCV or ROS calibration as `zoomcal calibrate
// --initial` reads it (exporting::read_initial_camera, YAML or XML). Any bytes must give a
// result or a zc::InputError, never a crash, a hang or another exception. The readers take a
// path: the input goes to a file of this process first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli/command.h"
#include "export/camera_export.h"
#include "export/read_initial.h"
#include "io/limits.h"
#include "report/inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const std::string path = "/tmp/zc_fuzz_yaml_" + std::to_string(getpid()) + ".yaml";
    zc::io::input_limits().max_input_bytes = 1 << 16;
    FILE *f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0)
        std::abort();
    try {
        (void)zc::exporting::read_result_export(path);
    } catch (const zc::InputError &) {
    }
    try {
        (void)zc::report::read_result(path);
    } catch (const zc::InputError &) {
    }
    try {
        (void)zc::exporting::read_initial_camera(path);
    } catch (const zc::InputError &) {
    }
    return 0;
}
