#include "adjust/snooping.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace zc::adjust {

double family_wise_critical(double alpha, int tests)
{
    if (!(alpha > 0 && alpha < 1) || tests < 1)
        throw std::invalid_argument("family_wise_critical: alpha must be in (0, 1) and tests >= 1");
    // Per-test rate without cancellation: 1 - (1 - alpha)^(1/n) = -expm1(log1p(-alpha) / n).
    const double per_test = -std::expm1(std::log1p(-alpha) / tests);
    // Two-sided: P(|Z| > c) = erfc(c / sqrt 2) = per_test; erfc is decreasing, bisect on [0, 40].
    double lo = 0, hi = 40;
    for (int i = 0; i < 200 && hi - lo > 1e-12; i++) {
        const double mid = 0.5 * (lo + hi);
        if (std::erfc(mid / std::sqrt(2.0)) > per_test)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

namespace {

void check_options(const SnoopingOptions &snooping)
{
    if (snooping.critical != 0 && !(std::isfinite(snooping.critical) && snooping.critical > 0))
        throw InputError("data snooping: the critical value must be a finite number > 0");
    if (snooping.critical == 0 && !(snooping.alpha > 0 && snooping.alpha < 1))
        throw InputError("data snooping: alpha must be in (0, 1)");
}

// The tests and removals after the first adjustment (out.result, out.cleaned set).
void snoop(const Problem &problem, const Options &opt, const SnoopingOptions &snooping, SnoopingResult &out);

} // namespace

SnoopingResult adjust_with_data_snooping(const Problem &problem, const Parameters &initial, const Options &options,
                                         const SnoopingOptions &snooping)
{
    check_options(snooping);
    SnoopingResult out;
    out.cleaned = problem;
    Options opt = options;
    opt.statistics = true;
    out.result = adjust(out.cleaned, initial, opt);
    snoop(problem, opt, snooping, out);
    return out;
}

SnoopingResult data_snooping_from(const Problem &problem, Result first, const Options &options,
                                  const SnoopingOptions &snooping)
{
    check_options(snooping);
    const auto &pts = first.statistics.points;
    bool complete = pts.size() == problem.images.size();
    for (size_t j = 0; complete && j < pts.size(); j++)
        complete = pts[j].size() == problem.images[j].points.size();
    if (!complete)
        throw std::invalid_argument("data_snooping_from: the first adjustment has no statistics for every point");
    SnoopingResult out;
    out.cleaned = problem;
    out.result = std::move(first);
    Options opt = options;
    opt.statistics = true;
    snoop(problem, opt, snooping, out);
    return out;
}

namespace {

void snoop(const Problem &problem, const Options &opt, const SnoopingOptions &snooping, SnoopingResult &out)
{
    out.first = out.result;
    out.tests = out.result.statistics.equations;
    out.family_wise = snooping.critical == 0;
    out.alpha = out.family_wise ? snooping.alpha : 0;
    out.critical = out.family_wise ? family_wise_critical(snooping.alpha, std::max(1, out.tests)) : snooping.critical;
    size_t total = 0;
    for (const auto &im : problem.images)
        total += im.points.size();
    const size_t max_removed = size_t(snooping.max_fraction * double(total));
    while (out.removed.size() < max_removed) {
        const auto &pts = out.result.statistics.points;
        // The worst point of each image above the critical value.
        std::vector<std::pair<size_t, size_t>> batch;
        std::vector<double> batch_w;
        for (size_t j = 0; j < pts.size(); j++) {
            if (out.cleaned.images[j].points.size() <= snooping.min_points_per_image)
                continue;
            double worst = out.critical;
            size_t wk = 0;
            bool found = false;
            for (size_t k = 0; k < pts[j].size(); k++) {
                const double w = pts[j][k].w_test.cwiseAbs().maxCoeff();
                if (w > worst) {
                    worst = w;
                    wk = k;
                    found = true;
                }
            }
            if (found) {
                batch.emplace_back(j, wk);
                batch_w.push_back(worst);
            }
        }
        if (batch.empty())
            break;
        // Within the cap, the largest |w| first.
        std::vector<size_t> order(batch.size());
        for (size_t i = 0; i < order.size(); i++)
            order[i] = i;
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return batch_w[a] > batch_w[b]; });
        if (order.size() > max_removed - out.removed.size())
            order.resize(max_removed - out.removed.size());
        out.rounds++;
        std::vector<std::vector<bool>> drop(out.cleaned.images.size());
        for (size_t j = 0; j < drop.size(); j++)
            drop[j].assign(out.cleaned.images[j].points.size(), false);
        for (size_t i : order) {
            const auto [j, k] = batch[i];
            const auto &img = out.cleaned.images[j];
            RemovedPoint rp;
            rp.image = img.name;
            rp.point = img.points[k].point;
            rp.line = img.points[k].line;
            rp.w = batch_w[i];
            rp.residual = pts[j][k].residual;
            rp.round = out.rounds;
            out.removed.push_back(rp);
            drop[j][k] = true;
        }
        for (size_t j = 0; j < drop.size(); j++) {
            auto &points = out.cleaned.images[j].points;
            std::vector<ImagePoint> kept;
            kept.reserve(points.size());
            for (size_t k = 0; k < points.size(); k++)
                if (!drop[j][k])
                    kept.push_back(points[k]);
            points.swap(kept);
        }
        out.result = adjust_known_ids(out.cleaned, out.result.parameters, opt); // a subset of the first
    }
}

} // namespace

} // namespace zc::adjust
