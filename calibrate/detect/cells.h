// The dark cells of a white-line target and the crossings their corners meet at (detect.h).
#pragma once

#include <array>
#include <map>
#include <vector>

#include <opencv2/core.hpp>

namespace zc {

struct CellGraph {
    // Per cell: the indices of its four corner crossings, counter-clockwise in o-xy.
    std::vector<std::array<int, 4>> cells;
    std::vector<bool> has_hole;        // a bright blob inside (the grid's centre dot)
    std::vector<cv::Point2d> crossings; // mean of the clustered cell corners, o-xy
    std::vector<int> corner_count;      // cells meeting at each crossing
};

// Binarizes `grey` (CV_8U): bright where above the local mean by a tenth of the contrast;
// takes the dark regions that are convex
// quadrilaterals of at least `min_area` pixels and clusters their corners into crossings.
CellGraph find_cells(const cv::Mat &grey, double min_area = 30);

// Grid indices of crossings per face, found by walking from seed cells. `assign[c]` holds
// (col, row) = (u index, v index) of crossing c, or is unset.
struct FaceLabels {
    std::map<int, cv::Point> assign;
    bool conflict = false;
};

// Propagates labels from the already labelled crossings over the cells: a cell with two
// consecutive labelled corners g_k, g_k+1 one step apart gets g_k+3 = g_k + n and
// g_k+2 = g_k+1 + n, n the step rotated +90 degrees (the cell lies to the left of its
// counter-clockwise edge). Proposals outside [0, max_u] x [0, max_v] are ignored (the cell
// belongs to another face); a crossing proposed two different labels sets `conflict`.
void propagate_labels(const CellGraph &graph, FaceLabels &labels, int max_u, int max_v);

} // namespace zc
