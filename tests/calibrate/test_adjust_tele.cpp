// The adjustment at the tele end of a zoom lens (fx 11000 px) with a free principal point:
// the ill-conditioned case of the paper's section 6.1 (sigma of the principal point 0.59 px
// at fx 1300, 35 px at 11000), where x0 trades against beta and y0 against alpha. The chosen
// behaviour: converge to the minimum (line search along the Gauss-Newton direction,
// convergence judged against the parameters' sigmas) and report the huge sigma and the
// correlations, honestly. Before, Gauss-Newton with Marquardt damping crept along the valley
// and ran out of its 100 iterations on every seed of the first test.
#include <cmath>
#include <cstdio>

#include "adjust/adjustment.h"
#include "adjust/initial.h"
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

namespace {

struct Setting {
    simulate::Scenario s;
    Problem problem;
};

// The named scenario at focal length fx (fy 0.04 % longer), the camera's distance from the
// target scaled with fx so the object fills the same part of the image (as a zoom does when
// the operator steps back), 0.1 px noise, distortion zero and held fixed.
Setting setting(const char *name, int images, double fx, unsigned seed)
{
    Setting t;
    t.s = simulate::scenario(name, images);
    t.s.camera.intrinsics(FX) = fx;
    t.s.camera.intrinsics(FY) = fx * 1.0004;
    const double scale = fx / 1000.0;
    for (auto &p : t.s.poses)
        for (int c = 0; c < 3; c++)
            p(c) = t.s.aim(c) + (p(c) - t.s.aim(c)) * scale;
    std::mt19937_64 rng(seed);
    t.problem = simulate::observe(t.s.target, t.s.camera, t.s.poses, 0.1, false, rng);
    return t;
}

Options free_principal_point(const Setting &t)
{
    Options opt;
    opt.fixed = t.s.fixed; // distortion fixed; x0, y0, fx, fy and the poses free
    opt.full_covariance = true;
    return opt;
}

double correlation(const Statistics &st, ParamRef a, ParamRef b)
{
    int ia = -1, ib = -1;
    for (size_t k = 0; k < st.free.size(); k++) {
        if (st.free[k].image == a.image && st.free[k].index == a.index)
            ia = int(k);
        if (st.free[k].image == b.image && st.free[k].index == b.index)
            ib = int(k);
    }
    assert_true(ia >= 0 && ib >= 0);
    return st.correlation(ia, ib);
}

} // namespace

// case-II (the 3-plane object seen obliquely), a single image: the hardest geometry.
static void one_oblique_image_at_tele_converges_to_the_minimum_with_its_huge_sigma(void **state)
{
    (void)state;
    for (unsigned seed : {1u, 2u, 4u, 5u}) {
        Setting t = setting("case-II", 1, 11000, seed);
        const Options opt = free_principal_point(t);
        const Parameters init = initial_values(t.problem, {t.s.camera.width, t.s.camera.height});
        Result r = adjust::adjust(t.problem, init, opt);
        const Statistics &st = r.statistics;
        // The same adjustment run to a thousand times tighter a tolerance on 50 times the
        // iterations: the reference minimum.
        Options tight = opt;
        tight.sigma_tolerance = 1e-6;
        tight.max_iterations = 5000;
        Result ref = adjust::adjust(t.problem, init, tight);
        const double cxb = correlation(st, {-1, X0}, {0, BETA}), cya = correlation(st, {-1, Y0}, {0, ALPHA});
        std::printf("seed %u: %d iterations (reference %d): x0 %.1f +- %.1f, y0 %.1f +- %.1f, fx %.0f +- %.0f px; "
                    "r(x0, beta) %.4f, r(y0, alpha) %.4f\n",
                    seed, r.iterations, ref.iterations, r.parameters.intrinsics(X0), st.sigma_intrinsics(X0),
                    r.parameters.intrinsics(Y0), st.sigma_intrinsics(Y0), r.parameters.intrinsics(FX),
                    st.sigma_intrinsics(FX), cxb, cya);
        assert_true(r.converged);
        assert_true(r.iterations < opt.max_iterations);
        assert_true(ref.converged);
        // Stopped at the minimum: within 1 % of a sigma of the reference (the tolerance,
        // 1e-3 sigma per step, with the iteration's linear convergence here, leaves a few
        // 1e-3 sigma).
        for (int k : {X0, Y0, FX, FY})
            assert_true(std::fabs(r.parameters.intrinsics(k) - ref.parameters.intrinsics(k)) <
                        0.01 * st.sigma_intrinsics(k));
        // Honest about it: the principal point is determined only to about a hundred pixels
        // and more (112 to 937 px on these seeds; 50 px is the bound), trading against the
        // angles (|r| 0.977 to 0.9986 on these seeds).
        assert_true(st.sigma_intrinsics(X0) > 50 && st.sigma_intrinsics(Y0) > 50);
        assert_true(cxb < -0.95 && cya > 0.95);
        assert_true(std::isfinite(st.sigma0) && st.rms < 0.2);
    }
}

