// The OpenCV-convention export. The conversion (to_opencv): cv::projectPoints with the
// exported camera matrix, fitted distortion and rvec/tvec reproduces zoomcal's projection
// (lib's zc_project) of the same world points, converted to OpenCV's pixel rows
// v = (H-1) - y, within the reported fit. The re-adjustment (adjust_opencv): OpenCV's model
// fitted to the observations themselves, as good as cv::calibrateCamera's own calibration of
// them, following zoomcal's fit, with the rational model where the 5 coefficients cannot.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/calib3d.hpp>

#include <random>

#include "adjust/adjustment.h"
#include "adjust/opencv_export.h"
#include "simulate/scenarios.h"

// cmocka last: its macros clash with the C++ standard headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc;
using namespace zc::adjust;

static void check_export(double a1, double p1, double max_fit, double max_rms)
{
    simulate::Scenario s = simulate::scenario("case-II", 3);
    s.camera.intrinsics(A1) = a1;
    s.camera.intrinsics(A2) = -0.2 * a1;
    s.camera.intrinsics(P1) = p1;
    s.camera.intrinsics(P2) = -0.5 * p1;
    Parameters params;
    params.intrinsics = s.camera.intrinsics;
    params.poses = s.poses;
    const ImageSize size{s.camera.width, s.camera.height};
    OpenCvModel cvm = to_opencv(params, s.camera.r0, size);
    std::printf("a1 %.g p1 %.g: fit rms %.3g px, max %.3g px\n", a1, p1, cvm.fit_rms, cvm.fit_max);
    assert_true(cvm.fit_max <= max_fit && cvm.fit_rms <= max_rms);
    assert_true(std::fabs(cvm.camera_matrix(1, 2) - ((s.camera.height - 1) - s.camera.intrinsics(Y0))) < 1e-12);
    cv::Matx33d K;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            K(r, c) = cvm.camera_matrix(r, c);
    std::vector<double> dist(cvm.distortion.data(), cvm.distortion.data() + 5);
    const zc_intrinsics in = to_zc(params.intrinsics, s.camera.r0);
    for (size_t j = 0; j < s.poses.size(); j++) {
        std::vector<cv::Point3d> X;
        std::vector<cv::Point2d> ours;
        const zc_pose pose = to_zc(s.poses[j]);
        for (const auto &P : s.target.X) {
            zc_real Xr[3] = {P(0), P(1), P(2)}, x, y;
            if (zc_project(&in, &pose, Xr, &x, &y) != ZC_OK || x < 0 || y < 0 || x > size.width - 1 ||
                y > size.height - 1)
                continue;
            X.emplace_back(P(0), P(1), P(2));
            ours.emplace_back(x, (size.height - 1) - y);
        }
        assert_true(X.size() > 100);
        std::vector<cv::Point2d> theirs;
        cv::Vec3d rv(cvm.rvecs[j](0), cvm.rvecs[j](1), cvm.rvecs[j](2)), tv(cvm.tvecs[j](0), cvm.tvecs[j](1), cvm.tvecs[j](2));
        cv::projectPoints(X, rv, tv, K, dist, theirs);
        double worst = 0;
        for (size_t k = 0; k < X.size(); k++)
            worst = std::max(worst, cv::norm(theirs[k] - ours[k]));
        // Both project the same world points; they differ by the distortion fit only (its
        // max over the grid, plus 0.01 px for points between grid nodes).
        assert_true(worst <= cvm.fit_max + 0.01);
    }
}

static void exported_model_reproduces_the_projection_without_distortion(void **state)
{
    (void)state;
    check_export(0, 0, 1e-9, 1e-9); // no distortion: the models coincide exactly
}

static void exported_model_reproduces_the_projection_with_distortion(void **state)
{
    (void)state;
    // ~2 px of radial distortion at the corners, some decentring: the inverse of our
    // observed->ideal polynomial is not exactly OpenCV's: measured 0.03 px rms, 0.17 px max
    // (image corners); bounds 0.05 and 0.25 px.
    check_export(1e-3, 2e-6, 0.25, 0.05);
}

