#include "detect/crossfit_bench.h"

#include <chrono>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "detect/crossfit.h"
#include "render/scenes.h"

namespace zc {

Target cross_fit_grid(int rows, int cols)
{
    TargetParams tp;
    tp.rows = rows;
    tp.cols = cols;
    tp.spacing = 20;
    tp.line_width = 1.0;
    return make_target(TargetKind::grid, tp);
}

CrossBenchResult run_cross_benchmark(int scenes, unsigned seed)
{
    Target grid = cross_fit_grid(5, 7);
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

SigmaCheck run_sigma_check(int crosses, int realisations, double blur, double noise, unsigned seed)
{
    Target grid = cross_fit_grid(3, 3);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    SigmaCheck r;
    double sex = 0, sey = 0, ssx = 0, ssy = 0, sz = 0;
    for (int c = 0; c < crosses; c++) {
        Camera cam;
        cam.width = cam.height = 96;
        cam.in = zc_intrinsics{47.5 + 0.5 * uni(rng), 47.5 + 0.5 * uni(rng), 800, 800, 200, 0, 0, 0, 0, 0, 0};
        const double tilt = 0.4 * std::fabs(uni(rng)), az = M_PI * uni(rng);
        const Vec3 at = {20 + 0.2 * uni(rng), 20 + 0.2 * uni(rng), 0};
        const Vec3 eye = {at[0] + 300 * std::sin(tilt) * std::cos(az), at[1] + 300 * std::sin(tilt) * std::sin(az),
                          300 * std::cos(tilt)};
        cam.pose = pose_looking_at(eye, at, 0.8 * uni(rng), {0, 1, 0});
        RenderOptions o;
        o.blur_sigma = blur;
        o.noise_sigma = noise;
        o.supersample = 12;
        cv::Mat analog = render_analog(grid, cam, o);
        Observation truth;
        for (const Observation &t : ground_truth(grid, cam, "cross"))
            if (t.point == "1_1")
                truth = t;
        if (truth.point.empty())
            continue;
        for (int k = 0; k < realisations; k++) {
            o.seed = seed * 1000003u + static_cast<unsigned>(c * realisations + k);
            cv::Mat img = capture_frames(analog, o);
            CrossFit f = fit_cross(img, truth.x + 0.5 * uni(rng), truth.y + 0.5 * uni(rng));
            r.fits++;
            if (!f.ok) {
                r.failed++;
                continue;
            }
            double ex = f.x - truth.x, ey = f.y - truth.y;
            sex += ex * ex;
            sey += ey * ey;
            ssx += f.sigma_x * f.sigma_x;
            ssy += f.sigma_y * f.sigma_y;
            sz += (ex * ex) / (f.sigma_x * f.sigma_x) + (ey * ey) / (f.sigma_y * f.sigma_y);
        }
    }
    int ok = r.fits - r.failed;
    if (ok > 0) {
        r.rms_error_x = std::sqrt(sex / ok);
        r.rms_error_y = std::sqrt(sey / ok);
        r.rms_sigma_x = std::sqrt(ssx / ok);
        r.rms_sigma_y = std::sqrt(ssy / ok);
        r.rms_z = std::sqrt(sz / (2 * ok));
    }
    return r;
}

} // namespace zc
