// Line-jitter analysis, paper section 2.3 and Table 1: the same target grabbed in
// consecutive frames without moving anything; the differences of every cross's coordinates
// between consecutive frames measure the grabber's instability (line jitter acts along x).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/observations.h"

namespace zc {

struct AxisStats {
    double mean = 0, sigma = 0, max = 0; // px; max is the largest |difference|
};

struct JitterStats {
    int pairs = 0;  // consecutive frame pairs
    int count = 0;  // differences (points seen in both frames of a pair, summed over pairs)
    AxisStats x, y; // o-xy
};

// Differences of the points (matched by id) between frames k and k+1, for every k.
// Throws zc::InputError when fewer than two frames are given or no point is shared.
JitterStats frame_differences(const std::vector<std::vector<Observation>> &frames);

// Mean of equally sized frames (8- or 16-bit, one channel) as a 16-bit image (mean * 256 for
// 8-bit input): the frame grabber's N-frame averaging. Throws zc::InputError naming the
// first frame that differs in size or type.
cv::Mat average_frames(const std::vector<cv::Mat> &frames, const std::vector<std::string> &names);

} // namespace zc
