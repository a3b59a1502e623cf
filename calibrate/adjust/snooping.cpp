#include "adjust/snooping.h"

#include <cmath>

namespace zc::adjust {

SnoopingResult adjust_with_data_snooping(const Problem &problem, const Parameters &initial, const Options &options,
                                         const SnoopingOptions &snooping)
{
    SnoopingResult out;
    out.cleaned = problem;
    Options opt = options;
    opt.statistics = true;
    out.result = adjust(out.cleaned, initial, opt);
    size_t total = 0;
    for (const auto &im : problem.images)
        total += im.points.size();
    const size_t max_removed = size_t(snooping.max_fraction * double(total));
    while (out.removed.size() < max_removed) {
        double worst = snooping.critical;
        size_t wj = 0, wk = 0;
        bool found = false;
        const auto &pts = out.result.statistics.points;
        for (size_t j = 0; j < pts.size(); j++) {
            if (out.cleaned.images[j].points.size() <= snooping.min_points_per_image)
                continue;
            for (size_t k = 0; k < pts[j].size(); k++) {
                double w = pts[j][k].w_test.cwiseAbs().maxCoeff();
                if (w > worst) {
                    worst = w;
                    wj = j;
                    wk = k;
                    found = true;
                }
            }
        }
        if (!found)
            break;
        auto &img = out.cleaned.images[wj];
        RemovedPoint rp;
        rp.image = img.name;
        rp.point = img.points[wk].point;
        rp.line = img.points[wk].line;
        rp.w = worst;
        rp.residual = pts[wj][wk].residual;
        out.removed.push_back(rp);
        img.points.erase(img.points.begin() + long(wk));
        out.result = adjust(out.cleaned, out.result.parameters, opt);
    }
    return out;
}

} // namespace zc::adjust
