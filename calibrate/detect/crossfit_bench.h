// The cross-fit accuracy experiment shared by bench/bench_crossfit.cpp and its test
// (tests/calibrate/test_crossfit.cpp): rendered line-grid crosses with ground truth,
// zc::fit_cross and cv::cornerSubPix started from the same perturbed points.
#pragma once

namespace zc {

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

} // namespace zc
