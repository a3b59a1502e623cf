#include "table/interp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace zc::table {

const std::vector<Scheme> &all_schemes()
{
    static const std::vector<Scheme> s = {Scheme::parabolic, Scheme::natural, Scheme::pchip,
                                          Scheme::akima, Scheme::damped};
    return s;
}

const char *scheme_name(Scheme s)
{
    switch (s) {
    case Scheme::natural: return "natural";
    case Scheme::parabolic: return "parabolic";
    case Scheme::akima: return "akima";
    case Scheme::pchip: return "pchip";
    case Scheme::damped: return "damped";
    }
    return "?";
}

bool parse_scheme(const std::string &name, Scheme *out)
{
    for (Scheme s : all_schemes())
        if (name == scheme_name(s)) {
            *out = s;
            return true;
        }
    return false;
}

// Secant slopes m_i = (y_i+1 - y_i) / (x_i+1 - x_i).
static std::vector<double> secants(const std::vector<double> &x, const std::vector<double> &y)
{
    std::vector<double> m(x.size() - 1);
    for (size_t i = 0; i + 1 < x.size(); i++)
        m[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    return m;
}

// Natural spline slopes from the tridiagonal system (Thomas algorithm; diagonally dominant):
//   2 d_0 + d_1 = 3 m_0
//   h_i d_i-1 + 2 (h_i-1 + h_i) d_i + h_i-1 d_i+1 = 3 (h_i m_i-1 + h_i-1 m_i)
//   d_n-2 + 2 d_n-1 = 3 m_n-2
static std::vector<double> natural_slopes(const std::vector<double> &x, const std::vector<double> &y)
{
    const size_t n = x.size();
    const std::vector<double> m = secants(x, y);
    std::vector<double> a(n, 0), b(n, 2), c(n, 0), r(n);
    c[0] = 1;
    r[0] = 3 * m[0];
    for (size_t i = 1; i + 1 < n; i++) {
        const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
        a[i] = h1;
        b[i] = 2 * (h0 + h1);
        c[i] = h0;
        r[i] = 3 * (h1 * m[i - 1] + h0 * m[i]);
    }
    a[n - 1] = 1;
    r[n - 1] = 3 * m[n - 2];
    for (size_t i = 1; i < n; i++) {
        const double w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        r[i] -= w * r[i - 1];
    }
    std::vector<double> d(n);
    d[n - 1] = r[n - 1] / b[n - 1];
    for (size_t i = n - 1; i-- > 0;)
        d[i] = (r[i] - c[i] * d[i + 1]) / b[i];
    return d;
}

// Slope at x_i of the parabola through nodes j, j+1, j+2 (Lagrange form, differentiated).
static double parabola_slope(const std::vector<double> &x, const std::vector<double> &y, size_t j,
                             size_t i)
{
    const double x0 = x[j], x1 = x[j + 1], x2 = x[j + 2], t = x[i];
    return y[j] * ((t - x1) + (t - x2)) / ((x0 - x1) * (x0 - x2)) +
           y[j + 1] * ((t - x0) + (t - x2)) / ((x1 - x0) * (x1 - x2)) +
           y[j + 2] * ((t - x0) + (t - x1)) / ((x2 - x0) * (x2 - x1));
}

static std::vector<double> parabolic_slopes(const std::vector<double> &x,
                                            const std::vector<double> &y)
{
    const size_t n = x.size();
    std::vector<double> d(n);
    for (size_t i = 0; i < n; i++)
        d[i] = parabola_slope(x, y, i == 0 ? 0 : std::min(i - 1, n - 3), i);
    return d;
}

// Akima: secants extended by two linearly extrapolated ones at each end; the slope at a node
// weights its two adjacent secants by the change of the secants on the far sides.
static std::vector<double> akima_slopes(const std::vector<double> &x, const std::vector<double> &y)
{
    const size_t n = x.size();
    const std::vector<double> m = secants(x, y);
    std::vector<double> e(n + 3); // e[k + 2] = m[k]
    for (size_t k = 0; k + 1 < n; k++)
        e[k + 2] = m[k];
    e[1] = 2 * e[2] - e[3];
    e[0] = 2 * e[1] - e[2];
    e[n + 1] = 2 * e[n] - e[n - 1];
    e[n + 2] = 2 * e[n + 1] - e[n];
    std::vector<double> d(n);
    for (size_t i = 0; i < n; i++) {
        const double w1 = std::fabs(e[i + 3] - e[i + 2]), w2 = std::fabs(e[i + 1] - e[i]);
        const double scale = std::fabs(e[i + 1]) + std::fabs(e[i + 2]);
        if (w1 + w2 <= 1e-14 * scale) // flat neighbourhood: plain average
            d[i] = 0.5 * (e[i + 1] + e[i + 2]);
        else
            d[i] = (w1 * e[i + 1] + w2 * e[i + 2]) / (w1 + w2);
    }
    return d;
}

// Monotone cubic (Fritsch-Carlson 1980; interior weights of Fritsch-Butland 1984, as in
// common "pchip" implementations): zero slope at local extrema, a weighted harmonic mean of
// the secants elsewhere; three-point ends limited to preserve shape.
static std::vector<double> pchip_slopes(const std::vector<double> &x, const std::vector<double> &y)
{
    const size_t n = x.size();
    const std::vector<double> m = secants(x, y);
    std::vector<double> d(n, 0);
    for (size_t i = 1; i + 1 < n; i++) {
        const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
        if (m[i - 1] * m[i] <= 0)
            continue;
        const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
        d[i] = (w1 + w2) / (w1 / m[i - 1] + w2 / m[i]);
    }
    auto end_slope = [](double h0, double h1, double m0, double m1) {
        double s = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if (s * m0 <= 0)
            s = 0;
        else if (m0 * m1 <= 0 && std::fabs(s) > std::fabs(3 * m0))
            s = 3 * m0;
        return s;
    };
    d[0] = end_slope(x[1] - x[0], x[2] - x[1], m[0], m[1]);
    d[n - 1] = end_slope(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], m[n - 2], m[n - 3]);
    return d;
}

