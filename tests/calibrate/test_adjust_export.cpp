// The OpenCV-convention export: cv::projectPoints with the exported camera matrix, fitted
// distortion and rvec/tvec reproduces zoomcal's projection (lib's zc_project) of the same
// world points, converted to OpenCV's pixel rows v = (H-1) - y, within the reported fit.
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(exported_model_reproduces_the_projection_without_distortion),
        cmocka_unit_test(exported_model_reproduces_the_projection_with_distortion),
    };
    return cmocka_run_group_tests_name("calibrate/adjust_export", tests, NULL, NULL);
}
