// Blunder detection by data snooping (Baarda): after each adjustment every coordinate's
// normalised residual w = v sqrt(weight) / (sigma0 sqrt(r_k)) is computed (r_k its redundancy
// number, adjustment.h); the observed point with the largest |w| above the critical value
// (3.29 by default: two-sided 0.1 % of the standard normal) is removed and the adjustment
// repeated from the current estimate, until no |w| exceeds the critical value.
// sigma0 is the a-posteriori estimate (so the test also works when the observations carry no
// sigma; with sigmas it is Pope's tau form of the test).
#pragma once

#include "adjust/adjustment.h"

namespace zc::adjust {

struct RemovedPoint {
    std::string image;
    std::string point;
    int line = 0;                                 // in the source file, 0 if none
    double w = 0;                                 // its largest |w| when removed
    Eigen::Vector2d residual = Eigen::Vector2d::Zero(); // px, when removed
};

struct SnoopingOptions {
    double critical = 3.29;
    // At most this fraction of the points is removed (a model error, not blunders, beyond it).
    double max_fraction = 0.2;
    // An image keeps at least this many points (its pose stays determined).
    size_t min_points_per_image = 6;
};

struct SnoopingResult {
    Result result;                     // the final adjustment, on the cleaned problem
    Problem cleaned;                   // the problem without the removed points
    std::vector<RemovedPoint> removed; // in removal order
};

// Adjusts `problem` with data snooping. Errors as adjust().
SnoopingResult adjust_with_data_snooping(const Problem &problem, const Parameters &initial, const Options &options,
                                         const SnoopingOptions &snooping = {});

} // namespace zc::adjust
