// The cross-fit accuracy experiment shared by bench/bench_crossfit.cpp and its test
// (tests/calibrate/test_crossfit.cpp): rendered line-grid crosses with ground truth,
// zc::fit_cross and cv::cornerSubPix started from the same perturbed points.
#pragma once

#include "target/target.h"

namespace zc {

// The white-on-black line grid of the cross-fit experiments: rows x cols crossings, spacing
// 20 mm, lines 1 mm (make_target's grid, its centre dot included).
Target cross_fit_grid(int rows, int cols);

struct CrossBenchResult {
    int points = 0, failed_fit = 0;
    double rms_fit = 0, max_fit = 0, rms_cv = 0, max_cv = 0; // px, against the truth
    double ns_fit = 0, ns_cv = 0;                           // per point
    double mean_sigma = 0;                                  // px, fit_cross's own estimate
};

// `scenes` random views (320 x 240, f = 800 px, a1 = 0.01, 300 mm away, tilted up to 29
// degrees) of a white-on-black line grid (spacing 20 mm = about 53 px, so that a 31 x 31
// window holds one cross; lines 1 mm = about 2.7 px), blur 0.8 px, noise 2
// supersample 6, grey levels; start points = truth + uniform +-0.7 px per axis (a coarse detector's error).
CrossBenchResult run_cross_benchmark(int scenes, unsigned seed);

// The fit's reported sigma against its actual error. `crosses` single crosses (96 x 96 px,
// lines 1 mm = 2.7 px, 300 mm away at f = 800 px, random tilt up to 0.4 rad, roll and
// sub-pixel position), each rendered once noise-free with 12 x 12 samples per pixel (the
// renderer's own sampling error then ~0.001 px, below what is measured; at the 6 x 6 of
// run_cross_benchmark it is ~0.003 px, which is most of the gap between the reported sigma
// and the error against the truth seen there), blurred by `blur` px, then captured with
// `realisations` independent noise draws of `noise` grey levels (8-bit). Every fit starts
// 0.5 px off the truth.
struct SigmaCheck {
    int fits = 0, failed = 0;
    double rms_error_x = 0, rms_error_y = 0; // px, fitted centre - truth, over all fits
    double rms_sigma_x = 0, rms_sigma_y = 0; // px, sqrt(mean sigma^2) of the fits' own estimates
    double rms_z = 0;                        // RMS of error / sigma over both axes (1 if calibrated)
};
SigmaCheck run_sigma_check(int crosses, int realisations, double blur, double noise, unsigned seed);

} // namespace zc
