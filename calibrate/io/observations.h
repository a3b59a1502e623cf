// Observations: the CSV that `zoomcal detect` writes and `zoomcal calibrate` reads.
//
//   # image_size: 640x480          (optional: the images' size in pixels, written by detect)
//   image,point,X,Y,Z,x,y[,sigma]
//
// The file is CSV by RFC 4180 (io/csv.h: quoted fields, CRLF, a BOM, '#' comment lines).
// image: an image's name (any text; quoted when it holds a comma, quote or newline); point: the control point's id (text,
// unique within an image); X, Y, Z: world coordinates, mm; x, y: observed pixel in the
// paper's o-xy system (origin lower-left, y up); sigma: the observation's standard
// deviation in pixels (> 0), optional: absent column or empty cell means "unknown".
#pragma once

#include <string>
#include <vector>

namespace zc {

struct Observation {
    std::string image;
    std::string point;
    double X = 0, Y = 0, Z = 0; // world, mm
    double x = 0, y = 0;        // observed pixel, o-xy
    double sigma = 0;           // px; 0 when unknown
    int line = 0;               // 1-based line in the source file (0 if not read from one)
};

// The observations of one file and the image size of its "# image_size: WxH" comment
// (0 x 0 when the file has none: files written before detect recorded it).
struct ObservationSet {
    std::vector<Observation> observations;
    int image_width = 0, image_height = 0; // px; 0 = unknown
};

// Parses CSV text. `source` names the input in error messages. Throws zc::InputError naming
// source, line and column for: a missing or wrong header, a wrong number of fields, a
// non-numeric or non-finite number, sigma <= 0, an empty image or point, a point id
// repeated within one image.
// Also refused: more images than io::input_limits().max_images, the CSV limits (io/csv.h), a
// malformed or contradictory image_size comment, a sigma whose weight 1/sigma^2 is not finite.
// A large file (256 KiB and more, no quoted field, the header in its first half, two cores or
// more) is read in two parts at once, the second from a line's beginning near the middle: the
// same observations, limits and first error as one reading from the top.
ObservationSet parse_observation_set(const std::string &text, const std::string &source);
// Whether parse_observation_set reads `text` in two parts (above).
bool observations_read_in_parts(const std::string &text);
std::vector<Observation> parse_observations(const std::string &text, const std::string &source);

// Reads a file with parse_observation_set (bounded by io::input_limits()); an unreadable file,
// a directory or binary data is an InputError naming it.
ObservationSet read_observation_set(const std::string &path);
std::vector<Observation> read_observations(const std::string &path);

// Writes the CSV (with the sigma column when any observation has sigma > 0; the image_size
// comment when both are > 0), numbers with enough digits to round-trip, names quoted as needed.
// Atomic (io/output_file.h); throws zc::InputError naming the file when it cannot be written.
void write_observations(const std::string &path, const std::vector<Observation> &obs, int image_width = 0,
                        int image_height = 0);
std::string format_observations(const std::vector<Observation> &obs, int image_width = 0, int image_height = 0);

// Reads a whole file (any bytes) within io::input_limits(); InputError naming the path when it
// cannot (io::read_file_bounded).
std::string read_text_file(const std::string &path);

} // namespace zc
