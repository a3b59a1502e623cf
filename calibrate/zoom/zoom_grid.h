// Calibration over a zoom x focus grid (paper section 6.2): the captures of a manifest are
// grouped by their motor setting, every setting is calibrated on its own by the multi-image
// adjustment (adjust/), and the intrinsics with their sigmas become the rows of GRID.csv,
// which `zoomcal table build` turns into a table.
//
// The core does no I/O: texts in, texts and values out; bad input throws zc::InputError
// naming the file, line and field.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "adjust/adjustment.h"
#include "adjust/initial.h"
#include "adjust/opencv_export.h"
#include "adjust/snooping.h"
#include "io/observations.h"

namespace zc::zoom {

// One row of DIR/captures.csv (firmware_tools/zcfw/manifest.h: file,zoom,focus,iris,frames,
// timestamp), as far as calibration needs it.
struct Capture {
    std::string file; // relative to the manifest's folder
    double zoom = 0, focus = 0; // motor positions, in the units the capture recorded
    int frames = 1;
    int line = 0;     // in the manifest
};

// Parses a manifest through firmware_tools' parser (the one reader of the format). Throws
// InputError naming source, line and field for a bad row, a missing header, a capture
// without a zoom or focus position, or a file listed twice.
std::vector<Capture> parse_manifest(const std::string &text, const std::string &source);

struct GridOptions {
    double r0 = 200;                 // px (eq. 7)
    adjust::ImageSize size;          // 0 x 0: the observations' extent
    adjust::FixedMask fixed;         // intrinsics held fixed at every setting
    std::optional<Eigen::Vector2d> principal_point; // fixed (x0, y0), e.g. found by zooming
    adjust::SnoopingOptions snooping;
    // Settings calibrated at once (std::thread); <= 0: std::thread::hardware_concurrency(). The
    // result does not depend on it (each setting is calibrated alone, results kept in order).
    int jobs = 0;
    // Called after each setting (from the worker that finished it, one call at a time) with the
    // count done and the total; may be empty.
    std::function<void(size_t done, size_t total)> progress;
};

// The calibration of one setting.
struct SettingResult {
    double zoom = 0, focus = 0;
    std::vector<std::string> images;
    adjust::Intrinsics value = adjust::Intrinsics::Zero();
    adjust::Intrinsics sigma = adjust::Intrinsics::Zero(); // 0 where fixed
    double sigma0 = 0, rms = 0;      // px
    int redundancy = 0;
    size_t removed = 0;              // observations removed by data snooping
    bool converged = false;
    // OpenCV's model re-adjusted to the same (cleaned) observations (adjust_opencv), when the
    // real image size is known (GridOptions::size not 0 x 0).
    std::optional<adjust::OpenCvModel> opencv;
};

struct GridResult {
    std::vector<SettingResult> settings;   // sorted by zoom, then focus
    std::vector<std::string> unobserved;   // manifest files without any observation
};

// Groups `obs` (images named by a manifest file, or by its base name) by setting and
// calibrates each, options.jobs at a time. Throws InputError naming the observation's file and
// line for an image the manifest does not list, and naming the setting for one that cannot be
// calibrated (the first such setting in zoom, focus order, whatever the number of jobs).
GridResult calibrate_grid(const std::vector<Observation> &obs, const std::string &obs_source,
                          const std::vector<Capture> &captures, const std::string &manifest_source,
                          const GridOptions &options);

// GRID.csv (docs/formats.md): zoom,focus,<channel>...,sigma_<channel>... with one channel per
// intrinsic that is not fixed at zero everywhere, and a sigma column for the free ones; then,
// when every setting has its OpenCV re-adjustment, OpenCV's model in OpenCV's frame (u right,
// v down, pixels; adjust/opencv_export.h) as the channels cv_fx, cv_fy, cv_cx, cv_cy, cv_k1,
// cv_k2, cv_p1, cv_p2, cv_k3 (+ cv_k4, cv_k5, cv_k6 when any setting needed the rational
// model; 0 at the others, the same model) and cv_rms (the re-adjustment's rms, px).
std::string format_grid_csv(const GridResult &grid, const GridOptions &options);

// The OpenCV channels' names in GRID.csv order, k4..k6 included when `rational`.
std::vector<std::string> opencv_channel_names(bool rational);

} // namespace zc::zoom
