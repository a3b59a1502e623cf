// A small dense Levenberg-Marquardt for the local image-model fits of this folder (cross
// model eq. 17, chessboard saddle model). Minimizes sum r_k(p)^2. Compiled once, in
// levmar.cpp (its dense products and LDLT are the costly part of compiling its users).
#pragma once

#include <cmath>
#include <functional>

#include <Eigen/Dense>

namespace zc {

struct LmResult {
    bool converged = false;
    int iterations = 0;
    double cost = 0;         // sum of squared residuals at the solution
    Eigen::MatrixXd JtJ;     // normal matrix at the solution (for the covariance)
};

// model(p, r, J): fills the residuals r (resized by the model) and, when J != nullptr, their
// Jacobian (rows = residuals); returns false when p is unusable (the step is then rejected).
using LmModel = std::function<bool(const Eigen::VectorXd &p, Eigen::VectorXd &r, Eigen::MatrixXd *J)>;

// Marquardt's damping of the diagonal; converged when the relative decrease of the cost or
// the relative step falls below 1e-10, or the gradient vanishes.
// Errors: none thrown; a model that refuses the start point gives converged = false.
LmResult levenberg_marquardt(const LmModel &model, Eigen::VectorXd &p, int max_iterations);

} // namespace zc
