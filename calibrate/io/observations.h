// Observations: the CSV that `zoomcal detect` writes and `zoomcal calibrate` reads.
//
//   image,point,X,Y,Z,x,y[,sigma]
//
// image: an image's name (any text without commas); point: the control point's id (text,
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

// Parses CSV text. `source` names the input in error messages. Throws zc::InputError naming
// source, line and column for: a missing or wrong header, a wrong number of fields, a
// non-numeric or non-finite number, sigma <= 0, an empty image or point, a point id
// repeated within one image.
std::vector<Observation> parse_observations(const std::string &text, const std::string &source);

// Reads a file with parse_observations; an unreadable file is an InputError naming it.
std::vector<Observation> read_observations(const std::string &path);

// Writes the CSV (with the sigma column when any observation has sigma > 0), numbers with
// enough digits to round-trip. Throws zc::InputError when the file cannot be written.
void write_observations(const std::string &path, const std::vector<Observation> &obs);
std::string format_observations(const std::vector<Observation> &obs);

// Reads a whole file; InputError naming the path when it cannot.
std::string read_text_file(const std::string &path);

} // namespace zc
