// Image files without OpenCV's imgcodecs: PNG through libpng, JPEG through libjpeg-turbo, PGM by
// hand. OpenCV's codec module as Debian builds it loads about 120 shared libraries (GDAL and its
// chain) and costs ~200 ms of start-up in every zoomcal command; these two small, well-kept
// libraries do what zoomcal needs.
//
// Images come back as OpenCV matrices in file order (top row first, as stored); the paper's
// o-xy frame (y up) is applied by the callers. Errors throw zc::InputError naming the file and
// what is wrong; the pixel count is checked from the header before any pixel is decoded.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace zc::io {

// What a file's header says, read without decoding pixels.
struct ImageHeader {
    std::string format; // "png", "jpeg" or "pgm"
    int width = 0, height = 0;
    int bit_depth = 8; // 8 or 16 after decoding (PNG's 1/2/4-bit grey expands to 8)
    int channels = 1;  // in the file (1 grey, 2 grey+alpha, 3 colour, 4 colour+alpha)
};

// Default bound on width x height: 250 megapixels, 2.5x the largest machine-vision sensors
// (~100 Mpx; this project's cameras are 0.3-8 Mpx), so that a forged or mistaken header (a blank
// 20000 x 20000 PNG) is refused in microseconds instead of taking seconds and gigabytes.
constexpr uint64_t kDefaultMaxImagePixels = 250000000ull;

// The header of a PNG, JPEG or PGM file. Throws InputError: missing/unreadable file, unknown
// format, truncated or corrupt header.
ImageHeader read_image_header(const std::string &path);

// The image as one grey channel, CV_8U or CV_16U as stored (colour files converted to grey with
// OpenCV's weights, 0.299 R + 0.587 G + 0.114 B; alpha dropped). Throws InputError for a file that
// is missing, not PNG/JPEG/PGM, truncated or corrupt, or larger than `max_pixels`.
cv::Mat read_grey_image(const std::string &path, uint64_t max_pixels = kDefaultMaxImagePixels);

// The same from the bytes of a file already in memory; `path` names it in messages.
ImageHeader image_header_of(const std::string &bytes, const std::string &path);
cv::Mat decode_grey_image(const std::string &bytes, const std::string &path,
                          uint64_t max_pixels = kDefaultMaxImagePixels);

// PNG bytes of a CV_8UC1, CV_8UC3 (BGR, OpenCV's order) or CV_16UC1 matrix, top row first.
// Throws InputError (naming `what`) for other types or an encoder failure.
std::string encode_png(const cv::Mat &image, const std::string &what = "image");

// The bytes of `image` as a PNG or binary PGM file, chosen by the extension of `path` (as
// write_image below, which writes them atomically).
std::string encode_image(const std::string &path, const cv::Mat &image);

// Writes `image` atomically (io/output_file.h) as PNG (".png") or binary PGM (".pgm", 8 or 16 bit,
// grey only), chosen by the extension of `path`. Throws InputError for another extension, an
// unsupported matrix type or a write error, leaving any previous file untouched.
void write_image(const std::string &path, const cv::Mat &image);

} // namespace zc::io
