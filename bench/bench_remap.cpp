// Image undistortion: zoomcal's bounded-memory remap (zoomcal/remap.h) against OpenCV's
// cv::initUndistortRectifyMap + cv::remap (CV_16SC2, INTER_LINEAR, BORDER_CONSTANT, one
// thread), same process, same frames, at 640x480, 768x576 and 1920x1080.
//
// Equivalent distortion. OpenCV's distortion maps ideal -> observed, ours is a function of
// the observed point, so they are not the same function. Two OpenCV set-ups are timed:
//   fitted  OpenCV coefficients (k1, k2, p1, p2, k3) fitted by linear least squares to our
//           model's ideal -> observed mapping (zc_distort_point) over the image; maps built
//           by cv::initUndistortRectifyMap. The fit's residual is printed: it is not exact.
//   exact   the map computed from our model exactly (zc_distort_point at every pixel), then
//           cv::convertMaps to CV_16SC2; the remap is the same cost, the map is exact, and
//           its output is compared pixel by pixel with ours.
// Our time per frame includes all map work (zc_remap_init's step probe and every grid node),
// because the zoom lens's intrinsics change with every frame. Ours (the library as linked:
// the AVX2 sampler where the CPU has it), our portable sampler (remap.c built again with
// ZC_NO_DISPATCH, bench_remap.mk) and OpenCV's remap run in alternating rounds, so all three
// see the same load; each round gives a ratio, and the medians are printed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "zoomcal/zoomcal.h"

// remap.c built with ZC_NO_DISPATCH, names prefixed zcb_ (bench/bench_remap.mk).
extern "C" {
int zcb_remap_init(zc_remap *plan, const zc_remap_config *cfg, void *work, size_t work_size);
int zcb_remap_rows(zc_remap *plan, const void *src, size_t src_size, size_t src_stride,
                   size_t first_row, size_t n_rows, void *dst, size_t dst_size, size_t dst_stride);
}

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Median of `reps` timings of f(), milliseconds.
template <class F> double median_ms(int reps, F f)
{
    std::vector<double> t;
    for (int i = 0; i < reps; i++) {
        const auto t0 = Clock::now();
        f();
        t.push_back(ms_since(t0));
    }
    return median(t);
}

// The 640x480 test lens of tests/lib/test_remap.c scaled to width w (about 6 px radial and
// 1 px decentring displacement at the corners at 640, proportionally more pixels above).
zc_intrinsics lens_for(int w, int h)
{
    const double s = w / 640.0;
    zc_intrinsics c;
    c.x0 = (w - 1) / 2.0 + 3 * s;
    c.y0 = (h - 1) / 2.0 - 3.5 * s;
    c.fx = 800 * s;
    c.fy = 805 * s;
    c.r0 = 200 * s;
    c.a1 = -5e-3;
    c.a2 = 1e-4;
    c.a3 = -1e-5;
    c.p1 = 3e-6 / s;
    c.p2 = -2e-6 / s;
    c.p3 = 1e-7 / (s * s);
    return c;
}

// A textured frame: smooth pattern plus noise, 8-bit.
cv::Mat make_frame(int w, int h)
{
    cv::Mat img(h, w, CV_8UC1);
    cv::RNG rng(12345);
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            const double v = 127.5 + 60 * std::sin(i / 5.9) * std::cos(j / 4.6) +
                             30 * std::sin((i + 2 * j) / 18.0) + rng.gaussian(5);
            img.at<uint8_t>(j, i) = cv::saturate_cast<uint8_t>(v);
        }
    return img;
}

// Our ideal o-xy pixel -> observed o-xy pixel, exactly.
bool observed_of(const zc_intrinsics &c, double xu, double yu, double &x, double &y)
{
    zc_real xo, yo;
    if (zc_distort_point(&c, xu, yu, &xo, &yo) != ZC_OK)
        return false;
    x = xo;
    y = yo;
    return true;
}

struct Fit {
    cv::Mat K, D;
    double rms_px = 0, max_px = 0;
};

