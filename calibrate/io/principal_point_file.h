// PP.yaml, as `zoomcal principal-point --output` writes it (docs/formats.md): the principal point
// read back for `grid --principal-point`, so it is never copied
// by hand.
#pragma once

#include <string>

namespace zc::io {

struct PrincipalPointFile {
    double x0 = 0, y0 = 0;             // o-xy pixels
    double sigma_x0 = 0, sigma_y0 = 0; // px; 0 when the file has none
};

// Reads the top-level `x0:`, `y0:` (required) and `sigma_x0:`, `sigma_y0:` (optional) lines of
// PP.yaml with a strict line reader (not OpenCV's YAML parser, which can loop on malformed
// input). Throws zc::InputError naming the file, the line and the key for a missing, repeated or
// non-finite value.
PrincipalPointFile read_principal_point_file(const std::string &path);

} // namespace zc::io