// OpenCV's own calibration of the same observations (converted to its frame), from a rough
// start (the target is not planar, so OpenCV needs one): its rms, px.
static double opencv_own_rms(const Problem &p, int height, int width, double f, bool rational)
{
    std::vector<std::vector<cv::Point3f>> X;
    std::vector<std::vector<cv::Point2f>> uv;
    for (const auto &im : p.images) {
        X.emplace_back();
        uv.emplace_back();
        for (const auto &pt : im.points) {
            X.back().emplace_back(float(pt.X(0)), float(pt.X(1)), float(pt.X(2)));
            uv.back().emplace_back(float(pt.x(0)), float((height - 1) - pt.x(1)));
        }
    }
    cv::Mat K = (cv::Mat_<double>(3, 3) << f * 1.02, 0, (width - 1) / 2.0, 0, f * 1.02, (height - 1) / 2.0, 0, 0, 1);
    cv::Mat D = cv::Mat::zeros(1, rational ? 8 : 5, CV_64F);
    std::vector<cv::Mat> rv, tv;
    return cv::calibrateCamera(X, uv, cv::Size(width, height), K, D, rv, tv,
                               cv::CALIB_USE_INTRINSIC_GUESS | (rational ? cv::CALIB_RATIONAL_MODEL : 0),
                               cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
}

struct Readjusted {
    OpenCvModel m;
    double own_rms;
};

static Readjusted readjust(double a1, double sigma)
{
    simulate::Scenario s = simulate::scenario("case-II", 6);
    s.camera.intrinsics(A1) = a1;
    s.camera.intrinsics(A2) = -0.2 * a1;
    s.camera.intrinsics(P1) = 2e-6;
    s.camera.intrinsics(P2) = -1e-6;
    std::mt19937_64 rng(3);
    Problem p = simulate::observe(s.target, s.camera, s.poses, sigma, false, rng);
    p.r0 = s.camera.r0;
    Parameters truth;
    truth.intrinsics = s.camera.intrinsics;
    truth.poses = s.poses;
    Options opt;
    opt.fixed.intrinsics(P3) = true;
    const FixedMask fixed = opt.fixed;
    const Parameters params = adjust::adjust(p, truth, opt).parameters; // zoomcal's own fit
    const ImageSize size{s.camera.width, s.camera.height};
    Readjusted r{adjust_opencv(p, params, fixed, size), 0};
    r.own_rms = opencv_own_rms(p, size.height, size.width, s.camera.intrinsics(FX), r.m.rational());
    std::printf("a1 %.g, sigma %.2g: %s, rms %.5f px (converted %.5f, cv::calibrateCamera's own %.5f); from "
                "zoomcal's %.4f px rms, max %.4f; over the image %.4f rms, max %.4f\n",
                a1, sigma, r.m.rational() ? "rational" : "5 coefficients", r.m.rms, r.m.start_rms, r.own_rms,
                r.m.vs_zoomcal_rms, r.m.vs_zoomcal_max, r.m.image_rms, r.m.image_max);
    return r;
}

// opencv_rays (the export's comparison over the image) against cv::undistortPoints: 5 and 8
// coefficients with strong distortion over a whole 640 x 480 grid. Where OpenCV's fixed point
// has converged (its ray reprojects to the pixel within 1e-9 px) the two agree to 1e-11 in
// normalised units (5e-9 px); every ray of opencv_rays reprojects to its pixel within 1e-8 px
// or is OpenCV's own. A model that folds inside the image (a strong negative k1
// without k2) hands the folded pixels to OpenCV's fixed point: there the values are OpenCV's.
static void rays_equal_cv_undistort_points(void **state)
{
    (void)state;
    for (int ncoef : {5, 8, 0}) {
        OpenCvModel m;
        m.camera_matrix << 520, 0, 318, 0, 525, 243, 0, 0, 1;
        m.distortion = Eigen::VectorXd::Zero(ncoef == 8 ? 8 : 5);
        if (ncoef == 0) { // folds: k1 = -0.6 alone, the radius peaks at r = 0.75 (normalised)
            m.distortion(0) = -0.6;
        } else {
            m.distortion.head<5>() << -0.28, 0.11, 0.0013, -0.0008, -0.02;
            if (ncoef == 8)
                m.distortion.tail<3>() << 0.04, -0.01, 0.003;
        }
        std::vector<cv::Point2d> px;
        for (int i = 0; i <= 32; i++)
            for (int k = 0; k <= 24; k++)
                px.emplace_back(639.0 * i / 32, 479.0 * k / 24);
        const std::vector<cv::Point2d> ours = zc::adjust::opencv_rays(px, m);
        std::vector<cv::Point2d> theirs;
        const cv::Matx33d K(520, 0, 318, 0, 525, 243, 0, 0, 1);
        std::vector<double> D(m.distortion.data(), m.distortion.data() + m.distortion.size());
        cv::undistortPoints(px, theirs, K, D, cv::noArray(), cv::noArray(),
                            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14));
        std::vector<cv::Point3d> rays_ours, rays_theirs;
        for (size_t i = 0; i < px.size(); i++) {
            rays_ours.emplace_back(ours[i].x, ours[i].y, 1);
            rays_theirs.emplace_back(theirs[i].x, theirs[i].y, 1);
        }
        std::vector<cv::Point2d> back_ours, back_theirs;
        cv::projectPoints(rays_ours, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, back_ours);
        cv::projectPoints(rays_theirs, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, back_theirs);
        int compared = 0, handed = 0;
        double worst = 0;
        for (size_t i = 0; i < px.size(); i++) {
            if (cv::norm(back_theirs[i] - px[i]) < 1e-9) { // OpenCV's fixed point converged
                compared++;
                worst = std::max(worst, cv::norm(ours[i] - theirs[i]));
            }
            // Every ray is Newton's, reprojecting to its pixel, or OpenCV's own.
            const bool reprojects = cv::norm(back_ours[i] - px[i]) < 1e-8;
            assert_true(reprojects || ours[i] == theirs[i]);
            handed += !reprojects;
        }
        std::printf("ncoef %d: %d of %zu pixels where cv::undistortPoints converged, largest difference %.3g; %d "
                    "left to it\n", ncoef, compared, px.size(), worst, handed);
        // 1e-11 normalised is 5e-9 px at f 520; next to a fold the inverse is ill-conditioned
        // and two converged solutions differ by up to ~2e-12 there.
        assert_true(worst < 1e-11);
        if (ncoef != 0) {
            assert_int_equal(compared, int(px.size()));
            assert_int_equal(handed, 0);
        } else {
            assert_true(handed > 0); // the fold is inside this image: those pixels are OpenCV's
        }
    }
}

