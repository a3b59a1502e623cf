// Chessboards and circle grids through OpenCV's detectors, with zoomcal's refinements
// (detect.h): the saddle-model fit of chessboard corners and the perspective correction of
// circle centres. Results keyed by the target's point index, o-xy pixels.
#pragma once

#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "io/observations.h"
#include "target/target.h"

namespace zc {

// `image`: the original (8- or 16-bit) for the saddle fit; `grey`: its 8-bit version.
// Throws zc::InputError "NAME: no target found" when OpenCV's detector finds no board.
void detect_chessboard(const cv::Mat &image, const cv::Mat &grey, const Target &t, const std::string &name,
                       bool refine, std::map<int, Observation> &found);
void detect_circle_grid(const cv::Mat &grey, const Target &t, const std::string &name, bool refine,
                        std::map<int, Observation> &found);

struct SaddleFit {
    bool ok = false;
    double x = 0, y = 0, sigma = 0; // o-xy px
};

// Fits F = m + b x + c y + k erf(e s1) erf(e s2), s_i = x cos t_i + y sin t_i + l_i, over a
// (2h+1)^2 window around (x0, y0) (o-xy), starting from edge directions dir1, dir2 (o-xy
// vectors along the two edges through the corner); the corner is the lines' intersection.
SaddleFit fit_saddle(const cv::Mat &image, double x0, double y0, cv::Point2d dir1, cv::Point2d dir2, int h);

// Offsets (o-xy) to add to the detected centres of circles of radius r in the plane
// (plane coordinates uv, mm) so that they become the images of the circles' centres, given
// the plane-to-image homography H (plane mm -> o-xy): H(centre) - centroid of H(circle).
std::vector<cv::Point2d> circle_centre_offsets(const cv::Matx33d &H, const std::vector<cv::Point2d> &uv, double r);

} // namespace zc
