// Detection and identification (detect/detect.h) on rendered images of every target kind,
// scored against the renderer's ground truth, and every bad-image error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "cli/command.h"
#include "detect/detect_bench.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

static RenderOptions capture()
{
    RenderOptions o;
    o.blur_sigma = 0.8;
    o.noise_sigma = 2;
    o.supersample = 2;
    return o;
}

// Bounds for all kinds: nothing misidentified (a wrong id is > 0.5 px from its truth), no
// image lost; the sub-pixel RMS is measured 0.017-0.03 px in bench_detect, bound 0.06 px.
static void expect_clean(const IdentificationStats &s, double min_fraction)
{
    assert_int_equal(s.misidentified, 0);
    if (s.images_failed != 0)
        fail_msg("%d images failed, first: %s", s.images_failed, s.first_failure.c_str());
    assert_true(s.eligible > 0);
    if (s.identified < min_fraction * s.eligible)
        fail_msg("identified %d of %d eligible", s.identified, s.eligible);
    assert_true(s.rms < 0.06);
}

static void grid_identified_from_centre_dot(void **)
{
    TargetParams p;
    p.rows = 5;
    p.cols = 7;
    p.spacing = 20;
    p.line_width = 1.5;
    Target grid = make_target(TargetKind::grid, p);
    SceneSpec spec;
    spec.f = 900;
    spec.at = {60, 40, 0};
    spec.up = {0, 1, 0};
    spec.distance = 700;
    spec.max_tilt = 0.4;
    spec.max_roll = 0.4;
    spec.seed = 5;
    // measured 97 % over 50 views in bench_detect (the losses: crossings next to the dot
    // whose window holds it, and windows cut by the border)
    expect_clean(run_identification(grid, spec, capture(), 6), 0.9);
}

// The measure: over >= 50 poses and zoom settings, >= 99 % of the control points
// whose whole 31 x 31 window is in the image identified, none misidentified. Two zoom
// settings (f 700 and 900 px, the camera 2.2 f away so the cube fills the same part of the
// frame while perspective changes) x 25 poses within 0.3 rad of the cube's diagonal: its
// faces are seen at 25-70 degrees from their normals, every point of all three faces
// counted. Measured 100 % (f 700) and 99.99 % (f 900) over 60 poses each in bench_detect's
// sweep; the bound 99 % is the issue's. Faces seen beyond ~68 degrees (cells under ~7 px
// across at this scale) are reported in bench_detect, not claimed here.
// Under AddressSanitizer (make test's second build, seconds an image against 0.5 s plain) 4 poses
// per zoom setting: the sanitizers look for memory and undefined-behaviour errors, which every
// pose exercises alike; the 50-pose measure itself is asserted by the plain build.
#if defined(__SANITIZE_ADDRESS__)
static const int kCubePoses = 4;
#else
static const int kCubePoses = 25;
#endif

static void cube_identified_from_central_point(void **)
{
    Target cube = make_target(TargetKind::cube, TargetParams{});
    SceneSpec spec;
    // the frame size; cells of 15-25 px
    spec.width = 768;
    spec.height = 576;
    spec.a1 = 0.02;
    spec.at = {150, 150, 150};
    spec.axis = {0.577350269, 0.577350269, 0.577350269};
    spec.max_tilt = 0.3;
    spec.max_roll = 0.3;
    IdentificationStats all;
    for (double f : {700.0, 900.0}) {
        spec.f = f;
        spec.distance = 2.2 * f;
        spec.seed = f == 700 ? 9 : 10;
        IdentificationStats s = run_identification(cube, spec, capture(), kCubePoses);
        all.images += s.images;
        all.images_failed += s.images_failed;
        all.eligible += s.eligible;
        all.identified += s.identified;
        all.misidentified += s.misidentified;
        all.rms = std::max(all.rms, s.rms);
        if (all.first_failure.empty())
            all.first_failure = s.first_failure;
    }
    assert_int_equal(all.images, 2 * kCubePoses);
    expect_clean(all, 0.99);
}

static void opencv_kinds_identified_in_opencv_order(void **)
{
    for (TargetKind k : {TargetKind::chessboard, TargetKind::circles, TargetKind::acircles}) {
        Target t = make_target(k, TargetParams{});
        SceneSpec spec;
        spec.f = 400;
        spec.at = {k == TargetKind::acircles ? 70.0 : 80.0, k == TargetKind::acircles ? 100.0 : 50.0, 0};
        spec.axis = {0, 0, -1};
        spec.up = {0, -1, 0};
        spec.distance = k == TargetKind::acircles ? 650 : 500;
        spec.max_tilt = 0.4;
        spec.seed = 3;
        IdentificationStats ours = run_identification(t, spec, capture(), 3);
        expect_clean(ours, 1.0);
        DetectOptions raw;
        raw.refine = false;
        IdentificationStats cv = run_identification(t, spec, capture(), 3, raw);
        // the saddle fit / circle correction beats OpenCV's raw points (measured 2-2.7 x)
        assert_true(ours.rms < cv.rms);
    }
}

// detect_target(read_image(path)) throws an InputError naming the file with `needle`.
static void expect_bad_image(const std::string &path, const Target &t, const char *needle)
{
    try {
        cv::Mat img = read_image(path);
        detect_target(img, t, path);
    } catch (const InputError &e) {
        std::string m = e.what();
        if (m.find(path) == std::string::npos || m.find(needle) == std::string::npos)
            fail_msg("'%s' lacks '%s'", m.c_str(), needle);
        return;
    }
    fail_msg("%s: no error", path.c_str());
}

static void bad_images_are_reported_with_their_name(void **)
{
    char dir[] = "/tmp/zc_test_detect_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string d = dir;
    cv::Mat blank(120, 160, CV_8U, cv::Scalar(0)), sat(120, 160, CV_8U, cv::Scalar(255)), noise(120, 160, CV_8U);
    cv::randu(noise, 0, 256);
    cv::imwrite(d + "/blank.png", blank);
    cv::imwrite(d + "/saturated.png", sat);
    cv::imwrite(d + "/noise.png", noise);
    std::vector<uchar> png;
    cv::imencode(".png", noise, png);
    std::ofstream(d + "/truncated.png", std::ios::binary).write(reinterpret_cast<const char *>(png.data()), png.size() / 3);
    std::ofstream(d + "/text.png") << "not an image\n";
    std::ofstream(d + "/empty.png");
    for (TargetKind k : {TargetKind::cube, TargetKind::grid, TargetKind::chessboard, TargetKind::circles,
                         TargetKind::acircles}) {
        Target t = make_target(k, TargetParams{});
        for (const char *f : {"/blank.png", "/saturated.png", "/noise.png"})
            expect_bad_image(d + f, t, "no target found");
        expect_bad_image(d + "/truncated.png", t, "cannot decode");
        expect_bad_image(d + "/text.png", t, "cannot decode");
        expect_bad_image(d + "/empty.png", t, "empty file");
        expect_bad_image(d + "/missing.png", t, "no such file");
    }
    for (const char *f : {"/blank.png", "/saturated.png", "/noise.png", "/truncated.png", "/text.png", "/empty.png"})
        std::remove((d + f).c_str());
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grid_identified_from_centre_dot),
        cmocka_unit_test(cube_identified_from_central_point),
        cmocka_unit_test(opencv_kinds_identified_in_opencv_order),
        cmocka_unit_test(bad_images_are_reported_with_their_name),
    };
    return cmocka_run_group_tests_name("calibrate/detect", tests, NULL, NULL);
}
