// The simulation studies reproduce the paper's findings with the real adjustment.
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <unistd.h>

#include "simulate/plot.h"
#include "simulate/studies.h"

// cmocka last: its macros clash with the C++ standard headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc;
using namespace zc::simulate;

enum { FX_, FY_, X0_, Y0_, TX_, TY_, TZ_, ALPHA_, BETA_, GAMMA_ };

static void case_one_shows_the_correlation_pattern_of_table_3(void **state)
{
    (void)state;
    std::mt19937_64 rng(1);
    Estimate e = estimate(scenario("case-I", 1), rng);
    const Eigen::MatrixXd &C = e.correlation;
    std::printf("fx-fy %.3f fx-Tz %.3f x0-beta %.3f y0-alpha %.3f Tx-beta %.3f\n", C(FX_, FY_), C(FX_, TZ_),
                C(X0_, BETA_), C(Y0_, ALPHA_), C(TX_, BETA_));
    // The paper: fx-fy 0.95, fx-Tz 0.97, x0-beta -0.97, y0-alpha 0.97, Tx-beta 0.24. The
    // correlations depend on the geometry only (not on the noise draw); the target size is
    // ours, so bounds of a few hundredths.
    assert_true(C(FX_, FY_) > 0.93 && C(FX_, FY_) < 0.97);
    assert_true(C(FX_, TZ_) > 0.95 && C(FX_, TZ_) < 0.99);
    assert_true(C(X0_, BETA_) < -0.95 && C(X0_, BETA_) > -0.995);
    assert_true(C(Y0_, ALPHA_) > 0.95 && C(Y0_, ALPHA_) < 0.995);
    assert_true(C(TX_, BETA_) > 0.2 && C(TX_, BETA_) < 0.3);
    // ... and the uncorrelated pairs of Table 3 stay near zero.
    assert_true(std::fabs(C(FX_, X0_)) < 0.05 && std::fabs(C(X0_, Y0_)) < 0.05 && std::fabs(C(GAMMA_, FX_)) < 0.05);
}

static void monte_carlo_spread_matches_the_predicted_sigma_within_15_percent(void **state)
{
    (void)state;
    std::mt19937_64 rng(2);
    MonteCarlo mc = monte_carlo(scenario("case-I", 1), 200, rng);
    for (int k = 0; k < 10; k++) {
        double ratio = mc.spread[k] / mc.predicted[k];
        std::printf("%-6s predicted %.4g spread %.4g ratio %.3f bias %.3g\n", table_parameters()[k].c_str(),
                    mc.predicted[k], mc.spread[k], ratio, mc.bias[k]);
        // With 200 trials the sample standard deviation has a relative error of 1/sqrt(400)
        // = 5 %: 15 % is 3 of those. A cofactor off by a factor (wrong weight, wrong
        // redundancy) fails it.
        assert_true(std::fabs(ratio - 1) < 0.15);
        // Unbiased: the mean error within 4 standard errors (sigma / sqrt(200)).
        assert_true(std::fabs(mc.bias[k]) < 4 * mc.predicted[k] / std::sqrt(200.0));
    }
}

static void x0_fixed_five_pixels_off_is_absorbed_by_beta_as_in_table_5(void **state)
{
    (void)state;
    std::mt19937_64 rng(3);
    auto es = fixed_offsets(scenario("case-I", 1), rng,
                            {{"full", false, false, {0, 0}}, {"x0+5", true, false, {5, 0}}, {"y0+5", false, true, {0, 5}}});
    // Table 5: beta -0.274 deg with x0 = 355, alpha 0.276 deg with y0 = 355 (5 px / 1000 px
    // = 0.286 deg at the image centre); the other parameters move by less than their sigma.
    std::printf("beta %.3f alpha %.3f\n", es[1].computed[BETA_], es[2].computed[ALPHA_]);
    assert_true(std::fabs(es[1].computed[BETA_] - es[0].computed[BETA_] + 0.28) < 0.03);
    assert_true(std::fabs(es[2].computed[ALPHA_] - es[0].computed[ALPHA_] - 0.28) < 0.03);
    for (int p : {FX_, FY_, TZ_, GAMMA_}) {
        assert_true(std::fabs(es[1].computed[p] - es[0].computed[p]) < es[0].sigma[p]);
        assert_true(std::fabs(es[2].computed[p] - es[0].computed[p]) < es[0].sigma[p]);
    }
    // sigma0 grows (the paper: 0.192 -> 0.238): the offset is not absorbed exactly.
    assert_true(es[1].sigma0 > 1.05 * es[0].sigma0);
}

static void sigma_hat_grows_linearly_with_noise_and_falls_with_images(void **state)
{
    (void)state;
    std::mt19937_64 rng(4);
    Sweep n = sweep_noise(scenario("case-I", 1), {0.1, 0.5, 1.0}, rng);
    for (int p = 0; p < 10; p++) {
        // Fig. 6: sigma-hat / noise is the geometry's sqrt(c_ii) times sigma0-hat / noise,
        // constant up to sigma0's sampling error (~3 % at r ~ 700): within 10 %.
        double k0 = n.sigma[0][p] / 0.1, k1 = n.sigma[1][p] / 0.5, k2 = n.sigma[2][p] / 1.0;
        assert_true(std::fabs(k1 / k0 - 1) < 0.1 && std::fabs(k2 / k0 - 1) < 0.1);
    }
    Sweep m = sweep_images(scenario("case-I", 1), {1, 4, 10}, 0.5, rng);
    // Fig. 7: more images, smaller sigma of the intrinsics (by more than sqrt-ish).
    for (int p : {FX_, FY_, X0_, Y0_}) {
        assert_true(m.sigma[1][p] < 0.7 * m.sigma[0][p]);
        assert_true(m.sigma[2][p] < 0.8 * m.sigma[1][p]);
    }
}

static void plot_writes_a_png(void **state)
{
    (void)state;
    const std::string file = "/tmp/zc_test_simulate_plot_" + std::to_string(::getpid()) + ".png";
    const char *path = file.c_str();
    plot_png(path, "t", "x", "y", {1, 2, 3}, {{"a", {1, 2, 3}}, {"b", {3, 1, 2}}});
    cv::Mat img = cv::imread(path);
    assert_int_equal(img.cols, 720);
    assert_int_equal(img.rows, 480);
    std::remove(path);
    try {
        plot_png("/nonexistent-dir/x.png", "t", "x", "y", {1}, {{"a", {1}}});
        fail_msg("unwritable path accepted");
    } catch (const InputError &) {
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(case_one_shows_the_correlation_pattern_of_table_3),
        cmocka_unit_test(monte_carlo_spread_matches_the_predicted_sigma_within_15_percent),
        cmocka_unit_test(x0_fixed_five_pixels_off_is_absorbed_by_beta_as_in_table_5),
        cmocka_unit_test(sigma_hat_grows_linearly_with_noise_and_falls_with_images),
        cmocka_unit_test(plot_writes_a_png),
    };
    return cmocka_run_group_tests_name("calibrate/simulate", tests, NULL, NULL);
}
