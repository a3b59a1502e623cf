// The camera exports' own checks (export/camera_export.h) and reading them back as initial
// intrinsics (export/read_initial.h): what `zoomcal export` writes, `calibrate --initial`
// reads, in both the OpenCV-sample and the ROS layout; the distortion conversion back into
// zoomcal's observed->ideal model follows OpenCV's undistortion over the image.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <unistd.h>

#include "adjust/parameters.h"
#include "export/camera_export.h"
#include "export/read_initial.h"

// cmocka last: its macros clash with the C++ standard headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc;
using namespace zc::exporting;

static CameraExport camera()
{
    CameraExport c;
    c.width = 640;
    c.height = 512;
    c.K << 523.1, 0, 319.4, 0, 522.7, 254.9, 0, 0, 1;
    c.D.resize(5);
    c.D << -0.068, 0.205, 1e-4, -2e-4, -0.193;
    c.rms = 0.07;
    c.rms_view = {0.06, 0.08};
    Eigen::Matrix<double, 1, 6> e;
    e << 0.1, -0.2, 0.05, -60, -40, 400;
    c.extrinsics = {e, e};
    c.view_names = {"a.png", "b.png"};
    c.source = "test";
    return c;
}

static std::string temp_file(const std::string &text, const char *suffix)
{
    char name[64];
    std::snprintf(name, sizeof name, "/tmp/zc_export_%d%s", int(getpid()), suffix);
    std::ofstream(name) << text;
    return name;
}

static void impossible_cameras_are_refused(void **)
{
    CameraExport c = camera();
    c.D.resize(6);
    bool threw = false;
    try {
        format_opencv(c);
    } catch (const InputError &e) {
        threw = std::strstr(e.what(), "expected 5") != nullptr;
    }
    assert_true(threw);
    c = camera();
    c.K(0, 0) = -1;
    threw = false;
    try {
        format_mrcal(c);
    } catch (const InputError &) {
        threw = true;
    }
    assert_true(threw);
    c = camera();
    threw = false;
    try {
        format_ros(c, "bad name");
    } catch (const UsageError &) {
        threw = true;
    }
    assert_true(threw);
    c.view_names.pop_back();
    threw = false;
    try {
        format_opencv(c);
    } catch (const InputError &) {
        threw = true;
    }
    assert_true(threw);
}

static void exports_read_back_as_initial_intrinsics(void **)
{
    const CameraExport c = camera();
    for (int f = 0; f < 2; f++) {
        const std::string path = f ? temp_file(format_ros(c, "cam"), ".ros.yaml")
                                   : temp_file(format_opencv(c), ".cv.yaml");
        InitialCamera in = read_initial_camera(path);
        unlink(path.c_str());
        assert_string_equal(in.format.c_str(), f ? "ros" : "opencv");
        assert_int_equal(in.size.width, 640);
        assert_int_equal(in.size.height, 512);
        assert_true((in.K - c.K).cwiseAbs().maxCoeff() == 0); // %.17g and %.16e round-trip doubles
        assert_true((in.D - c.D).cwiseAbs().maxCoeff() == 0);
        const adjust::Intrinsics p = initial_intrinsics(in, in.size, 200);
        assert_true(p(adjust::X0) == 319.4 && std::fabs(p(adjust::Y0) - (511 - 254.9)) < 1e-12);
        assert_true(p(adjust::FX) == 523.1 && p(adjust::FY) == 522.7);
        // zoomcal's undistortion with the converted a1..a3, p1, p2 against OpenCV's own over
        // the image: our polynomial of the observed point is not OpenCV's inverse exactly;
        // for this lens (OpenCV's own fit of the acircles set, ~25 px of distortion at the
        // corners) measured 0.86 px rms, 2.06 px max (the corners); bounds 1.5 and 3 px. A
        // starting point for the adjustment only, which then fits the observations.
        const zc_intrinsics zi = adjust::to_zc(p, 200);
        cv::Matx33d K;
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++)
                K(r, k) = c.K(r, k);
        std::vector<double> D(c.D.data(), c.D.data() + 5);
        double worst = 0, sum = 0;
        for (int i = 0; i <= 20; i++)
            for (int j = 0; j <= 20; j++) {
                const double x = 639.0 * i / 20, y = 511.0 * j / 20;
                std::vector<cv::Point2d> o{{x, 511 - y}}, u;
                cv::undistortPoints(o, u, K, D, cv::noArray(), K);
                zc_real xu, yu;
                assert_int_equal(zc_undistort_point(&zi, x, y, &xu, &yu), ZC_OK);
                const double e = std::hypot(xu - u[0].x, yu - (511 - u[0].y));
                worst = std::max(worst, e);
                sum += e * e;
            }
        const double rms = std::sqrt(sum / 441);
        std::printf("%s: converted distortion vs OpenCV's undistortion: rms %.4f, max %.4f px\n", in.format.c_str(),
                    rms, worst);
        assert_true(rms < 1.5 && worst < 3);
    }
}

static void malformed_initial_files_name_the_key(void **)
{
    const std::string path = temp_file("image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                                       "  data: [1, 0, 2, 0, 1]\n",
                                       ".bad.yaml");
    bool threw = false;
    try {
        read_initial_camera(path);
    } catch (const InputError &e) {
        threw = std::strstr(e.what(), "camera_matrix") != nullptr;
    }
    unlink(path.c_str());
    assert_true(threw);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(impossible_cameras_are_refused),
        cmocka_unit_test(exports_read_back_as_initial_intrinsics),
        cmocka_unit_test(malformed_initial_files_name_the_key),
    };
    return cmocka_run_group_tests_name("calibrate/export_formats", tests, NULL, NULL);
}
