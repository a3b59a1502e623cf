// Detection overlays (`zoomcal detect --overlay DIR`): the image with what detection found,
// readable at a glance:
//   - the identified points as small circles joined in the target's order, row by row, each
//     row in its own colour with a line to the next row's first point (as OpenCV's
//     drawChessboardCorners draws a found board), so a wrong ordering shows as a crossing;
//   - their ids ("i_j") on every n-th row and column only, n chosen so labels stay at least
//     about 48 px apart (no label covers a neighbour), in white on a dark outline;
//   - rejected candidates (found, identified, failed the sub-pixel fit) as red x, predicted
//     points not found as yellow squares;
//   - under the image, a strip (so no legend covers the image) with the counts: found of
//     expected in view, rejected, missing, the target's total, and the marks' meaning.
// Images narrower than 1000 px are drawn at 2x (nearest neighbour) so the marks and labels
// are legible. Coordinates of `det` are o-xy (y up); the overlay is a normal image (row 0 on top).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "detect/detect.h"

namespace zc {

// The overlay as a BGR image (see above). `target` gives the rows and columns of the ids
// (nullptr: no ordering lines, every id labelled at most every n-th point in target order).
// Throws zc::InputError naming `name` for an image detection_grey refuses.
cv::Mat draw_overlay(const cv::Mat &image, const Detection &det, const Target *target, const std::string &name);

// Writes draw_overlay as PNG at `path` atomically (io/output_file.h). Throws zc::InputError
// naming `path` if it cannot be encoded or written.
void write_overlay(const std::string &path, const cv::Mat &image, const Detection &det,
                   const Target *target = nullptr);

// Creates folder `path` and its missing parents (mode 0777 less the umask); nothing when it
// exists. Throws zc::InputError naming the path when it exists as a non-folder or cannot be made.
void make_directories(const std::string &path);

} // namespace zc
