// Blunder detection by data snooping (Baarda) with a family-wise error rate.
//
// After each adjustment every coordinate's normalised residual w = v sqrt(weight) /
// (sigma0 sqrt(r_k)) is computed (r_k its redundancy number, adjustment.h); sigma0 is the
// a-posteriori estimate, so the test also works when the observations carry no sigma or
// wrong ones (with sigmas it is Pope's tau form of the test).
//
// The critical value: by default from a family-wise error rate alpha (0.001) over all the
// tests of the adjustment (n = 2 x points, one per coordinate), by Sidak's correction: each
// test at alpha' = 1 - (1 - alpha)^(1/n), two-sided, critical = Phi^-1(1 - alpha'/2) (3.29
// for n = 1, 5.476 for n = 23,040). Clean data then loses a point with probability alpha.
// SnoopingOptions::critical > 0 gives a per-test value instead.
//
// Removal in batches with a re-test: each round removes, in every image, the one point whose
// largest |w| is the image's largest and above the critical value (a blunder inflates the
// residuals of its own image's points most, so one per image per round keeps good points);
// then the adjustment is repeated from the current estimate and every point re-tested, until
// no |w| exceeds the critical value.
#pragma once

#include "adjust/adjustment.h"

namespace zc::adjust {

struct RemovedPoint {
    std::string image;
    std::string point;
    int line = 0;                                 // in the source file, 0 if none
    double w = 0;                                 // its largest |w| when removed
    Eigen::Vector2d residual = Eigen::Vector2d::Zero(); // px, when removed
    int round = 0;                                // 1-based removal round
};

struct SnoopingOptions {
    double alpha = 0.001; // family-wise error rate over all tests, in (0, 1)
    double critical = 0;  // > 0: this per-test critical value instead of alpha's
    // At most this fraction of the points is removed (a model error, not blunders, beyond it).
    double max_fraction = 0.2;
    // An image keeps at least this many points (its pose stays determined).
    size_t min_points_per_image = 6;
};

struct SnoopingResult {
    Result result;                     // the final adjustment, on the cleaned problem
    Result first;                      // the adjustment of all observations (before removals)
    Problem cleaned;                   // the problem without the removed points
    std::vector<RemovedPoint> removed; // in removal order
    double critical = 0;               // the critical value used
    int tests = 0;                     // n, coordinates tested (first adjustment's equations)
    bool family_wise = true;           // critical from alpha (else given)
    double alpha = 0;                  // family-wise rate (when family_wise)
    int rounds = 0;                    // adjustments after the first
};

// Two-sided critical value of the standard normal for a family-wise error rate `alpha` in
// (0, 1) over `tests` >= 1 independent tests (Sidak). Throws std::invalid_argument otherwise.
double family_wise_critical(double alpha, int tests);

// Adjusts `problem` with data snooping. Errors as adjust(); InputError for options out of
// range (alpha not in (0, 1), critical not finite).
SnoopingResult adjust_with_data_snooping(const Problem &problem, const Parameters &initial, const Options &options,
                                         const SnoopingOptions &snooping = {});

// The same, from `first`: the adjustment of `problem` (every point, with statistics) already
// done with these options, as adjust_with_data_snooping would do it first (adjust/robust.cpp:
// when no point needs holding back, its least squares is that adjustment). Throws
// std::invalid_argument when `first` has no statistics for every point of `problem`.
SnoopingResult data_snooping_from(const Problem &problem, Result first, const Options &options,
                                  const SnoopingOptions &snooping = {});

} // namespace zc::adjust
