// Line plots of the sweeps of Figs. 6-7 as PNG, drawn by gnuplot through the report's plotting
// code (report/gnuplot.h): nice ticks, labelled axes, series told apart by marker and dash as
// well as colour, the key outside the frame.
#pragma once

#include <string>
#include <vector>

namespace zc::simulate {

struct Series {
    std::string name;
    std::vector<double> y;
};

// Writes a 720 x 480 PNG at `path` (atomically). xs and every series' y have the same length
// (>= 1). `log_y` draws y on a logarithmic axis (positive values). Throws zc::InputError when
// gnuplot is missing or fails, or the file cannot be written.
void plot_png(const std::string &path, const std::string &title, const std::string &xlabel, const std::string &ylabel,
              const std::vector<double> &xs, const std::vector<Series> &series, bool log_y = false);

} // namespace zc::simulate
