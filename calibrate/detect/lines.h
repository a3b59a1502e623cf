// Intersection of the two straight lines x cos t_i + y sin t_i + l_i = 0 of a fitted image
// model, with its covariance propagated from the fit's (crossfit.h, the saddle fit).
#pragma once

#include <Eigen/Dense>

namespace zc {

struct LineIntersection {
    bool ok = false;          // false when the lines are closer than 15 degrees to parallel
    double x = 0, y = 0;      // local o-xy
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
};

// p: the fit's parameters, with l1, t1, l2, t2 at indices il1, it1, il2, it2; C: their
// covariance (sigma0^2 (J'J)^-1, same size as p). Uses dq = A^-1 (db - dA q), A = [c1 s1; c2 s2].
LineIntersection intersect_fitted_lines(const Eigen::VectorXd &p, const Eigen::MatrixXd &C, int il1, int it1,
                                        int il2, int it2);

} // namespace zc
