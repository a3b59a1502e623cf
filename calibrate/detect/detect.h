// Detection and identification of a target's control points in one image (paper section 5),
// with their sub-pixel fits (section 5.2).
//
// Line targets (cube, grid: white lines on black). The dark cells between the lines are
// found as quadrilateral regions of the binarized image; their corners cluster at the line
// crossings, which gives every crossing and the cells' adjacency. Identification then walks
// cell to cell (each cell's corners are grid neighbours, counter-clockwise in o-xy as in the
// face's (u, v) frame because the camera is in front of the face):
//   grid: from the cell holding the centre dot, whose lower edge is the one closest to the
//         image's +x direction (the grid's X axis within +-45 degrees of the image x axis);
//   cube: from the central point where the three branches (the cube's edges) meet: a
//         crossing shared by exactly three cells that pairwise share a second crossing. The
//         edge pointing most upward in the image is Z, then X and Y follow counter-clockwise
//         (camera in the positive octant, roll within +-60 degrees). The crossings on the
//         cube's edges are handed over between the two faces that share them, so a face
//         seen at a grazing angle is also reached from its edges.
// Every control point so identified is fitted with Peuchot's cross model (crossfit.h) and
// kept only when the fit succeeds near the crossing; an inconsistent walk (a crossing reached
// with two different indices, or an index outside the target) drops the whole face rather
// than risk a misidentification.
//
// Chessboards and circle grids go through OpenCV's detectors (their numbering):
//   chessboard: cv::findChessboardCorners + cv::cornerSubPix, then each corner refined by a
//               fitted saddle model F = m + b x + c y + k erf(e s1) erf(e s2) (s1, s2 signed
//               distances to the two edge lines; the corner is their intersection). When
//               rows + cols is odd the square colours fix the order OpenCV's may reverse.
//   circles, acircles: cv::findCirclesGrid (dark blobs); then, with the target plane's
//               homography estimated from the centres (the pose up to the intrinsics), each
//               centre is corrected by the offset between the image of the circle's centre
//               and the centroid of the circle's image, twice.
//
// Coordinates: observed pixels in the paper's o-xy (x = column, y = (H-1) - row).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/crossfit.h"
#include "io/observations.h"
#include "target/target.h"

namespace zc {

struct DetectOptions {
    CrossFitOptions fit;
    bool refine = true; // sub-pixel fits (cross / saddle) and circle correction
};

struct Detection {
    std::vector<Observation> points;        // identified and fitted, target point order
    std::vector<cv::Point2d> rejected;      // found and identified but failed the fit (o-xy)
    std::vector<std::string> rejected_why;
    std::vector<cv::Point2d> missing;       // predicted in view (plane homography) but not found
};

// Grey image for detection: CV_8U as is, CV_16U scaled by 1/256, 3/4 channels converted.
// Throws zc::InputError naming `name` for an empty image or another depth.
cv::Mat detection_grey(const cv::Mat &image, const std::string &name);

// Detects `target` in `image` (any depth detection_grey accepts). Throws zc::InputError
// "NAME: no target found" (with the reason) when no control point can be identified.
Detection detect_target(const cv::Mat &image, const Target &target, const std::string &name,
                        const DetectOptions &options = {});

// Reads an image file for detection: 8- or 16-bit, grey or colour. Throws zc::InputError
// naming the file when it is missing, empty, or cannot be decoded (truncated, not an image).
cv::Mat read_image(const std::string &path);

// Overlays of a detection: detect/overlay.h.

} // namespace zc
