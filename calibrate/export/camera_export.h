// One camera's calibration in OpenCV's model, and its files for other tools.
//
// Frames and units are OpenCV's (adjust/opencv_export.h): pixel origin at the top-left
// pixel's centre, u right, v down; camera looking along +z; K in px; distortion k1 k2 p1 p2 k3
// (plumb_bob, mrcal LENSMODEL_OPENCV5) or k1 k2 p1 p2 k3 k4 k5 k6 (rational_polynomial,
// LENSMODEL_OPENCV8), ideal -> observed; rvec (Rodrigues, rad), tvec (mm) per view, world to
// camera. mrcal's pixel convention is OpenCV's, so its file projects exactly as the OpenCV one.
//
// The formats (each a peer's own layout):
//   opencv  the calibration sample's FileStorage YAML at the top level: image_width,
//           image_height, camera_matrix, distortion_coefficients (N x 1), avg_reprojection_error,
//           per_view_reprojection_errors (m x 1), extrinsic_parameters (m x 6: rvec, tvec, in the
//           order the views first appear in OBS.csv), view_names, nr_of_frames, flags
//   ros     camera_info YAML as camera_calibration_parsers writes it (image_width, image_height,
//           camera_name, camera_matrix, distortion_model, distortion_coefficients,
//           rectification_matrix = I, projection_matrix = [K | 0])
//   mrcal   a .cameramodel (Python literal): lensmodel, intrinsics [fx fy cx cy D...],
//           imagersize, extrinsics (rt_fromref) zero
#pragma once

#include <string>
#include <vector>

#include "adjust/eigen.h"

namespace zc::exporting {

struct CameraExport {
    int width = 0, height = 0;                                   // px
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();             // [fx 0 cx; 0 fy cy; 0 0 1]
    Eigen::VectorXd D = Eigen::VectorXd::Zero(5);                // 5 or 8 coefficients
    // Optional (a calibration's views; empty for a table lookup):
    double rms = -1;                                              // px, < 0 when unknown
    std::vector<double> rms_view;                                 // px, per view
    std::vector<Eigen::Matrix<double, 1, 6>> extrinsics;          // rvec (rad), tvec (mm)
    std::vector<std::string> view_names;
    int flags = 0;                                                // cv::calibrateCamera's
    std::string source;                                           // for messages and comments
};

// The OpenCV block of a RESULT.yaml of `zoomcal calibrate`. Throws InputError naming the file
// and key when it cannot be read, has no OpenCV block (image size unknown at calibration),
// or holds something impossible (non-finite K or D, fx or fy <= 0, a coefficient count other
// than 5 or 8, a view count that does not match).
CameraExport read_result_export(const std::string &path);

// Checks `cam` as read_result_export does; InputError naming cam.source.
void validate(const CameraExport &cam);

// The files' text (see above). ros: `camera_name` must be non-empty [A-Za-z0-9_] (ROS names),
// else UsageError.
std::string format_opencv(const CameraExport &cam);
std::string format_ros(const CameraExport &cam, const std::string &camera_name);
std::string format_mrcal(const CameraExport &cam);

} // namespace zc::exporting
