// The adjustment's result in OpenCV's conventions (conventions.md, "Interoperating"):
// pixel origin top-left with v down, camera looking along +z, so
//   R_cv = diag(1, -1, -1) R,  t_cv = -R_cv T,  cx = x0,  cy = (H - 1) - y0,
// rvec = Rodrigues(R_cv). OpenCV's distortion maps ideal to observed, ours observed to ideal:
// they are different functions, so k1, k2, p1, p2, k3 are fitted by linear least squares
// (OpenCV's model is linear in them) over a grid of observed pixels covering the image, with
// fx, fy, cx, cy kept equal to ours. The fit's residual (px) is reported with it.
#pragma once

#include <vector>

#include "adjust/initial.h"

namespace zc::adjust {

struct OpenCvModel {
    Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();       // [fx 0 cx; 0 fy cy; 0 0 1]
    Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero(); // k1 k2 p1 p2 k3
    std::vector<Eigen::Vector3d> rvecs, tvecs; // per image; tvec in mm
    double fit_rms = 0, fit_max = 0;           // px, over the grid
    int grid_points = 0;
};

// Converts `params` (with r0, over an image of `size`, which must be positive) to OpenCV's
// model. `grid` x `grid` observed pixels span the image. Throws InputError when the
// distortion cannot be undone somewhere on the grid.
OpenCvModel to_opencv(const Parameters &params, double r0, ImageSize size, int grid = 41);

} // namespace zc::adjust
