#include "detect/crossfit_bench.h"

#include <chrono>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "detect/crossfit.h"
#include "render/scenes.h"

namespace zc {

CrossBenchResult run_cross_benchmark(int scenes, unsigned seed)
{
    TargetParams tp;
    tp.rows = 5;
    tp.cols = 7;
    tp.spacing = 20;
    tp.line_width = 1.0;
    Target grid = make_target(TargetKind::grid, tp);
    SceneSpec spec;
    spec.at = {60, 40, 0};
    spec.up = {0, 1, 0};
    spec.a1 = 0.01;
    spec.distance = 300;
    spec.seed = seed;
    RenderOptions opt;
    opt.blur_sigma = 0.8;
    opt.noise_sigma = 2;
    // 6 x 6 samples: the renderer's own aliasing error (zero-mean, N-rooks) stays near
    // 0.003 px; at 4 x 4 it is 0.008 px and would be measured as the fit's error
    opt.supersample = 6;
    opt.seed = seed;
    std::vector<Scene> views = render_scenes(grid, spec, opt, scenes);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jiggle(-0.7, 0.7);
    CrossBenchResult r;
    double se_fit = 0, se_cv = 0, t_fit = 0, t_cv = 0, sum_sigma = 0;
    using clock = std::chrono::steady_clock;
    for (const Scene &s : views) {
        const int H = s.image.rows;
        for (const Observation &o : inside_windows(s.truth, s.camera, 15)) {
            double x0 = o.x + jiggle(rng), y0 = o.y + jiggle(rng);
            auto t0 = clock::now();
            CrossFit f = fit_cross(s.image, x0, y0);
            auto t1 = clock::now();
            std::vector<cv::Point2f> pt{cv::Point2f(static_cast<float>(x0), static_cast<float>((H - 1) - y0))};
            cv::cornerSubPix(s.image, pt, cv::Size(15, 15), cv::Size(-1, -1),
                             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
            auto t2 = clock::now();
            t_fit += std::chrono::duration<double, std::nano>(t1 - t0).count();
            t_cv += std::chrono::duration<double, std::nano>(t2 - t1).count();
            r.points++;
            double ecv = std::hypot(pt[0].x - o.x, ((H - 1) - pt[0].y) - o.y);
            se_cv += ecv * ecv;
            r.max_cv = std::max(r.max_cv, ecv);
            if (!f.ok) {
                r.failed_fit++;
                continue;
            }
            double e = std::hypot(f.x - o.x, f.y - o.y);
            se_fit += e * e;
            r.max_fit = std::max(r.max_fit, e);
            sum_sigma += f.sigma;
        }
    }
    int ok = r.points - r.failed_fit;
    r.rms_fit = ok > 0 ? std::sqrt(se_fit / ok) : 0;
    r.rms_cv = r.points > 0 ? std::sqrt(se_cv / r.points) : 0;
    r.ns_fit = r.points > 0 ? t_fit / r.points : 0;
    r.ns_cv = r.points > 0 ? t_cv / r.points : 0;
    r.mean_sigma = ok > 0 ? sum_sigma / ok : 0;
    return r;
}

} // namespace zc
