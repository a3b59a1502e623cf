// One-dimensional derivative schemes for the table builder (tables/FORMAT.md).
//
// Each scheme gives the slope at every node of a curve y(x) sampled at strictly increasing x;
// the table stores those slopes and lib evaluates the cubic Hermite between nodes:
//   y(x) = H0(s) y_i + H1(s) y_i+1 + h K0(s) d_i + h K1(s) d_i+1,  h = x_i+1 - x_i, s = (x - x_i)/h
// with H0 = 2s^3 - 3s^2 + 1, H1 = 1 - H0, K0 = s^3 - 2s^2 + s, K1 = s^3 - s^2.
// Every scheme is exact for straight lines; with one node the slope is 0, with two every
// scheme gives the secant.
#pragma once

#include <string>
#include <vector>

namespace zc::table {

enum class Scheme {
    natural,   // natural cubic spline: C2, zero second derivative at both ends
    parabolic, // slope of the parabola through i-1, i, i+1 (one-sided at the ends)
    akima,     // Akima 1970: neighbouring slopes weighted by how much their neighbours change
    pchip,     // monotone piecewise cubic: Fritsch-Carlson with Fritsch-Butland weights
    damped,    // damped chord: kDampedChord x the chord slope (y_i+1 - y_i-1) / (x_i+1 - x_i-1)
               // plus the rest x pchip's interior slope (0 at a local extremum); the end
               // cells' secants at the ends. Local, exact for straight lines.
};

// Weight of the chord (Catmull-Rom) slope in Scheme::damped; the rest goes to the monotone
// slope, which damps the overshoot of a chord slope between unevenly spaced, noisy nodes.
// 0.6 was the best of 0.4 .. 1.0 on lensfun's database, makers A-M only, over 1/f
// (bench/bench_lensfun.cpp).
constexpr double kDampedChord = 0.6;

// Every scheme, simplest first: the builder's order of preference (builder.h). parabolic
// (local, linear in the data, exact for quadratics), natural (linear, global), pchip and akima
// (nonlinear in the data); damped last, so that where the others tie it is not
// preferred; over a zoom axis of focal lengths it is the builder's default (build_table).
const std::vector<Scheme> &all_schemes();
const char *scheme_name(Scheme s);
// Parses a scheme name; false when it is none of them.
bool parse_scheme(const std::string &name, Scheme *out);

// Node slopes dy/dx by `scheme`. x strictly increasing, x.size() == y.size() >= 1.
std::vector<double> node_slopes(Scheme scheme, const std::vector<double> &x,
                                const std::vector<double> &y);

// Cubic Hermite interpolation of (x, y, slopes) at t, clamped to [x.front(), x.back()].
double hermite_at(const std::vector<double> &x, const std::vector<double> &y,
                  const std::vector<double> &slopes, double t);

// Piecewise-linear interpolation at t, clamped to [x.front(), x.back()].
double linear_at(const std::vector<double> &x, const std::vector<double> &y, double t);

} // namespace zc::table
