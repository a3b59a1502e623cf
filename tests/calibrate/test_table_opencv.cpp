// OpenCV's model in a zoom/focus table (table/opencv_channels.h) between the calibrated
// settings, against the truth of a simulated zoom lens.
//
// The lens is the demo's (640 x 480; fx 1300 .. 11000 px over zoom 0..1000, exponential; 3 %
// focus breathing; barrel distortion a1 = -2e-3 (1 - 0.8 zoom / 1000) at r0 200 px fading
// towards tele). At the 4 x 2 calibrated settings its OpenCV model is the closest one to the
// truth (opencv_from_zoomcal, within 0.002 px over the image): the cv_* columns a `zoomcal grid`
// would write. The table is built as `zoomcal table build` does, and OpenCV's model is looked
// up at the stored nodes and in the middle of every cell. Its error is measured where it
// matters, the observed pixel OpenCV's model gives for each true ray, over a 17 x 13 grid of
// the whole image, and compared with the error of zoomcal's own channels of the same table at
// the same settings (zc_table_lookup, the same rays): both come from the same interpolation of
// the same calibrations, so OpenCV's may not be worse than zoomcal's beyond the conversion
// residual. The same table with the raw OpenCV terms (k1, k2, k3 in normalised units, as the
// table stored them before) is the negative control: it was 2 px off between these nodes.
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <cstring>
#include <vector>

#include <Eigen/Dense>

#include "cli/command.h"
#include "linalg/dense.h"
#include "table/builder.h"
#include "table/export_table.h"
#include "table/grid.h"
#include "table/opencv_channels.h"
#include "table/table_image.h"
#include "zoomcal/zoomcal.h"

#include "cm.h"

using namespace zc::table;

