#include "linalg/dense.h"

#include <Eigen/Dense>
#include <stdexcept>

namespace zc::linalg {

Eigen::VectorXd least_squares(const Eigen::MatrixXd &A, const Eigen::VectorXd &b)
{
    if (b.size() != A.rows())
        throw std::invalid_argument("least_squares: b has " + std::to_string(b.size()) + " rows, A has " +
                                    std::to_string(A.rows()));
    return A.colPivHouseholderQr().solve(b);
}

void singular_values_and_v(const Eigen::MatrixXd &A, Eigen::VectorXd *singular, Eigen::MatrixXd *V)
{
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, V ? Eigen::ComputeFullV : 0);
    if (singular)
        *singular = svd.singularValues();
    if (V)
        *V = svd.matrixV();
}

} // namespace zc::linalg
