#include "detect/levmar.h"

#include <algorithm>
#include <cmath>

#include "linalg/dense.h"

namespace zc {

LmResult levenberg_marquardt(const LmModel &model, Eigen::VectorXd &p, int max_iterations)
{
    LmResult res;
    Eigen::VectorXd r, r_new;
    Eigen::MatrixXd J, J_new;
    if (!model(p, r, &J))
        return res;
    double cost = r.squaredNorm(), lambda = 1e-3;
    for (int it = 0; it < max_iterations; it++) {
        res.iterations = it + 1;
        // The products and the solve in linalg's shared kernels (compiled once, in dense.cpp).
        Eigen::MatrixXd A = linalg::gram(J);
        Eigen::VectorXd g = linalg::transpose_times(J, r);
        if (g.lpNorm<Eigen::Infinity>() < 1e-14 * (1 + cost)) {
            res.converged = true;
            break;
        }
        bool improved = false;
        for (int tries = 0; tries < 12 && !improved; tries++) {
            Eigen::MatrixXd Ad = A;
            for (int i = 0; i < A.rows(); i++)
                Ad(i, i) += lambda * (A(i, i) > 0 ? A(i, i) : 1.0);
            Eigen::VectorXd step = linalg::symmetric_solve(Ad, -g);
            if (!step.allFinite()) {
                lambda *= 10;
                continue;
            }
            Eigen::VectorXd p_new = p + step;
            if (model(p_new, r_new, &J_new) && r_new.allFinite() && r_new.squaredNorm() <= cost) {
                double new_cost = r_new.squaredNorm();
                bool small = (cost - new_cost) <= 1e-10 * cost || step.norm() <= 1e-10 * (1 + p.norm());
                p = p_new;
                r.swap(r_new);
                J.swap(J_new);
                cost = new_cost;
                lambda = std::max(lambda / 10, 1e-12);
                improved = true;
                if (small)
                    res.converged = true;
            } else {
                lambda *= 10;
            }
        }
        if (!improved) {
            res.converged = true; // no descent direction left at machine precision
            break;
        }
        if (res.converged)
            break;
    }
    res.cost = cost;
    res.JtJ = linalg::gram(J);
    return res;
}

} // namespace zc
