#include "adjust/robust.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "adjust/collinearity.h"
#include "cli/parallel.h"

namespace zc::adjust {

namespace {

constexpr double kGross = 20;    // robust sigmas: a point beyond is set aside (step 2)
constexpr double kCauchy = 2.385; // Cauchy constant, 95 % efficiency at the normal
constexpr double kFloor = 1e-10;  // smallest weight factor (adjust() needs weights > 0)

// Normalised residual |v| sqrt(weight) of every point at `p` (infinity behind the camera).
std::vector<std::vector<double>> normalised_residuals(const Problem &problem, const Parameters &p,
                                                      std::vector<std::vector<Eigen::Vector2d>> *v = nullptr)
{
    std::vector<std::vector<double>> e(problem.images.size());
    if (v)
        v->assign(problem.images.size(), {});
    const zc_intrinsics in = to_zc(p.intrinsics, problem.r0);
    size_t points = 0;
    for (const auto &im : problem.images)
        points += im.points.size();
    // Each image on every core for a large problem, stored by index (the same as one thread's).
    cli::parallel_for(problem.images.size(), cli::jobs_for_points(points), [&](size_t j) {
        PoseFrame frame;
        const bool ok = make_pose_frame(p.poses[j], &frame) == ZC_OK;
        for (const auto &pt : problem.images[j].points) {
            Eigen::Vector2d r = Eigen::Vector2d::Constant(INFINITY);
            if (ok && collinearity(in, frame, pt.X, pt.x, &r, nullptr, nullptr) != ZC_OK)
                r = Eigen::Vector2d::Constant(INFINITY);
            e[j].push_back(r.allFinite() ? r.norm() * std::sqrt(pt.weight) : INFINITY);
            if (v)
                (*v)[j].push_back(r);
        }
    });
    return e;
}

// Robust scale of the per-coordinate normalised residual: for 2-D Gaussian errors of sigma s
// per coordinate the median of the norm is s sqrt(2 ln 2) = 1.1774 s.
double robust_scale(const std::vector<std::vector<double>> &e)
{
    std::vector<double> all;
    for (const auto &im : e)
        all.insert(all.end(), im.begin(), im.end());
    if (all.empty())
        return 0;
    std::nth_element(all.begin(), all.begin() + long(all.size() / 2), all.end());
    return all[all.size() / 2] / 1.1774;
}

} // namespace

SnoopingResult adjust_robustly(const Problem &problem, const Parameters &initial, const Options &options,
                               const SnoopingOptions &snooping)
{
    size_t total = 0;
    for (const auto &im : problem.images)
        total += im.points.size();
    const size_t max_removed = size_t(snooping.max_fraction * double(total));
    if (max_removed == 0)
        return adjust_with_data_snooping(problem, initial, options, snooping);

    // 1. Robust pass.
    Parameters p = initial;
    Problem w = problem;
    Options ro = options;
    ro.statistics = false;
    ro.full_covariance = false;
    ro.max_iterations = 50;
    // Weights from the residuals at `p`; false when there is no scale (exact data).
    std::vector<std::vector<double>> e;
    double s = 0;
    auto reweight = [&]() {
        e = normalised_residuals(problem, p);
        s = robust_scale(e);
        if (!(s > 0) || !std::isfinite(s))
            return false;
        for (size_t j = 0; j < problem.images.size(); j++)
            for (size_t i = 0; i < problem.images[j].points.size(); i++) {
                const double t = e[j][i] / (kCauchy * s);
                const double f = std::isfinite(t) ? 1 / (1 + t * t) : 0;
                w.images[j].points[i].weight = problem.images[j].points[i].weight * std::max(f, kFloor);
            }
        return true;
    };
    // The first weights from the (robust) initial values, so that no round of the pass ever
    // has a gross blunder at full weight.
    if (p.poses.size() != problem.images.size() || !reweight())
        return adjust_with_data_snooping(problem, initial, options, snooping);
    // Every point within half the gross limit already at the initial values: nothing to hold
    // back, so the first round is plain least squares (every weight as given). On clean data
    // its estimate is then the least-squares one the data snooping starts from, which converges
    // at its first step instead of re-converging from the reweighted estimate. A point beyond
    // the limit at the first round's estimate still sends the rounds on, reweighted.
    auto moderate_at = [&]() {
        for (const auto &im : e)
            for (double x : im)
                if (!(x <= 0.5 * kGross * s))
                    return false;
        return true;
    };
    const bool plain = moderate_at();
    if (plain)
        for (size_t j = 0; j < problem.images.size(); j++)
            for (size_t i = 0; i < problem.images[j].points.size(); i++)
                w.images[j].points[i].weight = problem.images[j].points[i].weight;
    // That first round is then the data snooping's own first adjustment (every point at its
    // weight, the snooping's options, statistics included): when no later round follows and no
    // point is set aside, the snooping goes on from it instead of adjusting again.
    std::optional<Result> first;
    // Iteratively reweighted: the first round adjusts to convergence, each later one takes one
    // Gauss-Newton step at the new weights (the fixed point is the same). The rounds end when a
    // reweighting moves the estimate by less than the adjustment's convergence tolerance
    // (Options::sigma_tolerance of every standard deviation): the weights have settled. The
    // estimate only starts the least squares below and sorts out the gross points (20 robust
    // sigmas), neither of which a further refinement would change.
    for (int round = 0; round < 8; round++) {
        bool settled = false;
        try {
            // The first round checks the problem; the others adjust the same points reweighted.
            Options rr = ro;
            if (round > 0)
                rr.max_iterations = 1;
            if (round == 0 && plain) {
                rr = options;
                rr.statistics = true;
            }
            Result r = round == 0 ? adjust(w, p, rr) : adjust_known_ids(w, p, rr);
            if (!r.parameters.intrinsics.allFinite())
                break;
            p = r.parameters;
            settled = round > 0 && r.converged && r.iterations == 1;
            if (round == 0 && plain)
                first = std::move(r);
            else
                first.reset();
        } catch (const InputError &) {
            break; // not separable at these weights, a point behind the camera: keep the last estimate
        }
        if (!reweight() || settled)
            break;
        // Every point within half the gross limit: no point is a gross blunder at this estimate,
        // and the reweighting (which only lowers the weights of the largest residuals, all
        // moderate here) would not make one; the data snooping that follows tests every point.
        if (moderate_at())
            break;
    }
    // e and s are those of p: every way out of the rounds has just reweighted at p.
    if (e.empty() || !(s > 0) || !std::isfinite(s))
        return adjust_with_data_snooping(problem, p.poses.size() == problem.images.size() ? p : initial, options,
                                         snooping);

    // 2. The gross points, worst first, within the limits.
    struct Gross {
        size_t image, index;
        double e;
    };
    std::vector<Gross> gross;
    for (size_t j = 0; j < e.size(); j++)
        for (size_t i = 0; i < e[j].size(); i++)
            if (e[j][i] > kGross * s)
                gross.push_back({j, i, e[j][i]});
    std::sort(gross.begin(), gross.end(), [](const Gross &a, const Gross &b) { return a.e > b.e; });
    std::vector<size_t> left(problem.images.size());
    for (size_t j = 0; j < left.size(); j++)
        left[j] = problem.images[j].points.size();
    std::vector<std::vector<char>> aside(problem.images.size());
    for (size_t j = 0; j < aside.size(); j++)
        aside[j].assign(problem.images[j].points.size(), 0);
    size_t n_aside = 0;
    for (const Gross &g : gross) {
        if (n_aside >= max_removed)
            break;
        if (left[g.image] <= snooping.min_points_per_image)
            continue;
        aside[g.image][g.index] = 1;
        left[g.image]--;
        n_aside++;
    }
    if (n_aside == 0)
        return first ? data_snooping_from(problem, std::move(*first), options, snooping)
                     : adjust_with_data_snooping(problem, p, options, snooping);

    // 3 and 4: snooping without the points set aside; take back those the final adjustment
    // accepts, until none is taken back.
    for (;;) {
        Problem rest = problem;
        size_t kept_total = 0;
        for (size_t j = 0; j < rest.images.size(); j++) {
            auto &pts = rest.images[j].points;
            std::vector<ImagePoint> keep;
            for (size_t i = 0; i < pts.size(); i++)
                if (!aside[j][i])
                    keep.push_back(pts[i]);
            pts = std::move(keep);
            kept_total += pts.size();
        }
        SnoopingOptions so = snooping;
        so.max_fraction = kept_total > 0 ? double(max_removed - n_aside) / double(kept_total) : 0;
        SnoopingResult sr = adjust_with_data_snooping(rest, p, options, so);
        const double sigma0 = sr.result.statistics.sigma0 > 0 ? sr.result.statistics.sigma0 : 1;
        std::vector<std::vector<Eigen::Vector2d>> v;
        normalised_residuals(problem, sr.result.parameters, &v);
        bool taken_back = false;
        std::vector<RemovedPoint> set_aside;
        for (size_t j = 0; j < problem.images.size(); j++)
            for (size_t i = 0; i < problem.images[j].points.size(); i++) {
                if (!aside[j][i])
                    continue;
                const ImagePoint &pt = problem.images[j].points[i];
                const double wk = v[j][i].allFinite() ? v[j][i].cwiseAbs().maxCoeff() * std::sqrt(pt.weight) / sigma0
                                                      : INFINITY;
                if (wk <= sr.critical) { // the critical value the snooping used (family-wise by default)
                    aside[j][i] = 0; // the final adjustment accepts it
                    n_aside--;
                    taken_back = true;
                    continue;
                }
                RemovedPoint rp;
                rp.image = problem.images[j].name;
                rp.point = pt.point;
                rp.line = pt.line;
                rp.w = wk;
                rp.residual = v[j][i].allFinite() ? v[j][i] : Eigen::Vector2d::Zero();
                set_aside.push_back(rp);
            }
        if (taken_back) {
            p = sr.result.parameters;
            continue;
        }
        std::sort(set_aside.begin(), set_aside.end(),
                  [](const RemovedPoint &a, const RemovedPoint &b) { return a.w > b.w; });
        sr.removed.insert(sr.removed.begin(), set_aside.begin(), set_aside.end());
        return sr;
    }
}

} // namespace zc::adjust