// Damped chord (interp.h): the chord slope blended with pchip's interior (Fritsch-Butland)
// slope, which is 0 where the neighbouring secants differ in sign; the end secants at the ends.
static std::vector<double> damped_slopes(const std::vector<double> &x, const std::vector<double> &y)
{
    const size_t n = x.size();
    const std::vector<double> m = secants(x, y);
    std::vector<double> d(n);
    for (size_t i = 1; i + 1 < n; i++) {
        const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
        const double chord = (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1]);
        double mono = 0;
        if (m[i - 1] * m[i] > 0) {
            const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
            mono = (w1 + w2) / (w1 / m[i - 1] + w2 / m[i]);
        }
        d[i] = kDampedChord * chord + (1 - kDampedChord) * mono;
    }
    d[0] = m[0];
    d[n - 1] = m[n - 2];
    return d;
}

std::vector<double> node_slopes(Scheme scheme, const std::vector<double> &x,
                                const std::vector<double> &y)
{
    if (x.size() != y.size() || x.empty())
        throw std::invalid_argument("node_slopes: x and y must be non-empty and of equal length");
    if (x.size() == 1)
        return {0.0};
    if (x.size() == 2) {
        const double s = (y[1] - y[0]) / (x[1] - x[0]);
        return {s, s};
    }
    switch (scheme) {
    case Scheme::natural: return natural_slopes(x, y);
    case Scheme::parabolic: return parabolic_slopes(x, y);
    case Scheme::akima: return akima_slopes(x, y);
    case Scheme::pchip: return pchip_slopes(x, y);
    case Scheme::damped: return damped_slopes(x, y);
    }
    throw std::invalid_argument("node_slopes: unknown scheme");
}

// Cell index i with x[i] <= t <= x[i+1] after clamping, and the clamped t.
static size_t cell_of(const std::vector<double> &x, double *t)
{
    *t = std::min(std::max(*t, x.front()), x.back());
    const size_t hi = size_t(std::upper_bound(x.begin(), x.end(), *t) - x.begin());
    return std::min(hi == 0 ? 0 : hi - 1, x.size() - 2);
}

double hermite_at(const std::vector<double> &x, const std::vector<double> &y,
                  const std::vector<double> &slopes, double t)
{
    if (x.size() == 1)
        return y[0];
    const size_t i = cell_of(x, &t);
    const double h = x[i + 1] - x[i], s = (t - x[i]) / h, s2 = s * s, s3 = s2 * s;
    const double h1 = 3 * s2 - 2 * s3;
    return (1 - h1) * y[i] + h1 * y[i + 1] + h * (s3 - 2 * s2 + s) * slopes[i] +
           h * (s3 - s2) * slopes[i + 1];
}

double linear_at(const std::vector<double> &x, const std::vector<double> &y, double t)
{
    if (x.size() == 1)
        return y[0];
    const size_t i = cell_of(x, &t);
    const double s = (t - x[i]) / (x[i + 1] - x[i]);
    return (1 - s) * y[i] + s * y[i + 1];
}

} // namespace zc::table
