// Reading YAML from outside (RESULT.yaml for export and report, an OpenCV or ROS calibration
// for `calibrate --initial`, a simulate --config file) with OpenCV's FileStorage, safely.
//
// OpenCV 4.6's YAML reader loops forever on some malformed inputs (found by fuzzing: a
// document whose root is an indented block sequence, e.g. " -{}\nb  -\n") and throws
// std::length_error on others. Every file zoomcal reads this way has a mapping at its root
// (OpenCV and ROS write their keys at column 0), so the text is first checked to be one:
//   - no NUL byte;
//   - blank lines, comment lines (first non-blank character '#'), then at most one "%YAML"
//     directive and one "---" line before the content;
//   - the first content line, and every later line that starts at column 0, starts with a key
//     character [A-Za-z_] (no root sequence, flow collection, second document or "...").
// Only then is it given to FileStorage (from memory), whose errors, and any exception while it
// parses, become InputError.
#pragma once

#include <string>

#include <opencv2/core/persistence.hpp>

namespace zc::io {

// The check above on `text`; InputError "PATH:LINE: ..." naming what is wrong.
void check_yaml_mapping(const std::string &text, const std::string &path);

// FileStorage reading `text` (the contents of `path`, named in messages), after
// check_yaml_mapping. A text without a "%YAML" directive (ROS's files) gets OpenCV's
// "%YAML:1.0" first. With `allow_xml`, a text whose first non-blank character is '<' is read
// as OpenCV's XML instead (OpenCV's calibration sample writes either; no check of its own). InputError: empty, the check, or FileStorage refusing it
// ("PATH: not a readable YAML file (OpenCV's message)").
cv::FileStorage open_yaml_text(std::string text, const std::string &path, bool allow_xml = false);

// The same for a file, read with the input limits (io/limits.h). InputError also for a file
// that cannot be read.
cv::FileStorage open_yaml_file(const std::string &path);

// An OpenCV matrix node (!!opencv-matrix: rows, cols, dt, data) read as doubles, checked first:
// rows and cols integers with rows x cols <= max_elements, dt one of OpenCV's single-channel
// types (u c w s i f d), data a list of exactly rows x cols numbers. OpenCV itself allocates
// whatever rows x cols says before it looks at the data (a "rows: ~5" asked for 16 GB in
// fuzzing) and reports a mismatch as a failed assertion. InputError "WHERE: ..." otherwise;
// an empty or absent node is an InputError "WHERE: missing".
cv::Mat read_opencv_matrix(const cv::FileNode &node, const std::string &where, size_t max_elements = 1u << 22);

} // namespace zc::io
