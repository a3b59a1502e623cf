// zoomcal detect on the 25 real 640x512 images of a 4 x 11 asymmetric circle grid (20 mm) in
// $ZC_SHARED_DIR/data/real/acircles-640x512/, against OpenCV's own detections stored with
// OpenCV's calibration there (opencv_result_left.xml, image_points_left). Skips with a
// message when the shared folder is absent.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>

#include <opencv2/core.hpp>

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
    std::string dir = data_dir();
    if (dir.empty()) {
        std::printf("SKIP: $ZC_SHARED_DIR/data/real/acircles-640x512 not present\n");
        skip();
    }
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(real_circle_grid_matches_opencv_detections),
    };
    return cmocka_run_group_tests_name("calibrate/detect_real", tests, NULL, NULL);
}
