#include "detect/lines.h"

#include <cmath>

#include "linalg/dense.h"

namespace zc {

LineIntersection intersect_fitted_lines(const Eigen::VectorXd &p, const Eigen::MatrixXd &C, int il1, int it1,
                                        int il2, int it2)
{
    LineIntersection out;
    double c1 = std::cos(p(it1)), s1 = std::sin(p(it1)), c2 = std::cos(p(it2)), s2 = std::sin(p(it2));
    double det = c1 * s2 - s1 * c2;
    if (std::fabs(det) < std::sin(15 * M_PI / 180))
        return out;
    double l1 = p(il1), l2 = p(il2);
    out.x = (-l1 * s2 + l2 * s1) / det;
    out.y = (-c1 * l2 + c2 * l1) / det;
    // A^-1 = [s2 -s1; -c2 c1] / det; columns of G written out (Eigen's fixed-size products
    // into dynamic columns trip GCC 12's -Wstringop-overread).
    const double ai[2][2] = {{s2 / det, -s1 / det}, {-c2 / det, c1 / det}};
    const double w1 = -s1 * out.x + c1 * out.y, w2 = -s2 * out.x + c2 * out.y;
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(2, p.size());
    for (int r = 0; r < 2; r++) {
        G(r, il1) = -ai[r][0];
        G(r, il2) = -ai[r][1];
        G(r, it1) = -ai[r][0] * w1;
        G(r, it2) = -ai[r][1] * w2;
    }
    out.cov = linalg::congruence(G, C); // G C G', in linalg's shared kernel
    out.ok = out.cov.allFinite() && out.cov(0, 0) >= 0 && out.cov(1, 1) >= 0;
    return out;
}

} // namespace zc
