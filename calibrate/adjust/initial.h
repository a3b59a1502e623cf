// Initial values for the adjustment without user guesses (the paper took them from vanishing
// points and zooming; we use the standard closed forms).
//
//   - all world points coplanar: Zhang's homography method for the focal length (as
//     cv::initCameraMatrix2D computes it, principal point at the image centre, fx = fy), from
//     each image's consensus homography (normalised DLT) in the plane's own 2-D frame;
//     cv::initCameraMatrix2D itself where those do not determine it;
//   - otherwise: a DLT per image with at least 6 non-coplanar points (11-parameter projective
//     camera, Hartley-normalised, solved by SVD), decomposed into K R [I | -T]; the median of
//     the images' fx, fy, x0, y0;
//   - then each pose by cv::solvePnP with those intrinsics and no distortion: IPPE on a planar
//     target (analytic), SQPnP otherwise and where IPPE fails.
// Robust start (so that one or a few gross blunders, a mislabelled cross or a reflection,
// cannot capture the initial values): on a planar target each image's points are first
// checked against one homography of all its points (normalised DLT) and, where some point
// is more than 8 px from it, a RANSAC homography (8 px consensus), and only the consensus
// enters the focal length and the poses; then, unless the target is planar and the
// consensus set no point aside (the closed form is then clean and is the start), a first
// pass of iteratively reweighted adjustments with Cauchy weights (focal lengths and
// principal point free, distortion held at zero) moves the estimate to the minimum of the
// clean points, with the blunders down-weighted to nothing; it ends after its first
// (least-squares) round when that shows no point beyond about 7 robust sigmas. The least squares with data snooping that follows (every caller: calibrate,
// grid, principal-point) then starts inside its basin and finds the blunders as the
// largest normalised residuals.
// Distortion starts at zero. OpenCV works top-left/y-down/looking along +z; the conversion is
// docs/model.md's (R_cv = diag(1,-1,-1) R, t_cv = -R_cv T, v = (H-1) - y).
#pragma once

#include "adjust/adjustment.h"

namespace zc::adjust {

// Image size in pixels for the initial principal point (the image centre). A non-positive
// width or height is replaced by the observations' extent (max coordinate + 1).
struct ImageSize {
    int width = 0, height = 0;
};

ImageSize image_size_or_extent(const Problem &problem, ImageSize given);

// "WIDTHxHEIGHT" in pixels (2 .. 999999 each), the --image-size option. Throws zc::UsageError.
ImageSize parse_image_size(const std::string &text);

// Initial parameters for every image of `problem`, from the robust start above. `size` gives
// the initial principal point (its centre). Throws InputError (naming the source)
// when no image allows the closed form (no image with 6 non-coplanar points on a 3-D target,
// homographies degenerate on a planar one) or a pose cannot be estimated.
Parameters initial_values(const Problem &problem, ImageSize size);

// True when every world point of the problem lies within 1e-6 of the target's extent of one
// plane.
bool target_is_planar(const Problem &problem);

} // namespace zc::adjust
