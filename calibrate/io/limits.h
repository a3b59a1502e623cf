// Limits on what the host tool reads, so a hostile or mistaken input is refused with a clear
// message instead of exhausting memory or time. The defaults are far above real use (a
// calibration has thousands of observations, a zoom grid hundreds of nodes, a camera tens of
// megapixels); each can be raised on any subcommand's command line (main.cpp):
//   --max-input-bytes N   size of one input file (default 1 GiB)
//   --max-line-bytes N    one CSV record (default 1 MiB)
//   --max-records N       CSV records of one file, observations included (default 10 000 000)
//   --max-images N        images of one observation file (default 100 000)
//   --max-grid-nodes N    zoom x focus settings of one GRID.csv (default 1 000 000)
//   --max-image-pixels N  width x height of one image, read from its header before decoding
//                         (default 200 000 000: 14142 x 14142)
#pragma once

#include <cstddef>
#include <string>

namespace zc::io {

struct InputLimits {
    size_t max_input_bytes = size_t(1) << 30;
    size_t max_line_bytes = size_t(1) << 20;
    size_t max_records = 10000000;
    size_t max_images = 100000;
    size_t max_grid_nodes = 1000000;
    size_t max_image_pixels = 200000000;
};

// The limits in force (process-wide, set once by main before the subcommand runs).
InputLimits &input_limits();

// Removes the --max-* options above from argv (argv[0] kept) and sets input_limits(); returns
// the new argc. Throws zc::UsageError for a malformed or non-positive value.
int take_limit_options(int argc, char **argv);

// Reads a whole regular file of at most limits.max_input_bytes. InputError naming the path for
// a missing file, a directory or other non-regular file ("is a directory", "is not a regular
// file"), a read error, or a file over the limit (with the option that raises it).
// When `text`, a NUL byte (binary data, /dev/zero) is refused as soon as it is read.
std::string read_file_bounded(const std::string &path, bool text, const InputLimits &limits = input_limits());

} // namespace zc::io
