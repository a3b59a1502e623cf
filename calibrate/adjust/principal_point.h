// Principal point by zooming (paper section 6.1, after Tsai and Lavest): with the optical
// axis fixed, zooming moves every image point along a line through the principal point.
// Each control point tracked across the zoom steps (images) gives a line, fitted by total
// least squares to its positions (centroid c and unit normal n of the direction of largest
// spread); the principal point p minimises sum_l (n_l . p - n_l . c_l)^2, the squared
// distances to all lines:
//     (sum n n') p = sum n (n . c),
// with sigma0^2 = sum d_l^2 / (L - 2) (d_l the distance of p to line l) and the covariance
// sigma0^2 (sum n n')^-1. Pixels in o-xy.
#pragma once

#include "adjust/adjustment.h"

namespace zc::adjust {

struct ZoomLine {
    std::string point;           // control point id
    int samples = 0;             // zoom steps it was seen in
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero(); // px
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();   // unit
    double extent = 0;           // px, spread of the track along the line
    double distance = 0;         // px, from the principal point (after the fit)
};

struct PrincipalPoint {
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();           // (x0, y0), px
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();   // px^2
    double sigma0 = 0;                                      // px, rms distance to the lines
    std::vector<ZoomLine> lines;                            // the lines used
    int skipped = 0;                                        // tracks too short or too few samples
};

// `problem`'s images are the zoom steps; point ids identify a control point across them (the
// world coordinates are not used). Tracks seen in fewer than 2 images or spreading less
// than `min_extent` px are skipped. Throws InputError (naming the source) with fewer than
// 3 usable lines or when they are (nearly) parallel.
PrincipalPoint principal_point_by_zooming(const Problem &problem, double min_extent = 5.0);

} // namespace zc::adjust
