// Line-jitter analysis (jitter/jitter.h, paper section 2.3, Table 1) on rendered frames of a
// still grid whose only changes between frames are the renderer's line jitter and noise.
#include <cmath>
#include <cstring>

#include "cli/command.h"
#include "detect/detect.h"
#include "jitter/jitter.h"
#include "render/render.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

static void differences_of_known_points(void **)
{
    auto obs = [](const char *id, double x, double y) {
        Observation o;
        o.point = id;
        o.x = x;
        o.y = y;
        return o;
    };
    std::vector<std::vector<Observation>> frames = {
        {obs("a", 10, 20), obs("b", 30, 40)},
        {obs("a", 10.5, 20), obs("b", 29.9, 40.2), obs("c", 1, 1)},
        {obs("c", 2, 1), obs("a", 10.1, 20.1)},
    };
    JitterStats s = frame_differences(frames);
    assert_int_equal(s.pairs, 2);
    assert_int_equal(s.count, 4); // a, b in the first pair; c, a in the second
    // dx = 0.5, -0.1, 1.0, -0.4: mean 0.25, max 1.0; dy = 0, 0.2, 0, 0.1
    assert_true(std::fabs(s.x.mean - 0.25) < 1e-12 && std::fabs(s.x.max - 1.0) < 1e-12);
    assert_true(std::fabs(s.y.mean - 0.075) < 1e-12 && std::fabs(s.y.max - 0.2) < 1e-12);
    double var = (0.0625 + 0.1225 + 0.5625 + 0.4225) / 3;
    assert_true(std::fabs(s.x.sigma - std::sqrt(var)) < 1e-12);
    bool thrown = false;
    try {
        frame_differences({frames[0]});
    } catch (const InputError &) {
        thrown = true;
    }
    assert_true(thrown);
}

static void averaging_rejects_mismatched_frames(void **)
{
    cv::Mat a(10, 10, CV_8U, cv::Scalar(100)), b(10, 12, CV_8U, cv::Scalar(100));
    cv::Mat avg = average_frames({a, a}, {"a.png", "a2.png"});
    assert_int_equal(avg.type(), CV_16U);
    assert_int_equal(avg.at<uint16_t>(3, 3), 25600);
    try {
        average_frames({a, b}, {"a.png", "b.png"});
        fail_msg("no error");
    } catch (const InputError &e) {
        assert_non_null(std::strstr(e.what(), "b.png"));
    }
}

// Statistics of `frames` frames of the grid, single and averaged by `n`.
static void measure(double jitter, int frames, int n, JitterStats &single, JitterStats &averaged)
{
    TargetParams p;
    p.rows = 4;
    p.cols = 6;
    p.spacing = 20;
    p.line_width = 1.5;
    Target grid = make_target(TargetKind::grid, p);
    Camera cam;
    cam.width = 200;
    cam.height = 150;
    cam.in = zc_intrinsics{99.5, 74.5, 900, 900, 200, 0, 0, 0, 0, 0, 0};
    cam.pose = pose_looking_at({50, 30, 800}, {50, 30, 0}, 0.05, {0, 1, 0});
    RenderOptions o;
    o.blur_sigma = 0.8;
    o.noise_sigma = 2;
    o.supersample = 2;
    o.jitter_sigma = jitter;
    cv::Mat analog = render_analog(grid, cam, o);
    std::vector<cv::Mat> imgs;
    std::vector<std::string> names;
    std::vector<std::vector<Observation>> obs;
    for (int k = 0; k < frames; k++) {
        o.seed = 100 + k;
        imgs.push_back(capture_frames(analog, o));
        names.push_back("f" + std::to_string(k));
        obs.push_back(detect_target(imgs.back(), grid, names.back()).points);
    }
    single = frame_differences(obs);
    std::vector<std::vector<Observation>> avg;
    for (int k = 0; k + n <= frames; k += n) {
        std::vector<cv::Mat> g(imgs.begin() + k, imgs.begin() + k + n);
        std::vector<std::string> gn(names.begin() + k, names.begin() + k + n);
        avg.push_back(detect_target(average_frames(g, gn), grid, "avg").points);
    }
    averaged = frame_differences(avg);
}

static void jitter_shows_in_x_and_averaging_reduces_it(void **)
{
    JitterStats s, a;
    measure(0.3, 64, 8, s, a);
    // Row shifts move the crosses along x only: sigma_x well above sigma_y (noise only).
    assert_true(s.x.sigma > 3 * s.y.sigma);
    // A cross's x is the mean shift of the ~20 rows its vertical branch spans: sigma of a
    // difference about 0.3 * sqrt(2 / 20) = 0.09 px (measured 0.077)
    assert_true(s.x.sigma > 0.04 && s.x.sigma < 0.2);
    assert_true(std::fabs(s.x.mean) < 3 * s.x.sigma / std::sqrt(s.count / 10.0));
    assert_true(s.x.max > 2 * s.x.sigma && s.x.max < 6 * s.x.sigma);
    // Averaging 8 frames divides independent jitter by sqrt(8) = 2.83, less the noise floor
    // (sigma_y); 7 pairs of 4 rows of crosses (the rows share their jitter) give the averaged
    // sigma to about 15 %: bounds 1.9 .. 4.2 (measured 2.2 with 48 frames).
    double ratio = s.x.sigma / a.x.sigma;
    if (ratio < 1.9 || ratio > 4.2)
        fail_msg("averaging reduced sigma_x by %.2f", ratio);
}

static void no_jitter_no_x_excess(void **)
{
    JitterStats s, a;
    measure(0.0, 8, 4, s, a);
    // noise alone (2 grey levels): both axes at the fit's precision, ~0.005 px x sqrt(2)
    assert_true(s.x.sigma < 0.02 && s.y.sigma < 0.02);
    assert_true(s.x.sigma < 2 * s.y.sigma && s.y.sigma < 2 * s.x.sigma);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(differences_of_known_points),
        cmocka_unit_test(averaging_rejects_mismatched_frames),
        cmocka_unit_test(jitter_shows_in_x_and_averaging_reduces_it),
        cmocka_unit_test(no_jitter_no_x_excess),
    };
    return cmocka_run_group_tests_name("calibrate/jitter", tests, NULL, NULL);
}
