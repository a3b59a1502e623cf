// Dense linear algebra shared by the host tool: each decomposition is compiled once, here,
// instead of in every file that solves a least-squares problem (a dynamic-size Eigen
// decomposition costs 15-25 s of compile time in each translation unit under the sanitizers).
#pragma once

#include <Eigen/Core>

namespace zc::linalg {

// The least-squares solution x of min |A x - b| (column-pivoting Householder QR, rank-revealing:
// a rank-deficient A gives the basic solution with the dependent unknowns at 0). A is n x u,
// b has n rows (any units; x has b's units over A's). No check: a non-finite A or b gives a
// non-finite x, which callers test. Throws std::invalid_argument when b.size() != A.rows().
Eigen::VectorXd least_squares(const Eigen::MatrixXd &A, const Eigen::VectorXd &b);

// The singular value decomposition A = U S V' (two-sided Jacobi, accurate for small matrices):
// the singular values in decreasing order into `singular` (min(n, u) of them) and the full
// u x u matrix V of right singular vectors (columns) into `V`. Either may be null.
void singular_values_and_v(const Eigen::MatrixXd &A, Eigen::VectorXd *singular, Eigen::MatrixXd *V);

} // namespace zc::linalg
