// The adjustment's result in OpenCV's model and conventions.
//
// Frames: OpenCV's pixel origin is the top-left pixel's centre with v down and its camera
// looks along +z, so R_cv = diag(1, -1, -1) R, t_cv = -R_cv T (mm), rvec = Rodrigues(R_cv),
// cx = x0, cy = (H - 1) - y0, and an observed o-xy pixel (x, y) is (u, v) = (x, (H - 1) - y).
//
// OpenCV's distortion maps ideal to observed, ours observed to ideal: they are different
// functions, so converting one into the other is only a starting point. to_opencv() gives
// that conversion (k1, k2, p1, p2, k3 by linear least squares over a grid of observed
// pixels covering the image, K and the poses converted exactly). adjust_opencv() is the
// export: OpenCV's own model adjusted to the same observations (converted to OpenCV's frame)
// from the converted values: cv::calibrateCamera's least squares (unweighted reprojection
// error, cv::projectPoints' model and Jacobians), solved by Levenberg-Marquardt with the
// poses eliminated per view, as fast as zoomcal's own adjustment (calibrateCamera's own
// solver takes an SVD of every parameter at once: seconds at 80 views),
// with 5 coefficients, or the rational model's 8 where the 5 cannot follow zoomcal's fit to
// OpenCvModel::kFollowPx (rms, at the observed points and over the image) and the 8 follow
// it better by more than 10 %.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "adjust/initial.h"

namespace zc::adjust {

struct OpenCvModel {
    static constexpr double kFollowPx = 0.02; // the export must follow zoomcal's fit this closely

    Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity(); // [fx 0 cx; 0 fy cy; 0 0 1], px
    // k1 k2 p1 p2 k3 (plumb_bob, LENSMODEL_OPENCV5) or k1 k2 p1 p2 k3 k4 k5 k6 (rational).
    Eigen::VectorXd distortion = Eigen::VectorXd::Zero(5);
    std::vector<Eigen::Vector3d> rvecs, tvecs; // per image, in the problem's order; tvec in mm

    // The conversion (to_opencv): the residual of the linear distortion fit over the grid, px.
    double fit_rms = 0, fit_max = 0;
    int grid_points = 0;

    // The re-adjustment (adjust_opencv); 0 / empty after to_opencv alone.
    bool adjusted = false;
    int flags = 0;                       // the cv::calibrateCamera flags of the same fit
    double rms = 0;                      // sqrt(mean over points of du^2 + dv^2), projectPoints, px
    std::vector<double> rms_view;        // the same per image
    int points = 0;                      // observed points fitted
    double start_rms = 0;                // the converted values' rms over the same points, px
    // The export's projections of the observed points (own poses) against zoomcal's (its
    // poses): rms and max of the distance, px.
    double vs_zoomcal_rms = 0, vs_zoomcal_max = 0;
    // Over the image (a grid of pixels covering it): the export's ray of each pixel against
    // zoomcal's, after the per-axis scale and offset of the rays (a change of fx, fy, cx, cy)
    // that aligns them best, i.e. the difference in the lens's shape, px. raw_*: zoomcal's ray
    // projected through the export's K and D without the alignment (the K difference included:
    // two fits of a planar target trade fx against the distance).
    double image_rms = 0, image_max = 0;
    double raw_image_rms = 0, raw_image_max = 0;
    bool follows = true;                 // vs_zoomcal_rms and image_rms <= kFollowPx
    std::string note;                    // why the rational model, or why it does not follow

    bool rational() const { return distortion.size() == 8; }
};

// Converts `params` (with r0, over an image of `size`, which must be positive) to OpenCV's
// model (5 coefficients). `grid` x `grid` observed pixels span the image. Throws InputError
// when the distortion cannot be undone somewhere on the grid.
OpenCvModel to_opencv(const Parameters &params, double r0, ImageSize size, int grid = 41);

// The export: OpenCV's model adjusted to `problem`'s observations (unweighted, as OpenCV's
// calibration is), starting from to_opencv(params). `fixed` maps to OpenCV's flags where OpenCV
// has them: x0 and y0 fixed -> CALIB_FIX_PRINCIPAL_POINT, fx and fy -> CALIB_FIX_FOCAL_LENGTH,
// a1..a3 fixed at 0 -> k1..k6 fixed at 0, p1 and p2 at 0 -> CALIB_ZERO_TANGENT_DIST. `params` is
// zoomcal's adjusted result (compared against). `size` must be the real image size. Throws
// InputError when the conversion does (above) or the fit is not finite.
OpenCvModel adjust_opencv(const Problem &problem, const Parameters &params, const FixedMask &fixed, ImageSize size);

// OpenCV's projection of n world points X (3n values, x y z each, any unit) through the pose
// (rvec: Rodrigues vector, radians; tvec: same unit as X; world -> OpenCV camera frame) and the
// intrinsics K4 = fx, fy, cx, cy (px) with D = k1 k2 p1 p2 k3 (ncoef 5) or k1 k2 p1 p2 k3 k4 k5
// k6 (ncoef 8, rational): the model of cv::projectPoints without thin prism or tilt, the same
// values to rounding. uv: 2n pixel coordinates in OpenCV's frame (u = column, v = row, down).
// J (may be null): the 2n x (10 + ncoef) row-major Jacobian of uv in cv::projectPoints' column
// order: rvec (3), tvec (3), fx fy, cx cy, then D. Points at or behind the camera (z <= 0)
// project as cv::projectPoints does (no error); the caller checks what it needs.
void project_opencv(const double *X, std::size_t n, const double rvec[3], const double tvec[3], const double K4[4],
                    const double *D, int ncoef, double *uv, double *J);

// OpenCV's ray of each pixel under m's camera_matrix and distortion (5 or 8 coefficients):
// normalised ideal coordinates (x, y) with cv::projectPoints' distortion of (x, y) giving the
// pixel; pixels in OpenCV's frame (u = column, v = row). The inverse by Newton's method (to
// 1e-15 in normalised units); where Newton does not converge (the model folds over there), the
// value of cv::undistortPoints (fixed point, 100 iterations, eps 1e-14) for that pixel.
std::vector<cv::Point2d> opencv_rays(const std::vector<cv::Point2d> &pixels, const OpenCvModel &m);

} // namespace zc::adjust
