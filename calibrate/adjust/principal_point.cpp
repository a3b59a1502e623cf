#include "adjust/principal_point.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace zc::adjust {

namespace {

// A symmetric 2 x 2 matrix's eigenvalues lo <= hi and the unit eigenvector of hi, in closed
// form (the eigenvector of lo is its perpendicular). Eigen's iterative solver does the same
// and costs more to compile than the rest of this file together.
void symmetric_2x2(const Eigen::Matrix2d &S, double *lo, double *hi, Eigen::Vector2d *major)
{
    const double a = S(0, 0), b = 0.5 * (S(0, 1) + S(1, 0)), c = S(1, 1);
    const double mean = 0.5 * (a + c), half = std::hypot(0.5 * (a - c), b);
    *lo = mean - half;
    *hi = mean + half;
    const double t = 0.5 * std::atan2(2 * b, a - c);
    *major = Eigen::Vector2d(std::cos(t), std::sin(t));
}

} // namespace

PrincipalPoint principal_point_by_zooming(const Problem &problem, double min_extent)
{
    const std::string src = problem.source.empty() ? std::string("observations") : problem.source;
    std::map<std::string, std::vector<Eigen::Vector2d>> tracks;
    for (const auto &im : problem.images)
        for (const auto &pt : im.points) {
            if (!pt.x.allFinite())
                throw InputError(src + (pt.line > 0 ? ":" + std::to_string(pt.line) : std::string()) + ": point '" +
                                 pt.point + "' has a non-finite coordinate");
            tracks[pt.point].push_back(pt.x);
        }
    PrincipalPoint pp;
    Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (const auto &t : tracks) {
        const auto &xs = t.second;
        if (xs.size() < 2) {
            pp.skipped++;
            continue;
        }
        ZoomLine l;
        l.point = t.first;
        l.samples = int(xs.size());
        for (const auto &x : xs)
            l.centroid += x;
        l.centroid /= double(xs.size());
        Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
        for (const auto &x : xs)
            S += (x - l.centroid) * (x - l.centroid).transpose();
        double lo_s, hi_s;
        Eigen::Vector2d dir;
        symmetric_2x2(S, &lo_s, &hi_s, &dir); // dir: the track's direction (largest spread)
        l.normal = Eigen::Vector2d(-dir(1), dir(0));
        double lo = 0, hi = 0;
        for (const auto &x : xs) {
            double s = dir.dot(x - l.centroid);
            lo = std::min(lo, s);
            hi = std::max(hi, s);
        }
        l.extent = hi - lo;
        if (!(l.extent >= min_extent)) {
            pp.skipped++;
            continue;
        }
        N += l.normal * l.normal.transpose();
        b += l.normal * l.normal.dot(l.centroid);
        pp.lines.push_back(l);
    }
    const int L = int(pp.lines.size());
    if (L < 3) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%g", min_extent);
        throw InputError(src + ": only " + std::to_string(L) + " point tracks move by " + buf +
                         " px or more across the zoom steps; the principal point needs at least 3 lines");
    }
    double lo, hi;
    Eigen::Vector2d major;
    symmetric_2x2(N, &lo, &hi, &major);
    if (!(lo > 1e-6 * hi))
        throw InputError(src + ": the zoom lines are (nearly) parallel: x0 and y0 cannot be separated along them");
    pp.xy = N.inverse() * b; // 2 x 2: Eigen's closed-form inverse
    double sum = 0;
    for (auto &l : pp.lines) {
        l.distance = l.normal.dot(pp.xy - l.centroid);
        sum += l.distance * l.distance;
    }
    pp.sigma0 = std::sqrt(sum / (L - 2));
    pp.covariance = pp.sigma0 * pp.sigma0 * N.inverse();
    return pp;
}

} // namespace zc::adjust
