#include "linalg/dense.h"

#include <Eigen/Dense>
#include <stdexcept>
#include <string>

namespace zc::linalg {

namespace {

void check_square(const char *what, const Eigen::Ref<const Eigen::MatrixXd> &A)
{
    if (A.rows() != A.cols())
        throw std::invalid_argument(std::string(what) + ": A is " + std::to_string(A.rows()) + " x " +
                                    std::to_string(A.cols()) + ", not square");
}

} // namespace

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

Eigen::VectorXd symmetric_solve(const Eigen::Ref<const Eigen::MatrixXd> &A, const Eigen::Ref<const Eigen::VectorXd> &b)
{
    check_square("symmetric_solve", A);
    if (b.size() != A.rows())
        throw std::invalid_argument("symmetric_solve: b has " + std::to_string(b.size()) + " rows, A has " +
                                    std::to_string(A.rows()));
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    return ldlt.solve(b);
}

Eigen::MatrixXd symmetric_inverse(const Eigen::Ref<const Eigen::MatrixXd> &A)
{
    check_square("symmetric_inverse", A);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    return ldlt.solve(Eigen::MatrixXd::Identity(A.rows(), A.cols()));
}

bool symmetric_eigen(const Eigen::Ref<const Eigen::MatrixXd> &A, Eigen::VectorXd *values, Eigen::MatrixXd *vectors)
{
    check_square("symmetric_eigen", A);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, vectors ? Eigen::ComputeEigenvectors
                                                                         : Eigen::EigenvaluesOnly);
    if (values)
        *values = es.eigenvalues();
    if (vectors)
        *vectors = es.eigenvectors();
    return es.info() == Eigen::Success;
}

Eigen::MatrixXd gram(const Eigen::Ref<const Eigen::MatrixXd> &J)
{
    // A least-squares Jacobian of a few columns (a detector's window: 961 x 8) by one dot
    // product of two columns per entry of the lower triangle: contiguous, vectorized, and
    // without the packing of the blocked product, which costs more than the arithmetic at this
    // shape. Large ones (more than 2^18 entries) through the blocked product.
    const Eigen::Index u = J.cols();
    if (J.rows() * u > (Eigen::Index(1) << 18))
        return J.transpose() * J;
    Eigen::MatrixXd A(u, u);
    for (Eigen::Index a = 0; a < u; a++)
        for (Eigen::Index b = 0; b <= a; b++)
            A(a, b) = A(b, a) = J.col(a).dot(J.col(b));
    return A;
}

Eigen::VectorXd transpose_times(const Eigen::Ref<const Eigen::MatrixXd> &A, const Eigen::Ref<const Eigen::VectorXd> &v)
{
    if (v.size() != A.rows())
        throw std::invalid_argument("transpose_times: v has " + std::to_string(v.size()) + " rows, A has " +
                                    std::to_string(A.rows()));
    return A.transpose() * v;
}

Eigen::VectorXd times(const Eigen::Ref<const Eigen::MatrixXd> &A, const Eigen::Ref<const Eigen::VectorXd> &x)
{
    if (x.size() != A.cols())
        throw std::invalid_argument("times: x has " + std::to_string(x.size()) + " rows, A has " +
                                    std::to_string(A.cols()) + " columns");
    return A * x;
}

Eigen::MatrixXd congruence(const Eigen::Ref<const Eigen::MatrixXd> &G, const Eigen::Ref<const Eigen::MatrixXd> &C)
{
    if (C.rows() != C.cols() || G.cols() != C.rows())
        throw std::invalid_argument("congruence: G is " + std::to_string(G.rows()) + " x " + std::to_string(G.cols()) +
                                    ", C is " + std::to_string(C.rows()) + " x " + std::to_string(C.cols()));
    return G * C * G.transpose();
}

void add_gram_lower(Eigen::Ref<Eigen::MatrixXd> L, const Eigen::Ref<const Eigen::MatrixXd> &J)
{
    if (L.rows() != L.cols() || L.cols() != J.cols())
        throw std::invalid_argument("add_gram_lower: L is " + std::to_string(L.rows()) + " x " +
                                    std::to_string(L.cols()) + ", J has " + std::to_string(J.cols()) + " columns");
    L.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
}

} // namespace zc::linalg
