// Sub-pixel cross localization, paper section 5.2 (Peuchot's model, eq. 17).
//
// Around an approximate crossing of two bright lines on a dark background the grey levels
// are fitted, by Levenberg-Marquardt over a (2n+1)^2 window, with
//
//   F(x, y) = a + b x + c y + d1^2 exp(-e1^2 (x cos t1 + y sin t1 + l1)^2)
//                           + d2^2 exp(-e2^2 (x cos t2 + y sin t2 + l2)^2)          (eq. 17)
//
// V = (a, b, c, d1, e1, l1, t1, d2, e2, l2, t2), x, y local pixel offsets (o-xy, y up) from
// the window's centre pixel. The pixels within `exclude_radius` of the start point are left
// out: where the branches overlap the image saturates at one line's brightness while the
// model adds both. The centre is the intersection of the two branch lines
// (x cos ti + y sin ti + li = 0), its covariance sigma0^2 * G C G' with C = (J'J)^-1 of the
// fit, sigma0^2 = SSR / (m - 11) and G the derivative of the intersection wrt (l1, t1, l2, t2).
// Measured against rendered truth (run_sigma_check, blur 0.8 px, noise 2 grey levels) the
// actual error is 0.74-1.05 (mean ~0.85) of this sigma: SSR also holds the model's misfit,
// so the sigma errs on the safe side; more so on sharper images (blur 0.6 px: ~0.6).
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace zc {

struct CrossFitOptions {
    int half_window = 15;        // n: window (2n+1)^2 pixels (paper: 31 x 31)
    double exclude_radius = 0;   // px; 0 = automatic: 1.5 x the branches' half-maximum width
                                 // / sin(angle between the branches), in [2, n/2]
    int max_iterations = 100;
};

struct CrossFit {
    bool ok = false;
    std::string why;              // reason when !ok
    double x = 0, y = 0;          // centre, o-xy pixels
    double sigma_x = 0, sigma_y = 0;
    double sigma = 0;             // sqrt((sigma_x^2 + sigma_y^2) / 2), px: the observation's sigma
    double rms_residual = 0;      // grey levels
    double params[11] = {};       // V at the solution (t in radians)
    int iterations = 0;
    int pixels = 0;               // pixels used
};

// Fits eq. 17 around the start point (x0, y0) (o-xy) of `image` (CV_8U, CV_16U (read as
// 1/256 grey levels) or CV_64F; one channel; stored top row first). Returns ok = false with
// a reason (never throws, never NaN) when the window leaves the image, the branches cannot
// be found, the fit does not converge, the lines are nearly parallel or too faint, or the
// centre moves more than n/2 from the start point.
CrossFit fit_cross(const cv::Mat &image, double x0, double y0, const CrossFitOptions &options = {});

// The window as grey levels (CV_64F, (2n+1)^2, top row first) around pixel (col, row), or an
// empty Mat when it leaves the image. Shared by the fits of this folder.
cv::Mat grey_window(const cv::Mat &image, int col, int row, int n);

} // namespace zc
