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
    std::printf("  mean reported sigma %.4f px (fit's covariance) vs RMS error per axis %.4f px: ratio %.2f\n"
                "    (this includes the renderer's 6 x 6 sampling error, ~0.003 px)\n",
                r.mean_sigma, r.rms_fit / std::sqrt(2.0), r.rms_fit / std::sqrt(2.0) / r.mean_sigma);
    zc::SigmaCheck s = zc::run_sigma_check(20, 20, 0.8, 2, 1);
    std::printf("sigma check: %d fits of single crosses rendered 12 x 12, 20 noise draws each (blur 0.8, noise 2)\n"
                "  RMS error x %.4f y %.4f px, RMS reported sigma x %.4f y %.4f px, error/sigma %.2f %.2f, z RMS %.2f\n",
                s.fits - s.failed, s.rms_error_x, s.rms_error_y, s.rms_sigma_x, s.rms_sigma_y,
                s.rms_error_x / s.rms_sigma_x, s.rms_error_y / s.rms_sigma_y, s.rms_z);
    return 0;
}
