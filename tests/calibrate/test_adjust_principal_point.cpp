// Principal point by zooming (section 6.1) on a simulated zoom sequence: a still 3-plane
// target, fixed pose, focal length stepped 800 -> 2000 px, lines through the true (x0, y0).
#include <cmath>
#include <cstdio>
#include <cstring>

#include "adjust/principal_point.h"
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

static Problem zoom_sequence(double noise, unsigned seed)
{
    simulate::Scenario s = simulate::scenario("case-II", 1);
    s.camera.intrinsics(X0) = 371.5;
    s.camera.intrinsics(Y0) = 283.25;
    Problem all;
    all.source = "zoom.csv";
    std::mt19937_64 rng(seed);
    for (int k = 0; k < 8; k++) {
        simulate::Camera cam = s.camera;
        cam.intrinsics(FX) = cam.intrinsics(FY) = 800 + 1200.0 * k / 7;
        Problem p = simulate::observe(s.target, cam, s.poses, noise, false, rng);
        p.images[0].name = "zoom" + std::to_string(k);
        all.images.push_back(p.images[0]);
    }
    return all;
}

static void noise_free_zoom_lines_meet_at_the_principal_point(void **state)
{
    (void)state;
    PrincipalPoint pp = principal_point_by_zooming(zoom_sequence(0, 1));
    std::printf("noise-free: (%.9f, %.9f), %zu lines\n", pp.xy(0), pp.xy(1), pp.lines.size());
    assert_true(pp.lines.size() > 50);
    // Exact lines through the principal point: recovered to rounding.
    assert_true(std::fabs(pp.xy(0) - 371.5) < 1e-6 && std::fabs(pp.xy(1) - 283.25) < 1e-6);
}

static void noisy_estimate_is_within_four_sigma(void **state)
{
    (void)state;
    PrincipalPoint pp = principal_point_by_zooming(zoom_sequence(0.2, 2));
    const double sx = std::sqrt(pp.covariance(0, 0)), sy = std::sqrt(pp.covariance(1, 1));
    std::printf("0.2 px noise: (%.3f +- %.3f, %.3f +- %.3f), sigma0 %.3f\n", pp.xy(0), sx, pp.xy(1), sy, pp.sigma0);
    assert_true(sx > 0 && sy > 0 && sx < 2 && sy < 2);
    assert_true(std::fabs(pp.xy(0) - 371.5) < 4 * sx);
    assert_true(std::fabs(pp.xy(1) - 283.25) < 4 * sy);
}

static void a_sequence_without_motion_is_refused(void **state)
{
    (void)state;
    Problem p = zoom_sequence(0, 3);
    for (auto &im : p.images)
        im.points = p.images[0].points; // every step identical: no point moves
    try {
        principal_point_by_zooming(p);
        fail_msg("a still sequence was accepted");
    } catch (const InputError &e) {
        std::printf("%s\n", e.what());
        assert_non_null(std::strstr(e.what(), "zoom.csv"));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(noise_free_zoom_lines_meet_at_the_principal_point),
        cmocka_unit_test(noisy_estimate_is_within_four_sigma),
        cmocka_unit_test(a_sequence_without_motion_is_refused),
    };
    return cmocka_run_group_tests_name("calibrate/adjust_principal_point", tests, NULL, NULL);
}