// project_opencv (the re-adjustment's projection and Jacobian) against cv::projectPoints itself,
// 5 and 8 coefficients, with strong distortion and points near the image corners: values to
// 1e-9 px, every Jacobian entry to 1e-7 relative to its column's largest (OpenCV's own
// derivatives are analytic too; both are double).
static void own_projection_equals_cv_project_points(void **state)
{
    (void)state;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int ncoef : {5, 8}) {
        std::vector<cv::Point3d> X;
        for (int i = 0; i < 50; i++)
            X.emplace_back(300 * u(rng), 200 * u(rng), 40 * u(rng));
        const double rv[3] = {0.3, -0.2, 0.1}, tv[3] = {20, -10, 600};
        const double K4[4] = {800, 810, 330, 250};
        std::vector<double> D = {-0.21, 0.09, 0.0012, -0.0009, -0.02};
        if (ncoef == 8) {
            D.push_back(0.05);
            D.push_back(-0.01);
            D.push_back(0.004);
        }
        std::vector<double> uv(2 * X.size()), J(2 * X.size() * size_t(10 + ncoef));
        zc::adjust::project_opencv(&X[0].x, X.size(), rv, tv, K4, D.data(), ncoef, uv.data(), J.data());
        std::vector<cv::Point2d> ref;
        cv::Mat Jref;
        cv::Matx33d K(K4[0], 0, K4[2], 0, K4[1], K4[3], 0, 0, 1);
        cv::projectPoints(X, cv::Vec3d(rv[0], rv[1], rv[2]), cv::Vec3d(tv[0], tv[1], tv[2]), K, D, ref, Jref);
        for (size_t i = 0; i < X.size(); i++) {
            assert_true(std::fabs(uv[2 * i] - ref[i].x) < 1e-9);
            assert_true(std::fabs(uv[2 * i + 1] - ref[i].y) < 1e-9);
        }
        const int cols = 10 + ncoef;
        assert_true(Jref.cols >= cols);
        for (int c = 0; c < cols; c++) {
            double scale = 0;
            for (int r = 0; r < Jref.rows; r++)
                scale = std::max(scale, std::fabs(Jref.at<double>(r, c)));
            for (int r = 0; r < Jref.rows; r++) {
                const double d = std::fabs(J[size_t(r * cols + c)] - Jref.at<double>(r, c));
                if (d > 1e-7 * scale + 1e-12) {
                    std::printf("ncoef %d row %d column %d: %.12g against OpenCV's %.12g\n", ncoef, r, c,
                                J[size_t(r * cols + c)], Jref.at<double>(r, c));
                    fail();
                }
            }
        }
    }
}

static void readjusted_export_fits_as_well_as_opencv_itself(void **state)
{
    (void)state;
    // ~2 px of distortion at the corners, 0.2 px noise: the conversion alone is off by
    // tenths of a pixel; the re-adjusted model is OpenCV's own least-squares optimum of the
    // same points (it starts nearer than cv::calibrateCamera's own run does), so its rms is
    // within 1 % of calibrateCamera's, and it follows zoomcal's fit within 0.02 px.
    Readjusted r = readjust(1e-3, 0.2);
    assert_true(r.m.adjusted && !r.m.rational() && r.m.follows);
    assert_true(r.m.rms <= 1.01 * r.own_rms);
    assert_true(r.m.rms < r.m.start_rms);
    assert_true(r.m.vs_zoomcal_rms <= OpenCvModel::kFollowPx);
    assert_int_equal(r.m.rms_view.size(), 6);
}

static void strong_distortion_needs_the_rational_model(void **state)
{
    (void)state;
    // ~20 px of distortion at the corners, noise-free: OpenCV's 5 coefficients cannot follow
    // our observed->ideal polynomial's inverse to 0.02 px, so the rational model is chosen and
    // reported; again as good as OpenCV's own rational calibration.
    Readjusted r = readjust(1e-2, 0.0);
    assert_true(r.m.rational());
    assert_non_null(std::strstr(r.m.note.c_str(), "rational"));
    assert_true(r.m.rms <= 1.01 * r.own_rms + 1e-4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(exported_model_reproduces_the_projection_without_distortion),
        cmocka_unit_test(exported_model_reproduces_the_projection_with_distortion),
        cmocka_unit_test(own_projection_equals_cv_project_points),
        cmocka_unit_test(rays_equal_cv_undistort_points),
        cmocka_unit_test(readjusted_export_fits_as_well_as_opencv_itself),
        cmocka_unit_test(strong_distortion_needs_the_rational_model),
    };
    return cmocka_run_group_tests_name("calibrate/adjust_export", tests, NULL, NULL);
}
