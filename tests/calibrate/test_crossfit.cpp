// Sub-pixel cross fit (detect/crossfit.h, paper section 5.2 / eq. 17) against the renderer's
// ground truth, and against cv::cornerSubPix on the same images.
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "detect/crossfit.h"
#include "detect/crossfit_bench.h"
#include "render/scenes.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

// The accuracy figure: blur 0.8 px, noise 2 grey levels, no jitter. Over ~85 crosses
// of 4 views the RMS error of the fit is 0.0058-0.0071 px for five seeds (0.0068 px over 8
// views in bench_crossfit), cornerSubPix's 0.044-0.053 px. Bounds: <= 0.01 px and >= 3 x
// lower than cornerSubPix, with every fit succeeding.
static void fit_beats_cornersubpix_on_rendered_crosses(void **)
{
    CrossBenchResult r = run_cross_benchmark(4, 777);
    assert_true(r.points >= 60);
    assert_int_equal(r.failed_fit, 0);
    assert_true(r.rms_fit <= 0.01);
    assert_true(r.rms_cv >= 3 * r.rms_fit);
}

// The reported sigma (the fit's covariance, sigma0^2 (J'J)^-1 with sigma0^2 = SSR / (m - 11))
// against the actual error over 8 crosses x 20 noise draws (run_sigma_check). The
// covariance is scaled by the residual variance, so it also carries the model's misfit
// (Gaussian profiles for blurred box lines), which inflates it somewhat over the noise's
// effect: measured error / sigma 0.74-1.05 per axis for seeds 1-5 and 11 (z RMS 0.77-1.05). The
// ~1.4 x the other way once seen in bench_crossfit was its renderer's 6 x 6 sampling error
// (~0.003 px in the truth's error, in no fit's noise), not the covariance. Bound: the
// ratio within 0.65-1.2 (the measured range, widened by the ~5 % statistical scatter of
// 160 fits), i.e. sigma neither over- nor under-states the error by more than ~20-35 %.
static void reported_sigma_matches_the_error_spread(void **)
{
    SigmaCheck r = run_sigma_check(8, 20, 0.8, 2, 11);
    assert_int_equal(r.fits, 160);
    assert_int_equal(r.failed, 0);
    for (double ratio : {r.rms_error_x / r.rms_sigma_x, r.rms_error_y / r.rms_sigma_y, r.rms_z})
        if (!(ratio > 0.65 && ratio < 1.2))
            fail_msg("error / sigma %.3f (x %.4f/%.4f, y %.4f/%.4f px)", ratio, r.rms_error_x, r.rms_sigma_x,
                     r.rms_error_y, r.rms_sigma_y);
}

// Noise-free: only the model's misfit (box lines under blur vs. Gaussians, perspective) is left.
static void fit_is_exact_on_a_clean_cross(void **)
{
    Target grid = cross_fit_grid(3, 3);
    Camera cam;
    cam.width = cam.height = 96;
    cam.in = zc_intrinsics{47.3, 48.1, 800, 800, 200, 0, 0, 0, 0, 0, 0};
    cam.pose = pose_looking_at({23, 17, 300}, {20.13, 20.29, 0}, 0.4, {0, 1, 0});
    RenderOptions o;
    o.blur_sigma = 0.8;
    o.supersample = 8; // renderer aliasing ~0.001 px
    cv::Mat img = render(grid, cam, o);
    std::vector<Observation> truth = ground_truth(grid, cam, "one");
    Observation c;
    for (const Observation &o1 : truth)
        if (o1.point == "1_1")
            c = o1;
    assert_string_equal(c.point.c_str(), "1_1");
    CrossFit f = fit_cross(img, c.x + 0.6, c.y - 0.5);
    assert_true(f.ok);
    // 8-bit quantization and the model misfit: measured 0.0018 px; bound 0.003 px
    assert_true(std::hypot(f.x - c.x, f.y - c.y) < 0.003);
    assert_true(f.sigma > 0 && f.sigma < 0.005);
}

static void fit_refuses_windows_without_a_cross(void **)
{
    cv::Mat blank(64, 64, CV_8U, cv::Scalar(40));
    CrossFit f = fit_cross(blank, 32, 32);
    assert_false(f.ok);
    assert_true(f.why.find("contrast") != std::string::npos);
    CrossFit g = fit_cross(blank, 5, 32); // window leaves the image
    assert_false(g.ok);
    assert_true(g.why.find("leaves") != std::string::npos);
    cv::Mat line(64, 64, CV_8U, cv::Scalar(20));
    cv::line(line, {0, 32}, {63, 32}, cv::Scalar(220), 3); // one branch only
    CrossFit h = fit_cross(line, 32, 31);
    assert_false(h.ok);
    assert_true(std::isfinite(h.x) && std::isfinite(h.y));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fit_beats_cornersubpix_on_rendered_crosses),
        cmocka_unit_test(fit_is_exact_on_a_clean_cross),
        cmocka_unit_test(reported_sigma_matches_the_error_spread),
        cmocka_unit_test(fit_refuses_windows_without_a_cross),
    };
    return cmocka_run_group_tests_name("calibrate/crossfit", tests, NULL, NULL);
}
