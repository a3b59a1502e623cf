// Dense linear algebra shared by the host tool: each decomposition is compiled once, here,
// instead of in every file that solves a small system (a decomposition or a blocked product
// costs 5-25 s of compile time in each translation unit that instantiates it, and each fixed
// size instantiates it again). The kernels take any dense matrix through Eigen::Ref (a
// fixed-size Eigen matrix binds without a copy) and work at dynamic size; callers keep their
// fixed-size types and assign the results back.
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

// The solution x of A x = b for a symmetric A (n x n, only its lower triangle is read) by the
// pivoted LDL' decomposition (Eigen::LDLT: robust for positive or negative semi-definite A).
// Units: x has b's units over A's. No check of definiteness: a singular A gives non-finite or
// meaningless components, which callers test. Throws std::invalid_argument when A is not
// square or b.size() != A.rows().
Eigen::VectorXd symmetric_solve(const Eigen::Ref<const Eigen::MatrixXd> &A,
                                const Eigen::Ref<const Eigen::VectorXd> &b);

// A^-1 of a symmetric A (n x n, lower triangle read) by the same pivoted LDL' decomposition
// (the solution of A X = I). Same conditions and errors as symmetric_solve().
Eigen::MatrixXd symmetric_inverse(const Eigen::Ref<const Eigen::MatrixXd> &A);

// The eigen-decomposition A = Q diag(values) Q' of a symmetric A (n x n, lower triangle read;
// Householder tridiagonalisation and implicit symmetric QR, Eigen::SelfAdjointEigenSolver):
// the eigenvalues in increasing order into `values` and, when `vectors` is not null, the
// orthonormal eigenvectors (columns, in the same order) into `vectors`. Returns false when the
// iteration did not converge (a non-finite A; the outputs are then Eigen's last iterate, NaN
// for a NaN A). Throws std::invalid_argument when A is not square.
bool symmetric_eigen(const Eigen::Ref<const Eigen::MatrixXd> &A, Eigen::VectorXd *values, Eigen::MatrixXd *vectors);

// J' J (u x u, symmetric, both triangles filled) of J (n x u): the Gram (normal) matrix of a
// least-squares Jacobian: one column dot product per entry of the lower triangle (a few
// columns, up to 2^18 entries), else Eigen's blocked product. Units: J's squared.
Eigen::MatrixXd gram(const Eigen::Ref<const Eigen::MatrixXd> &J);

// A' v (u entries) of A (n x u) and v (n entries), e.g. the gradient J' r of a least-squares
// cost: column dot products up to 2^18 entries, else Eigen's product. Throws
// std::invalid_argument when v.size() != A.rows().
Eigen::VectorXd transpose_times(const Eigen::Ref<const Eigen::MatrixXd> &A, const Eigen::Ref<const Eigen::VectorXd> &v);

// A x (n entries) of A (n x u) and x (u entries), e.g. the fitted values of a least-squares
// solution. Throws std::invalid_argument when x.size() != A.cols().
Eigen::VectorXd times(const Eigen::Ref<const Eigen::MatrixXd> &A, const Eigen::Ref<const Eigen::VectorXd> &x);

// G C G' (n x n) of G (n x u) and C (u x u), e.g. the covariance of linear functions G x of
// parameters x of covariance C. Throws std::invalid_argument when the sizes differ.
Eigen::MatrixXd congruence(const Eigen::Ref<const Eigen::MatrixXd> &G, const Eigen::Ref<const Eigen::MatrixXd> &C);

// L += J' J on the lower triangle of L (u x u; the strict upper triangle is not touched), for J
// n x u: the symmetric rank-n update of a Gram (normal) matrix by n rows at once, in Eigen's
// blocked kernel. Throws std::invalid_argument when the sizes differ.
void add_gram_lower(Eigen::Ref<Eigen::MatrixXd> L, const Eigen::Ref<const Eigen::MatrixXd> &J);

} // namespace zc::linalg
