// The report's figures as gnuplot scripts (gnuplot.h renders them). Each function returns the
// figures it can draw from what it is given; what it cannot draw (an input missing, nothing to
// show) it says in `notes`, so the report lists it instead of leaving a figure out silently.
// Pixels in o-xy (origin lower-left, y up: gnuplot's own orientation), world in mm.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "adjust/principal_point.h"
#include "report/inputs.h"

namespace zc::report {

struct FigureSpec {
    std::string key;     // short id, e.g. "residual-vectors"
    std::string title;   // one line
    std::string caption; // what it shows and how to read it
    std::string body;    // gnuplot commands
    int width = 960, height = 480; // px
};

// Single setting: residual vectors per image and rms per image (need the observations for the
// positions), the residual distribution with the removed blunders, the distortion maps and
// its radial profile, the correlation matrix of the intrinsics, sigma per parameter, the
// camera positions around the target.
std::vector<FigureSpec> setting_figures(const Result &result, const std::vector<Observation> *observations,
                                        std::vector<std::string> *notes);

// Zoom lens: intrinsics and distortion terms against zoom for each focus (sigma bars), the
// table's surface per channel with the leave-one-out errors at the nodes, and the principal
// point by zooming (lines and error ellipse). Any input may be absent (nullptr).
struct ZoomInputs {
    const table::Grid *grid = nullptr;
    const TableInput *table = nullptr;
    const PrincipalPointResult *pp = nullptr;
    const std::vector<Observation> *zoom_observations = nullptr;
    std::string zoom_observations_path;
    double width = 0, height = 0; // image size for the principal-point frame, px (0: unknown)
};
std::vector<FigureSpec> zoom_figures(const ZoomInputs &in, std::vector<std::string> *notes);

// The 1-2-5 number nearest below `v` (> 0): the scales of vector plots.
double nice_below(double v);

// Basename of a path (after the last '/').
std::string base_name(const std::string &path);

} // namespace zc::report
