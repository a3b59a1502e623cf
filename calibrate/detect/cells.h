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

// Image positions (o-xy) by label (u index, v index).
using LabelPositions = std::map<std::pair<int, int>, cv::Point2d>;

// The homography (3x3 CV_64F, label -> o-xy) fitted to the positions within `reach` steps
// (either index) of `label`, `label` itself left out (with exactly three: the affine map);
// empty when fewer than 3 positions or when they lie on one line of the grid (all with the
// same u or the same v index).
cv::Mat local_homography(const LabelPositions &pos, cv::Point label, int reach = 2);

// Maps a label through H (label -> o-xy), and an image point back into label space.
cv::Point2d label_to_image(const cv::Mat &H, cv::Point2d label);
cv::Point2d image_to_label(const cv::Mat &H, cv::Point2d xy);

// Propagates labels from the already labelled crossings over the cells: a cell with two
// consecutive labelled corners g_k, g_k+1 one step apart proposes g_k+3 = g_k + n and
// g_k+2 = g_k+1 + n, n the step rotated +90 degrees (the cell lies to the left of its
// counter-clockwise edge). A proposal is taken only when it fits what is known:
//   - both new labels inside [0, max_u] x [0, max_v] (else the cell belongs to another face);
//   - neither corner already labelled otherwise;
//   - each new corner within 0.3 steps (in label space, through local_homography of the
//     labelled crossings within two steps) of their proposed labels.
//     A cell merged with its neighbour over a line lost to blur, or a quadrilateral made of
//     pieces of two faces, has a corner a whole step off and is passed over instead of
//     labelling a crossing wrongly; its crossings are then reached through other cells.
//     A cell whose neighbourhood is not labelled enough to check it waits for a later sweep.
// Never sets `conflict` (the cube's hand-over between faces does).
void propagate_labels(const CellGraph &graph, FaceLabels &labels, int max_u, int max_v);

} // namespace zc