// case-I (the object facing the camera), three images: Monte Carlo over 50 noise draws at fx
// 11000. The spread of x0 and y0 about the truth must match the reported sigma (about 15 px)
// and the sigma must be the tele one: many times the wide end's (fx 1300, same geometry).
// Under AddressSanitizer (make test's second build, 5x slower) 12 draws: the sanitizers look for
// memory and undefined-behaviour errors, which every draw exercises alike; the 50-draw measure
// is asserted by the plain build, and the band below widens with fewer draws.
#if defined(__SANITIZE_ADDRESS__)
static const int kTrials = 12;
#else
static const int kTrials = 50;
#endif

static void three_images_at_tele_report_an_honest_sigma(void **state)
{
    (void)state;
    double sum2[2] = {0, 0}, sigma2[2] = {0, 0};
    int worst_iterations = 0;
    for (int trial = 0; trial < kTrials; trial++) {
        Setting t = setting("case-I", 3, 11000, 100 + trial);
        const Options opt = free_principal_point(t);
        Result r = adjust::adjust(t.problem, initial_values(t.problem, {t.s.camera.width, t.s.camera.height}), opt);
        assert_true(r.converged);
        worst_iterations = std::max(worst_iterations, r.iterations);
        for (int c = 0; c < 2; c++) {
            const double e = r.parameters.intrinsics(X0 + c) - t.s.camera.intrinsics(X0 + c);
            sum2[c] += e * e;
            sigma2[c] += r.statistics.sigma_intrinsics(X0 + c) * r.statistics.sigma_intrinsics(X0 + c);
        }
    }
    Setting wide = setting("case-I", 3, 1300, 7);
    Result w = adjust::adjust(wide.problem, initial_values(wide.problem, {wide.s.camera.width, wide.s.camera.height}),
                              free_principal_point(wide));
    for (int c = 0; c < 2; c++) {
        const double spread = std::sqrt(sum2[c] / kTrials), predicted = std::sqrt(sigma2[c] / kTrials);
        std::printf("%s at fx 11000: spread %.2f px, predicted sigma %.2f px (ratio %.2f); at fx 1300 sigma %.3f px; "
                    "worst %d iterations\n",
                    c ? "y0" : "x0", spread, predicted, spread / predicted, w.statistics.sigma_intrinsics(X0 + c),
                    worst_iterations);
        // N trials estimate a standard deviation to about 1/sqrt(2 N) (10 % at 50): 3.5 of those
        // either side (0.65..1.35 at 50, 0.29..1.71 at 12).
        const double band = 3.5 / std::sqrt(2.0 * kTrials);
        assert_true(spread / predicted > 1 - band && spread / predicted < 1 + band);
        assert_true(predicted > 20 * w.statistics.sigma_intrinsics(X0 + c));
    }
    assert_true(worst_iterations < 100);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_oblique_image_at_tele_converges_to_the_minimum_with_its_huge_sigma),
        cmocka_unit_test(three_images_at_tele_report_an_honest_sigma),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
