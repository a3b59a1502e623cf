// Line plots as PNG (cv::imwrite), for the sweeps of Figs. 6-7: one panel, linear axes with
// ticks, one coloured polyline with markers per series and a legend.
#pragma once

#include <string>
#include <vector>

namespace zc::simulate {

struct Series {
    std::string name;
    std::vector<double> y;
};

// Writes a 720 x 480 PNG at `path`. xs and every series' y have the same length (>= 1).
// Throws zc::InputError when the file cannot be written.
void plot_png(const std::string &path, const std::string &title, const std::string &xlabel, const std::string &ylabel,
              const std::vector<double> &xs, const std::vector<Series> &series);

} // namespace zc::simulate
