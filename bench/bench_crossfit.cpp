// Cross localization (paper section 5.2): Peuchot's model fitted by Levenberg-Marquardt
// (zc::fit_cross) against cv::cornerSubPix, started from the same points on the same rendered
// images (blur sigma 0.8 px, noise sigma 2 grey levels, no jitter), errors against the
// renderer's ground truth. Prints RMS errors, their ratio and ns per point.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/imgproc.hpp>

#include "detect/crossfit_bench.h"

int main()
{
    zc::CrossBenchResult r = zc::run_cross_benchmark(8, 12345);
    std::printf("cross fit on %d rendered crosses (blur 0.8 px, noise 2 grey levels, 31x31 window)\n", r.points);
    std::printf("  zoomcal fit_cross (eq. 17, LM)   RMS error %.4f px   max %.4f px   %9.0f ns/point   (%d failed)\n",
                r.rms_fit, r.max_fit, r.ns_fit, r.failed_fit);
    std::printf("  cv::cornerSubPix                 RMS error %.4f px   max %.4f px   %9.0f ns/point\n", r.rms_cv,
                r.max_cv, r.ns_cv);
    std::printf("  error ratio cornerSubPix / fit_cross = %.1f   time ratio fit_cross / cornerSubPix = %.1f\n",
                r.rms_cv / r.rms_fit, r.ns_fit / r.ns_cv);
    std::printf("  mean reported sigma %.4f px (fit's covariance)\n", r.mean_sigma);
    return 0;
}
