// Figures drawn by gnuplot (the plotting program mrcal uses), driven from C++: a figure is a
// gnuplot script with its data inline (datablocks), run by the `gnuplot` program found on PATH,
// rendered to SVG (for the HTML report and `simulate`) or PNG (pngcairo).
//
// Every figure uses the same style: the Okabe-Ito colours, and series told apart by point
// type and dash pattern as well as by colour (line types 1..8 below), labels in plain text
// (no enhanced-text markup, so names like a_1 print as written), and axes whose ticks come
// from nice_ticks.
#pragma once

#include <string>
#include <vector>

#include "report/ticks.h"

namespace zc::report {

// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

// Throws zc::InputError with what to install when gnuplot is not on PATH; `what` names the
// command that needs it ("zoomcal report").
void require_gnuplot(const std::string &what);

enum class Format { svg, png };

// Runs `body` (gnuplot commands: no terminal or output settings) at width x height pixels
// and returns the file it rendered (SVG text or PNG bytes). The style above is set before
// `body`. Throws zc::InputError when gnuplot is missing, fails, or prints a warning (a figure
// with a warning is a figure with something silently dropped).
std::string render(const std::string &body, int width, int height, Format format);

// An SVG from render() made fit to sit inline in HTML with others: the XML prolog removed,
// every id and reference prefixed with `prefix` (so the figures' ids do not collide), and
// scaled by CSS (width 100 %, aspect kept).
std::string inline_svg(const std::string &svg, const std::string &prefix);

// "reset" and the style again (not the line types, which reset keeps): starts a multiplot panel.
std::string panel_reset();

// A gnuplot string literal of `text` (single-quoted; a quote doubled).
std::string quote(const std::string &text);

// A number as gnuplot data: %.10g; NaN and infinities as "NaN" (gnuplot skips the point).
std::string num(double v);

// "$name << EOD ... EOD" with one row per line (columns separated by spaces).
std::string datablock(const std::string &name, const std::vector<std::vector<double>> &rows);

// Commands for one axis ('x', 'y', 'x2', 'cb'): range and ticks from nice_ticks(lo, hi,
// max_ticks), the label with its unit, e.g. "zoom (motor counts)".
std::string axis(const std::string &which, double lo, double hi, const std::string &label, int max_ticks = 6);

// The same with a given range (e.g. from nice_ticks, or an image's 0..width).
std::string axis_ticks(const std::string &which, const Ticks &t, const std::string &label);

// A line plot's data: one series per name, y (and optional sigma bars) at xs.
struct Series {
    std::string name;
    std::vector<double> x, y;
    std::vector<double> sigma; // empty, or one per point: error bars +- sigma
};

// Commands of a whole line plot (axes, key above the frame, one line type per
// series, error bars where given). `log_y` uses a logarithmic y axis (positive data).
std::string line_plot(const std::string &title, const std::string &xlabel, const std::string &ylabel,
                      const std::vector<Series> &series, bool log_y = false, const std::string &block = "$s");

} // namespace zc::report