// Least-squares OpenCV coefficients reproducing our ideal -> observed mapping, in OpenCV's
// image convention (y down, cy = (H-1) - y0). The model is linear in (k1, k2, p1, p2, k3).
Fit fit_opencv(const zc_intrinsics &c, int w, int h)
{
    Fit f;
    const double cx = c.x0, cy = (h - 1) - c.y0;
    f.K = (cv::Mat_<double>(3, 3) << c.fx, 0, cx, 0, c.fy, cy, 0, 0, 1);
    std::vector<cv::Point3d> rays;
    std::vector<cv::Point2d> seen;
    cv::Mat A(0, 5, CV_64F), b(0, 1, CV_64F);
    for (int gj = 0; gj <= 24; gj++)
        for (int gi = 0; gi <= 32; gi++) {
            const double u = gi * (w - 1) / 32.0, vcv = gj * (h - 1) / 24.0;
            double x, y;
            if (!observed_of(c, u, (h - 1) - vcv, x, y))
                continue;
            const double xn = (u - cx) / c.fx, yn = (vcv - cy) / c.fy;
            const double xd = (x - cx) / c.fx, yd = (((h - 1) - y) - cy) / c.fy;
            const double r2 = xn * xn + yn * yn;
            const cv::Mat rx = (cv::Mat_<double>(1, 5) << xn * r2, xn * r2 * r2, 2 * xn * yn,
                                r2 + 2 * xn * xn, xn * r2 * r2 * r2);
            const cv::Mat ry = (cv::Mat_<double>(1, 5) << yn * r2, yn * r2 * r2, r2 + 2 * yn * yn,
                                2 * xn * yn, yn * r2 * r2 * r2);
            A.push_back(rx);
            A.push_back(ry);
            b.push_back(xd - xn);
            b.push_back(yd - yn);
            rays.emplace_back(xn, yn, 1.0);
            seen.emplace_back(x, (h - 1) - y);
        }
    cv::Mat k;
    cv::solve(A, b, k, cv::DECOMP_SVD);
    // OpenCV order: k1, k2, p1, p2, k3
    f.D = (cv::Mat_<double>(1, 5) << k.at<double>(0), k.at<double>(1), k.at<double>(2),
           k.at<double>(3), k.at<double>(4));
    // Residual through OpenCV's own projection.
    std::vector<cv::Point2d> pred;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), f.K, f.D, pred);
    double ss = 0;
    for (size_t i = 0; i < pred.size(); i++) {
        const double e = cv::norm(pred[i] - seen[i]);
        ss += e * e;
        f.max_px = std::max(f.max_px, e);
    }
    f.rms_px = std::sqrt(ss / pred.size());
    return f;
}

// The exact map from our model: for each output (ideal) pixel the observed pixel.
void exact_map(const zc_intrinsics &c, int w, int h, cv::Mat &mx, cv::Mat &my)
{
    mx.create(h, w, CV_32FC1);
    my.create(h, w, CV_32FC1);
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            double x = -1e4, y = -1e4;
            observed_of(c, i, (h - 1) - j, x, y);
            mx.at<float>(j, i) = static_cast<float>(x);
            my.at<float>(j, i) = static_cast<float>((h - 1) - y);
        }
}

// One of our two builds rendering whole frames, map work included.
struct Ours {
    decltype(&zc_remap_init) init;
    decltype(&zc_remap_rows) rows;
    zc_remap_config cfg{};
    std::vector<uint64_t> work;
    size_t work_bytes = 0;
    zc_remap plan{};
    bool ok = true;

    Ours(decltype(&zc_remap_init) i, decltype(&zc_remap_rows) r, const zc_intrinsics &c, int w,
         int h)
        : init(i), rows(r)
    {
        cfg.src_cam = cfg.dst_cam = c;
        cfg.src_width = cfg.dst_width = cfg.roi_width = w;
        cfg.src_height = cfg.dst_height = cfg.roi_height = h;
        cfg.format = ZC_PIXEL_U8;
        cfg.outside = 0;
        work_bytes = zc_remap_work_size(w);
        work.resize(work_bytes / 8 + 1);
    }
    // One frame in bands of 16 rows: zc_remap_init (the step probe), then every band.
    void frame(const cv::Mat &src, cv::Mat &dst)
    {
        const int h = src.rows, band = 16;
        dst.create(h, src.cols, CV_8UC1);
        const size_t src_size = src.step * h, dst_size = dst.step * h;
        ok &= init(&plan, &cfg, work.data(), work_bytes) == ZC_OK;
        for (int r = 0; r < h; r += band) {
            const int n = std::min(band, h - r);
            ok &= rows(&plan, src.data, src_size, src.step, r, n, dst.ptr(r),
                       dst_size - r * dst.step, dst.step) == ZC_OK;
        }
    }
};

// Share of pixels of a and b within 1 grey level.
double within_one(const cv::Mat &a, const cv::Mat &b)
{
    cv::Mat d;
    cv::absdiff(a, b, d);
    return 100.0 * cv::countNonZero(d <= 1) / static_cast<double>(a.total());
}