namespace {

const int W = 640, H = 480;

zc_intrinsics truth(double zoom, double focus)
{
    zc_intrinsics in{};
    in.fx = 1300 * std::exp(std::log(11000.0 / 1300) * zoom / 1000) * (1 + 0.03 * (focus / 1000 - 0.5));
    in.fy = in.fx * 1.0004;
    in.x0 = 322.4;
    in.y0 = 236.8;
    in.r0 = 200;
    in.a1 = -2e-3 * (1 - 0.8 * zoom / 1000);
    return in;
}

std::string num(double v)
{
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

// The observed region: a target filling the middle of the image, as the demo's (x 103 .. 545,
// y 53 .. 417 px of 640 x 480). OpenCV's model is fitted there, and judged there.
const double kX0 = 103, kX1 = 545, kY0 = 53, kY1 = 417;

// OpenCV's model of the lens at (zoom, focus) as `zoomcal grid` re-adjusts it to observations:
// fitted on 23 x 19 points of the observed region whose observed pixels carry a deterministic
// pseudo-random error of up to +-0.01 px (the demo's cv_rms is 0.010 px): the linear
// least-squares problem of opencv_from_zoomcal (s, s k1, s k2, s k3, s p1, s p2; the principal
// point kept). At the long end the terms are then poorly determined (k2 and k3 trade off, to
// |k3| ~ 1e6 as in the demo): the case that interpolating them in OpenCV's units gets wrong.
OpencvModel fitted(const zc_intrinsics &in, unsigned seed)
{
    const double fx = in.fx, fy = in.fy, cx = in.x0, cy = (H - 1) - in.y0;
    Eigen::MatrixXd A(2 * 23 * 19, 6);
    Eigen::VectorXd b(2 * 23 * 19);
    long row = 0;
    unsigned state = seed * 2654435761u + 12345u;
    const auto noise = [&state]() {
        state = state * 1664525u + 1013904223u;
        return 0.02 * (double(state >> 8) / double(1u << 24) - 0.5);
    };
    for (int j = 0; j < 19; j++)
        for (int i = 0; i < 23; i++) {
            const double x = kX0 + (kX1 - kX0) * i / 22, y = kY0 + (kY1 - kY0) * j / 18;
            zc_real xu, yu;
            assert_int_equal(zc_undistort_point(&in, x, y, &xu, &yu), ZC_OK);
            const double tx = (xu - in.x0) / fx, ty = (in.y0 - yu) / fy, r2 = tx * tx + ty * ty;
            A.row(row) << tx, tx * r2, tx * r2 * r2, tx * r2 * r2 * r2, 2 * tx * ty, r2 + 2 * tx * tx;
            A.row(row) *= fx;
            b(row++) = x + noise() - cx;
            A.row(row) << ty, ty * r2, ty * r2 * r2, ty * r2 * r2 * r2, r2 + 2 * ty * ty, 2 * tx * ty;
            A.row(row) *= fy;
            b(row++) = ((H - 1) - (y + noise())) - cy;
        }
    const Eigen::VectorXd beta = zc::linalg::least_squares(A, b);
    OpencvModel m;
    m.fx = beta(0) * fx, m.fy = beta(0) * fy, m.cx = cx, m.cy = cy;
    m.k1 = beta(1) / beta(0), m.k2 = beta(2) / beta(0), m.k3 = beta(3) / beta(0);
    m.p1 = beta(4) / beta(0), m.p2 = beta(5) / beta(0);
    return m;
}

// GRID.csv text of the lens at zoom 0, 333, 667, 1000 x focus 0, 1000, with the cv_* columns.
std::string grid_csv()
{
    std::string s = "zoom,focus,fx,fy,x0,y0,a1,cv_fx,cv_fy,cv_cx,cv_cy,cv_k1,cv_k2,cv_p1,cv_p2,cv_k3\n";
    unsigned seed = 0;
    for (double z : {0.0, 333.0, 667.0, 1000.0})
        for (double f : {0.0, 1000.0}) {
            const zc_intrinsics in = truth(z, f);
            const OpencvModel m = fitted(in, ++seed);
            s += num(z) + "," + num(f) + "," + num(in.fx) + "," + num(in.fy) + "," + num(in.x0) + "," + num(in.y0) +
                 "," + num(in.a1) + "," + num(m.fx) + "," + num(m.fy) + "," + num(m.cx) + "," + num(m.cy) + "," +
                 num(m.k1) + "," + num(m.k2) + "," + num(m.p1) + "," + num(m.p2) + "," + num(m.k3) + "\n";
        }
    return s;
}

std::vector<uint8_t> build(bool pixel_units)
{
    Grid grid = to_grid(parse_grid_csv(grid_csv(), "grid.csv"));
    BuildOptions opt;
    opt.image_width = W;
    opt.image_height = H;
    opt.date = "2026-01-01T00:00:00Z";
    if (pixel_units) // what `zoomcal table build` does (table_cmd.cpp)
        prepare_opencv_channels(grid, opt);
    return build_table(grid, opt).image;
}

// The observed pixels (zoomcal's frame, y up) of the true rays through a 17 x 13 grid of the
// observed region, and those rays in OpenCV's normalised coordinates (v down).
struct Rays {
    std::vector<cv::Point2d> observed;
    std::vector<cv::Point3d> ray;
};

Rays rays_of(const zc_intrinsics &in)
{
    Rays r;
    for (int j = 0; j < 13; j++)
        for (int i = 0; i < 17; i++) {
            const double x = kX0 + (kX1 - kX0) * i / 16.0, y = kY0 + (kY1 - kY0) * j / 12.0;
            zc_real xu, yu;
            assert_int_equal(zc_undistort_point(&in, x, y, &xu, &yu), ZC_OK);
            r.observed.emplace_back(x, y);
            r.ray.emplace_back((xu - in.x0) / in.fx, (in.y0 - yu) / in.fy, 1.0);
        }
    return r;
}

// Largest distance (px) between the observed pixels and OpenCV's projection of the rays.
double opencv_error(const Rays &r, const double v[12], int n)
{
    const cv::Matx33d K(v[0], 0, v[2], 0, v[1], v[3], 0, 0, 1);
    std::vector<double> D(v + 4, v + n);
    std::vector<cv::Point2d> uv;
    cv::projectPoints(r.ray, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, uv);
    double worst = 0;
    for (size_t k = 0; k < uv.size(); k++)
        worst = std::max(worst, std::hypot(uv[k].x - r.observed[k].x, ((H - 1) - uv[k].y) - r.observed[k].y));
    return worst;
}

// The same for zoomcal's model `in` (lib's projection: ideal pixel of the ray, then distorted).
double zoomcal_error(const Rays &r, const zc_intrinsics &in)
{
    double worst = 0;
    for (size_t k = 0; k < r.ray.size(); k++) {
        const double xi = in.x0 + in.fx * r.ray[k].x, yi = in.y0 - in.fy * r.ray[k].y;
        zc_real x, y;
        assert_int_equal(zc_distort_point(&in, xi, yi, &x, &y), ZC_OK);
        worst = std::max(worst, std::hypot(x - r.observed[k].x, y - r.observed[k].y));
    }
    return worst;
}

// Raw OpenCV terms read back as the tables before table/opencv_channels.h did.
int raw_at(const zc_table &t, double zoom, double focus, double v[12])
{
    const char *names[9] = {"cv_fx", "cv_fy", "cv_cx", "cv_cy", "cv_k1", "cv_k2", "cv_p1", "cv_p2", "cv_k3"};
    for (int k = 0; k < 9; k++) {
        int ch;
        zc_real x;
        assert_int_equal(zc_table_channel(&t, names[k], &ch), ZC_OK);
        assert_true(zc_table_eval(&t, ch, zoom, focus, &x) >= 0);
        v[k] = double(x);
    }
    return 9;
}

void opencv_lookup_follows_the_lens_between_nodes(void **)
{
    const TableImage image(build(true), "px.zct"), raw(build(false), "raw.zct");
    int ch;
    assert_int_equal(zc_table_channel(&image.table(), "cv_k3_px", &ch), ZC_OK);
    assert_int_not_equal(zc_table_channel(&image.table(), "cv_k3", &ch), ZC_OK);
    double worst_cv = 0, worst_zc = 0, worst_raw = 0, worst_node = 0;
    int raw_fails = 0;
    for (double f : {0.0, 500.0, 1000.0})
        for (int s = 0; s <= 12; s++) {
            const double z = 1000.0 * s / 12; // nodes 0, 333, 667, 1000 at s = 0, 4, 8, 12 (to 1e-3)
            const Rays r = rays_of(truth(z, f));
            double v[12];
            bool clamped = false;
            const int n = opencv_channels_at(image.table(), "px.zct", z, f, v, &clamped);
            assert_int_equal(n, 9);
            assert_false(clamped);
            const double e_cv = opencv_error(r, v, n);
            zc_intrinsics in;
            assert_true(zc_table_lookup(&image.table(), z, f, &in) >= 0);
            const double e_zc = zoomcal_error(r, in);
            raw_at(raw.table(), z, f, v);
            const double e_raw = opencv_error(r, v, 9);
            // zoomcal's error plus the conversion residual (0.002 px at the nodes), with room
            // for OpenCV's terms interpolating a little differently from a1: 1.5x + 0.01 px.
            if (!(e_cv <= 1.5 * e_zc + 0.01))
                fail_msg("zoom %g focus %g: OpenCV's lookup %.4f px from the lens, zoomcal's %.4f px", z, f, e_cv, e_zc);
            raw_fails += !(e_raw <= 1.5 * e_zc + 0.01);
            worst_cv = std::max(worst_cv, e_cv);
            worst_zc = std::max(worst_zc, e_zc);
            worst_raw = std::max(worst_raw, e_raw);
            if (s % 4 == 0 && f != 500)
                worst_node = std::max(worst_node, e_cv);
        }
    print_message("  worst over the observed region: OpenCV lookup %.4f px (at nodes %.4f), zoomcal's channels "
                  "%.4f px; raw OpenCV terms %.3f px, beyond the bound at %d of 39 settings\n",
                  worst_cv, worst_node, worst_zc, worst_raw, raw_fails);
    // The negative control: the raw terms break the same bound between nodes (the check can fail).
    assert_true(raw_fails >= 10);
}

void refusals(void **)
{
    // A table of the old layout (raw cv_k1..) is refused, naming the rebuild.
    const TableImage raw(build(false), "old.zct");
    double v[12];
    bool clamped = false;
    try {
        opencv_channels_at(raw.table(), "old.zct", 100, 0, v, &clamped);
        fail_msg("an old-layout table was read");
    } catch (const zc::InputError &e) {
        assert_non_null(std::strstr(e.what(), "rebuild"));
    }
    // Distortion terms without cv_fx cannot be converted.
    Grid g = to_grid(parse_grid_csv("zoom,focus,fx,cv_k1\n0,0,1000,-0.1\n1,0,1100,-0.1\n", "nofx.csv"));
    try {
        opencv_channels_to_pixels(g);
        fail_msg("cv_k1 without cv_fx was converted");
    } catch (const zc::InputError &e) {
        assert_non_null(std::strstr(e.what(), "needs cv_fx"));
    }
    Grid z = to_grid(parse_grid_csv("zoom,focus,cv_fx,cv_k1\n0,0,1000,-0.1\n1,0,0,-0.1\n", "zero.csv"));
    try {
        opencv_channels_to_pixels(z);
        fail_msg("cv_fx 0 was accepted");
    } catch (const zc::InputError &e) {
        assert_non_null(std::strstr(e.what(), "zero.csv:3: cv_fx 0 is not > 0"));
    }
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(opencv_lookup_follows_the_lens_between_nodes),
        cmocka_unit_test(refusals),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
