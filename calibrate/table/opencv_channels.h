// OpenCV's model in a zoom/focus table: how `table build` stores the cv_* channels of a
// GRID.csv (`zoomcal grid --image-size`: OpenCV's model re-adjusted to every setting's
// observations) and how `table lookup --format opencv|ros` and `table export --format ulens`
// read them back at any setting.
//
// OpenCV's distortion terms act on normalised coordinates (pixel / fx), so the same
// displacement in pixels has k_i scaling with fx^(2i): over a zoom range of fx 1,300 to 11,000
// px, k3 runs from about -4 to -1.6e6 while the pixel displacement it describes changes
// little. Interpolating k1, k2, k3 in those units mixes, between two settings, polynomials
// valid on different normalised radii (up to 0.3 at the wide end, 0.04 at the long end): on the
// demo's lens the result was 4 px off zoomcal's own model between nodes, 0.07 px at them. So a
// table stores them in pixel units, where every node's polynomial describes the same image:
//   cv_k1_px = k1 / fx^2, cv_k2_px = k2 / fx^4, cv_k3_px = k3 / fx^6 (same for k4..k6),
//   cv_p1_px = p1 / fx,   cv_p2_px = p2 / fx          (fx = cv_fx of the same setting)
// and builds them with one shared interpolation (BuildOptions::shared_choice), so that the
// looked-up terms are one weighted mean of the nodes' distortion functions. A lookup converts
// back with the looked-up cv_fx (exact at the nodes).
#pragma once

#include <string>
#include <vector>

#include "table/builder.h"
#include "table/grid.h"
#include "zoomcal/table.h"

namespace zc::table {

// Replaces the grid's OpenCV distortion channels (cv_k1..cv_k6, cv_p1, cv_p2, as `zoomcal grid`
// writes them) by their pixel-unit forms above, in place (values and sigmas). A grid without
// them is left alone. InputError naming the grid when it has distortion terms without cv_fx,
// or a cv_fx that is not > 0 (naming its line).
void opencv_channels_to_pixels(Grid &grid);

// What `table build` does with a grid before building: opencv_channels_to_pixels(grid), and
// the pixel-unit terms (k1 first, the leading term) as one BuildOptions::shared_choice group.
// Errors as opencv_channels_to_pixels.
void prepare_opencv_channels(Grid &grid, BuildOptions &options);

// OpenCV's model at (zoom, focus) from the table's channels: v = fx, fy, cx, cy (px, OpenCV's
// frame: v down), k1, k2, p1, p2, k3 and, for the rational model, k4, k5, k6 (OpenCV's units);
// returns 9 or 12, the count. *clamped is set when the setting is outside the table (lookups
// clamp to its edge). InputError naming `path`: no OpenCV channels (naming the missing ones),
// the raw cv_k* channels of a table built before the pixel units (interpolating them is wrong
// between nodes: rebuild it), an incomplete rational group, a failed lookup, cv_fx or cv_fy not
// > 0.
int opencv_channels_at(const zc_table &t, const std::string &path, double zoom, double focus,
                       double v[12], bool *clamped);

// For a raw OpenCV term's name as GRID.csv has it (cv_k1, cv_k2, cv_p1, cv_p2, cv_k3, cv_k4,
// cv_k5, cv_k6): its index in opencv_channels_at's v (4 .. 11); -1 for any other name.
int opencv_term_index(const std::string &raw_name);

} // namespace zc::table