void bench_size(int w, int h)
{
    const int reps = w > 1000 ? 25 : 61;
    const zc_intrinsics c = lens_for(w, h);
    const cv::Mat src = make_frame(w, h);
    cv::Mat ours_dst, cv_dst, cv_exact_dst;

    Ours ours(zc_remap_init, zc_remap_rows, c, w, h), portable(zcb_remap_init, zcb_remap_rows, c, w, h);
    cv::Mat portable_dst;

    const Fit fit = fit_opencv(c, w, h);
    cv::Mat m1, m2;
    const double cv_map_ms = median_ms(reps, [&] {
        cv::initUndistortRectifyMap(fit.K, fit.D, cv::Mat(), fit.K, src.size(), CV_16SC2, m1, m2);
    });
    // Alternating rounds: ours, our portable build, OpenCV's remap alone.
    std::vector<double> t_ours, t_port, t_cv, r_ours, r_port;
    for (int i = 0; i < reps; i++) {
        auto t0 = Clock::now();
        ours.frame(src, ours_dst);
        const double a = ms_since(t0);
        t0 = Clock::now();
        portable.frame(src, portable_dst);
        const double b = ms_since(t0);
        t0 = Clock::now();
        cv::remap(src, cv_dst, m1, m2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
        const double r = ms_since(t0);
        t_ours.push_back(a);
        t_port.push_back(b);
        t_cv.push_back(r);
        r_ours.push_back(a / r);
        r_port.push_back(b / r);
    }
    const double init_ms = median_ms(reps, [&] {
        ours.ok &= zc_remap_init(&ours.plan, &ours.cfg, ours.work.data(), ours.work_bytes) == ZC_OK;
    });
    if (!ours.ok || !portable.ok) {
        std::fprintf(stderr, "bench_remap: zc_remap failed\n");
        std::exit(1);
    }
    if (cv::countNonZero(ours_dst != portable_dst) != 0) {
        std::fprintf(stderr, "bench_remap: the two builds of the sampler disagree\n");
        std::exit(1);
    }
    const double frame_ms = median(t_ours), portable_ms = median(t_port), cv_remap_ms = median(t_cv);
    const size_t our_bytes = ours.work_bytes + sizeof(zc_remap);
    const size_t cv_map_bytes = m1.total() * m1.elemSize() + m2.total() * m2.elemSize();

    cv::Mat fx, fy, e1, e2;
    const auto t0 = Clock::now();
    exact_map(c, w, h, fx, fy);
    cv::convertMaps(fx, fy, e1, e2, CV_16SC2);
    const double exact_map_ms = ms_since(t0);
    const double cv_exact_remap_ms = median_ms(reps, [&] {
        cv::remap(src, cv_exact_dst, e1, e2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    });

    std::printf("-- %dx%d  (our grid step %u px; OpenCV fit residual rms %.4f px, max %.4f px; %d rounds)\n",
                w, h, ours.plan.step, fit.rms_px, fit.max_px, reps);
    std::printf("   %-44s %9s %9s %12s\n", "", "map ms", "frame ms", "work bytes");
    std::printf("   %-44s %9.3f %9.3f %12zu\n", "zoomcal remap (frame = map + sampling)", init_ms,
                frame_ms, our_bytes);
    std::printf("   %-44s %9s %9.3f %12zu\n", "  the same, portable sampler (no AVX2)", "", portable_ms,
                our_bytes);
    std::printf("   %-44s %9.3f %9.3f %12zu\n", "OpenCV initUndistortRectifyMap+remap, fitted",
                cv_map_ms, cv_remap_ms, cv_map_bytes);
    std::printf("   %-44s %9.3f %9.3f %12zu\n", "OpenCV exact map (zc_distort_point)+remap",
                exact_map_ms, cv_exact_remap_ms, cv_map_bytes);
    std::printf("   (our map ms is zc_remap_init's step probe; the grid nodes themselves are computed\n"
                "    inside zc_remap_rows and counted in its frame ms)\n");
    std::printf("   ns/pixel: ours %.2f (map work included; portable %.2f), OpenCV remap alone %.2f, "
                "OpenCV map+remap %.2f\n",
                1e6 * frame_ms / (w * h), 1e6 * portable_ms / (w * h), 1e6 * cv_remap_ms / (w * h),
                1e6 * (cv_map_ms + cv_remap_ms) / (w * h));
    std::printf("   ratio ours / OpenCV remap alone: %.2f (target <= 1; portable %.2f; median of the rounds' ratios); "
                "ours / OpenCV map+remap: %.2f; working memory OpenCV / ours: %.0f x\n",
                median(r_ours), median(r_port), frame_ms / (cv_map_ms + cv_remap_ms),
                static_cast<double>(cv_map_bytes) / our_bytes);
    std::printf("   output vs OpenCV on the exact map: %.3f %% of pixels within 1 grey level; "
                "vs the fitted map: %.3f %%\n",
                within_one(ours_dst, cv_exact_dst), within_one(ours_dst, cv_dst));
}

} // namespace

int main()
{
    cv::setNumThreads(1);
    std::printf("bench_remap: zoomcal remap vs OpenCV %s, 8-bit, single thread, median of runs\n",
                CV_VERSION);
    bench_size(640, 480);
    bench_size(768, 576);
    bench_size(1920, 1080);
    return 0;
}
