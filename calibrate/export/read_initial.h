// Initial intrinsics from another tool's calibration file (`zoomcal calibrate --initial`).
//
// Accepted: OpenCV's calibration-sample FileStorage (YAML or XML, top-level camera_matrix,
// distortion_coefficients, optional image_width and image_height; also what `zoomcal export
// --format opencv` writes) and ROS camera_info YAML (camera_calibration_parsers: image_width,
// image_height, camera_matrix {rows, cols, data}, distortion_model plumb_bob or
// rational_polynomial, distortion_coefficients {rows, cols, data}).
//
// Conversion to zoomcal's model (o-xy pixels, y up; distortion observed -> ideal): x0 = cx,
// y0 = (H - 1) - cy, fx, fy as given; a1, a2, a3, p1, p2 by linear least squares over a grid of
// observed pixels covering the image, of ideal = observed - d(observed) where ideal is OpenCV's
// undistortion of the observed pixel (p3 = 0).
#pragma once

#include <string>

#include "adjust/initial.h"

namespace zc::exporting {

struct InitialCamera {
    adjust::ImageSize size;        // 0 x 0 when the file does not give it
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity(); // OpenCV's, px
    Eigen::VectorXd D;             // OpenCV's, 4, 5, 8 (or empty: none)
    std::string format;            // "opencv" or "ros"
};

// Reads `path`. Throws InputError naming the file and key for a missing or malformed key,
// non-finite values, fx or fy <= 0, a distortion count other than 0, 4, 5 or 8.
InitialCamera read_initial_camera(const std::string &path);

// zoomcal's intrinsics (r0 px) over an image of `size` (positive) from `cam`, as above.
// InputError when OpenCV's distortion cannot be undone on the image.
adjust::Intrinsics initial_intrinsics(const InitialCamera &cam, adjust::ImageSize size, double r0);

// Each image's pose re-solved (cv::solvePnP, iterative from `start`'s pose when finite) with
// `cam`'s K and D, converted to zoomcal's frame (R = diag(1,-1,-1) R_cv, T = -R_cv' t_cv).
// InputError naming the image when it fails.
adjust::Parameters initial_poses(const adjust::Problem &problem, const InitialCamera &cam, adjust::ImageSize size,
                                 const adjust::Parameters &start);

} // namespace zc::exporting
