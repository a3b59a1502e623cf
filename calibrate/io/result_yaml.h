// RESULT.yaml of `zoomcal calibrate`, written with cv::FileStorage (so OpenCV reads it):
//
//   source, converged, iterations, image_width, image_height, r0
//   intrinsics {x0 y0 a1 a2 a3 p1 p2 p3 fx fy}        paper units (px, conventions.md)
//   intrinsics_sigma {same keys}                       0 for fixed parameters
//   fixed [names]
//   sigma0, rms (OpenCV's: sqrt(mean over points of vx^2 + vy^2), px), equations, unknowns,
//   redundancy, relative_redundancy
//   parameters [names of the free parameters], correlation (matrix over them)
//   images [{name, Tx Ty Tz (mm), alpha beta gamma (deg), sigma_* likewise, rms, points}]
//   residuals [{image, point, line, vx, vy, redundancy_x, redundancy_y, w_x, w_y}]
//   removed_blunders [{image, point, line, w, vx, vy}]
//   opencv {camera_matrix, distortion_coefficients (k1 k2 p1 p2 k3), image_width,
//           image_height, rvecs (m x 3), tvecs (m x 3, mm), distortion_fit_rms_px,
//           distortion_fit_max_px}
#pragma once

#include <opencv2/core/persistence.hpp>
#include <string>
#include <vector>

#include "adjust/opencv_export.h"
#include "adjust/snooping.h"

namespace zc {

struct CalibrationReport {
    std::string source;
    adjust::Problem problem; // as adjusted (blunders removed)
    adjust::Result result;
    std::vector<adjust::RemovedPoint> removed;
    adjust::FixedMask fixed;
    adjust::ImageSize size;
    adjust::OpenCvModel opencv;
};

// Opens `path` for writing YAML with cv::FileStorage; InputError naming it when it cannot.
cv::FileStorage open_yaml_for_writing(const std::string &path);

// Writes the report; InputError naming the path when it cannot be written.
void write_result_yaml(const std::string &path, const CalibrationReport &report);

} // namespace zc
