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

// The dot product of two contiguous columns of n entries, in four running sums: a plain loop
// over the storage, which an optimizing compile vectorizes and an unoptimized (sanitized) one
// runs at the speed of its loads, where Eigen's expression evaluators, built to be inlined,
// become a chain of calls per entry (they took half of a sanitized detector's time).
double column_dot(const double *a, const double *b, Eigen::Index n)
{
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    Eigen::Index i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += a[i] * b[i];
        s1 += a[i + 1] * b[i + 1];
        s2 += a[i + 2] * b[i + 2];
        s3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; i++)
        s0 += a[i] * b[i];
    return (s0 + s1) + (s2 + s3);
}

// Up to this many entries, J' J and J' v by column dot products (a detector's window: 961 x 11);
// beyond, Eigen's blocked products.
constexpr Eigen::Index kDotEntries = Eigen::Index(1) << 18;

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
    const Eigen::Index n = J.rows(), u = J.cols(), stride = J.outerStride();
    if (n * u > kDotEntries)
        return J.transpose() * J;
    Eigen::MatrixXd A(u, u);
    const double *j = J.data();
    for (Eigen::Index a = 0; a < u; a++)
        for (Eigen::Index b = 0; b <= a; b++)
            A(a, b) = A(b, a) = column_dot(j + a * stride, j + b * stride, n);
    return A;
}

Eigen::VectorXd transpose_times(const Eigen::Ref<const Eigen::MatrixXd> &A, const Eigen::Ref<const Eigen::VectorXd> &v)
{
    if (v.size() != A.rows())
        throw std::invalid_argument("transpose_times: v has " + std::to_string(v.size()) + " rows, A has " +
                                    std::to_string(A.rows()));
    const Eigen::Index n = A.rows(), u = A.cols();
    if (n * u > kDotEntries)
        return A.transpose() * v;
    Eigen::VectorXd g(u);
    for (Eigen::Index a = 0; a < u; a++)
        g(a) = column_dot(A.data() + a * A.outerStride(), v.data(), n);
    return g;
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
