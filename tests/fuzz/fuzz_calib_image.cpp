// libFuzzer harness: image files (io/image_codec.h: libpng, libjpeg-turbo, PGM by hand). Any input
// must give a grey image whose size its header announced, or a zc::InputError; the pixel limit is
// set low so that a forged header cannot make the fuzzer allocate gigabytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cli/command.h"
#include "io/image_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const std::string bytes(reinterpret_cast<const char *>(data), size);
    try {
        const zc::io::ImageHeader h = zc::io::image_header_of(bytes, "fuzz.img");
        const cv::Mat m = zc::io::decode_grey_image(bytes, "fuzz.img", 1 << 22);
        if (m.cols != h.width || m.rows != h.height || m.channels() != 1)
            __builtin_trap();
    } catch (const zc::InputError &) {
    }
    return 0;
}
