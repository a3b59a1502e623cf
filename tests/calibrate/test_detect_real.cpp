// zoomcal detect on the 25 real 640x512 images of a 4 x 11 asymmetric circle grid (20 mm) in
// $ZC_SHARED_DIR/data/real/acircles-640x512/, against OpenCV's own detections stored with
// OpenCV's calibration there (opencv_result_left.xml, image_points_left). Skips with a
// message when the shared folder is absent.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>

#include <opencv2/core.hpp>

#include "adjust/adjustment.h"
#include "adjust/from_observations.h"
#include "adjust/initial.h"
#include "detect/detect.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

static std::string data_dir()
{
    const char *s = std::getenv("ZC_SHARED_DIR");
    if (s == nullptr)
        return "";
    std::string d = std::string(s) + "/data/real/acircles-640x512";
    struct stat st;
    return stat((d + "/opencv_result_left.xml").c_str(), &st) == 0 ? d : "";
}

static void real_circle_grid_matches_opencv_detections(void **)
{
    // No C++ object may be alive at skip(): cmocka leaves the test by longjmp.
    if (data_dir().empty()) {
        std::printf("SKIP: $ZC_SHARED_DIR/data/real/acircles-640x512 not present\n");
        skip();
    }
    const std::string dir = data_dir();
    cv::FileStorage fs(dir + "/opencv_result_left.xml", cv::FileStorage::READ);
    cv::Mat pts;
    fs["image_points_left"] >> pts; // 25 x 44, 2 channels: OpenCV pixels (x right, y down)
    assert_int_equal(pts.rows, 25);
    assert_int_equal(pts.cols, 44);
    TargetParams p;
    p.rows = 11;
    p.cols = 4;
    p.spacing = 20;
    Target t = make_target(TargetKind::acircles, p);
    DetectOptions raw;
    raw.refine = false;
    double worst_raw = 0, sum_raw = 0, worst_corr = 0, sum_corr = 0;
    int n = 0;
    for (int i = 0; i < 25; i++) {
        char name[64];
        std::snprintf(name, sizeof name, "/left%02d.jpg", i + 1);
        cv::Mat img = read_image(dir + name);
        assert_int_equal(img.rows, 512);
        Detection a = detect_target(img, t, name, raw), b = detect_target(img, t, name);
        assert_int_equal(a.points.size(), 44);
        assert_int_equal(b.points.size(), 44);
        for (int k = 0; k < 44; k++) {
            cv::Vec2f q = pts.at<cv::Vec2f>(i, k);
            double x = q[0], y = (img.rows - 1) - q[1]; // to o-xy
            assert_string_equal(a.points[k].point.c_str(), t.points[k].id.c_str());
            double dr = std::hypot(a.points[k].x - x, a.points[k].y - y);
            worst_raw = std::max(worst_raw, dr);
            sum_raw += dr;
            double dc = std::hypot(b.points[k].x - x, b.points[k].y - y);
            worst_corr = std::max(worst_corr, dc);
            sum_corr += dc;
            n++;
        }
    }
    std::printf("real acircles: raw vs OpenCV mean %.4f max %.3f px; perspective-corrected vs OpenCV mean %.4f "
                "max %.3f px\n", sum_raw / n, worst_raw, sum_corr / n, worst_corr);
    // The same detector (findCirclesGrid) on the same files, but another OpenCV release and
    // JPEG decoder made the xml in 2020: measured mean 0.015 px, max 0.15 px. Bounds 0.03 /
    // 0.25 px; a misidentified point would be a grid step (>= 20 px) off.
    assert_true(sum_raw / n < 0.03 && worst_raw < 0.25);
    // The perspective correction moves centres by r^2-order amounts: 10 px circles tilted by
    // up to ~40 degrees move by at most a few tenths of a pixel, never by a grid step.
    assert_true(worst_corr < 0.5 && worst_corr > 1e-3);
}

// Detect + calibrate with OpenCV's restrictions there (principal point fixed at OpenCV's
// (320, 256), i.e. o-xy (320, 255); no tangential terms): OpenCV reached RMS 0.0937 px and
// fx = fy = 522.78 px (fx = fy imposed). Our model differs (distortion of the observed
// point, a1..a3 with r0 = 200; fx, fy free, fx = fy is not an option of the adjustment), so
// the bounds are: RMS within 0.01 px of OpenCV's (measured 0.0902), fx and fy within 0.5 %
// of 522.78 (measured 523.0 and 523.7, sigma 1.2 px).
static void real_circle_grid_calibrates_like_opencv(void **)
{
    // No C++ object may be alive at skip(): cmocka leaves the test by longjmp.
    if (data_dir().empty()) {
        std::printf("SKIP: $ZC_SHARED_DIR/data/real/acircles-640x512 not present\n");
        skip();
    }
    const std::string dir = data_dir();
    TargetParams p;
    p.rows = 11;
    p.cols = 4;
    p.spacing = 20;
    Target t = make_target(TargetKind::acircles, p);
    std::vector<Observation> obs;
    for (int i = 1; i <= 25; i++) {
        char name[64];
        std::snprintf(name, sizeof name, "/left%02d.jpg", i);
        Detection d = detect_target(read_image(dir + name), t, name);
        obs.insert(obs.end(), d.points.begin(), d.points.end());
    }
    adjust::Problem problem = adjust::problem_from_observations(obs, "real", 200);
    adjust::Options opt;
    for (int k : {adjust::X0, adjust::Y0, adjust::P1, adjust::P2, adjust::P3})
        opt.fixed.intrinsics(k) = true;
    adjust::Parameters init = adjust::initial_values(problem, adjust::ImageSize{640, 512});
    init.intrinsics(adjust::X0) = 320;
    init.intrinsics(adjust::Y0) = 255;
    adjust::Result r = adjust::adjust(problem, init, opt);
    double fx = r.parameters.intrinsics(adjust::FX), fy = r.parameters.intrinsics(adjust::FY);
    std::printf("real acircles calibration: rms %.4f px (OpenCV 0.0937), fx %.2f +- %.2f, fy %.2f +- %.2f (OpenCV 522.78)\n",
                r.statistics.rms, fx, r.statistics.sigma_intrinsics(adjust::FX), fy,
                r.statistics.sigma_intrinsics(adjust::FY));
    assert_true(r.converged);
    assert_true(std::fabs(r.statistics.rms - 0.0937) < 0.01);
    assert_true(std::fabs(fx / 522.78 - 1) < 0.005 && std::fabs(fy / 522.78 - 1) < 0.005);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(real_circle_grid_matches_opencv_detections),
        cmocka_unit_test(real_circle_grid_calibrates_like_opencv),
    };
    return cmocka_run_group_tests_name("calibrate/detect_real", tests, NULL, NULL);
}
