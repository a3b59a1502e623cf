#include "simulate/plot.h"

#include "io/output_file.h"
#include "report/gnuplot.h"

namespace zc::simulate {

void plot_png(const std::string &path, const std::string &title, const std::string &xlabel, const std::string &ylabel,
              const std::vector<double> &xs, const std::vector<Series> &series, bool log_y)
{
    std::vector<report::Series> s;
    for (const auto &se : series)
        s.push_back({se.name, xs, se.y, {}});
    const std::string png = report::render(report::line_plot(title, xlabel, ylabel, s, log_y), 720, 480,
                                           report::Format::png);
    io::write_file_atomic(path, png);
}

} // namespace zc::simulate
