// RESULT.yaml of `zoomcal calibrate`, written with cv::FileStorage (so OpenCV reads it), for
// people first:
//
//   zoomcal_version, source, converged, iterations
//   image_width, image_height, image_size_known (0: the observations' extent, no OpenCV
//   export), r0
//   intrinsics {x0 y0 a1 a2 a3 p1 p2 p3 fx fy}         paper units (px; a_i dimensionless; p1, p2
//                                                      1/px; p3 1/px^2)
//   intrinsics_sigma {same keys}                       0 for fixed parameters
//   fixed [names]
//   intrinsics_free [names], intrinsics_correlation    (matrix over the free intrinsics)
//   sigma0, sigmas_given (1: the observations' sigmas weighted them), rms (OpenCV's:
//   sqrt(mean over points of vx^2 + vy^2), px), points, equations, unknowns, redundancy,
//   relative_redundancy
//   snooping {enabled, family_wise, alpha, tests, critical, rounds, removed,
//             moved_in_sigmas {free intrinsics: (after - before) / sigma after}}
//   warnings [text]                                    fits not to be believed (calibrate --help)
//   images [{name, Tx Ty Tz (mm), alpha beta gamma (deg), sigma_* likewise, rms (px), points}]
//   residuals [{image (index into images), point, line, vx, vy, redundancy_x, redundancy_y,
//               w_x, w_y}]                             px; written as floats (7 digits)
//   removed_blunders [{image (index into images), point, line, w, vx, vy, round}]
//   only with full covariance: parameters [names of all free parameters], correlation
//   opencv {camera_matrix, distortion_model (plumb_bob | rational_polynomial),
//           distortion_coefficients (1 x 5: k1 k2 p1 p2 k3, or 1 x 8 with k4 k5 k6), image_width,
//           image_height, avg_reprojection_error (px), per_view_reprojection_errors (m x 1),
//           extrinsic_parameters (m x 6: rvec, tvec in mm, OpenCV's frame), flags (of
//           cv::calibrateCamera), points, start_rms (the converted values'), vs_zoomcal_rms,
//           vs_zoomcal_max, over_image_rms, over_image_max (K aligned), over_image_unaligned_rms,
//           over_image_unaligned_max, follows, note}
//           (adjust/opencv_export.h); absent when the image size is not known.
#pragma once

#include <opencv2/core/persistence.hpp>
#include <string>
#include <vector>

#include "adjust/opencv_export.h"
#include "adjust/snooping.h"

namespace zc {

struct CalibrationReport {
    std::string source;
    adjust::Problem problem; // as adjusted (blunders removed), images in the original order
    adjust::Result result;
    std::vector<adjust::RemovedPoint> removed;
    adjust::FixedMask fixed;
    adjust::ImageSize size;
    bool size_known = false;
    bool sigmas_given = false;
    // Data snooping (snooping.enabled false: --no-snooping).
    bool snooping_enabled = true;
    bool family_wise = true;
    double alpha = 0, critical = 0;
    int tests = 0, rounds = 0;
    adjust::Intrinsics moved_in_sigmas = adjust::Intrinsics::Zero(); // 0 for fixed ones
    std::vector<std::string> warnings;
    adjust::OpenCvModel opencv; // written when opencv.adjusted
};

// Opens `path` for writing YAML with cv::FileStorage; InputError naming it when it cannot.
cv::FileStorage open_yaml_for_writing(const std::string &path);

// The report as YAML text (cv::FileStorage in memory): result_yaml_head(), then
// result_yaml_residuals(), then result_yaml_tail(). The dense correlation matrix of every free
// parameter is written when report.result.statistics.correlation is not empty.
std::string format_result_yaml(const CalibrationReport &report);

// RESULT.yaml's three parts, in file order, whose concatenation is format_result_yaml(report).
// The head (version, source, the intrinsics and their statistics, snooping, warnings, images)
// and the residuals do not read report.opencv: `zoomcal calibrate` writes them while the OpenCV
// re-adjustment runs. The tail holds the removed blunders, the correlation (when present) and
// the OpenCV export (when report.opencv.adjusted).
std::string result_yaml_head(const CalibrationReport &report);
// The "residuals:" section: one flow map per observed point of report.problem (image index,
// point id, line, vx, vy in px, redundancy numbers, w-tests), from report.problem and
// report.result alone (nothing else of the report is read).
std::string result_yaml_residuals(const CalibrationReport &report);
// The same section in parts whose concatenation is result_yaml_residuals(report): the key, then
// the entries of each image in turn, then the empty list's "[]" when there are no points (else
// an empty part). Written part by part, a large section is never copied whole (3 MB at 80 images).
std::vector<std::string> result_yaml_residual_parts(const CalibrationReport &report);
std::string result_yaml_tail(const CalibrationReport &report);

// Where a result that is not to replace `path` is written instead: RESULT.yaml with tag
// "unconverged" -> RESULT.unconverged.yaml (the extension .yaml/.yml replaced, else appended).
std::string beside_path(const std::string &path, const std::string &tag);

// A string from outside (a file name, an image name, a point id) for cv::FileStorage's
// operator<<, which takes one that opens with '[', '{', ']' or '}' for the start or end of a
// structure and throws (after the whole computation: the result lost). Returns it in the
// quoted, escaped text FileStorage writes for a string, which it then writes as it is; any
// other string comes out byte-identical to what FileStorage writes itself. Every writer of
// outside strings through FileStorage uses it (RESULT.yaml, the exports, PP.yaml).
std::string file_storage_string(const std::string &s);

} // namespace zc
