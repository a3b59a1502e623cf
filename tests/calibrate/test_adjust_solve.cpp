// The adjustment against synthetic data with known truth (simulate/scene.h projects through
// lib's zc_project): recovery, accuracy against the reported sigmas, fixed parameters,
// weights, statistics identities, refusals, and data snooping.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <string>

#include "adjust/adjustment.h"
#include "adjust/from_observations.h"
#include "adjust/initial.h"
#include "adjust/snooping.h"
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
using zc::simulate::deg;

// case-I's 3-plane object and camera with distortion of a real lens (about 3 px at the
// image corners), five images.
static simulate::Scenario distorted_scenario(int images)
{
    simulate::Scenario s = simulate::scenario("case-I", images);
    s.camera.intrinsics(A1) = 2e-3;
    s.camera.intrinsics(A2) = -3e-4;
    s.camera.intrinsics(A3) = 2e-5;
    s.camera.intrinsics(P1) = 4e-6;
    s.camera.intrinsics(P2) = -3e-6;
    s.camera.intrinsics(P3) = 2e-7;
    s.fixed = FixedMask();
    return s;
}

static void noise_free_data_recovers_every_parameter(void **state)
{
    (void)state;
    simulate::Scenario s = distorted_scenario(5);
    std::mt19937_64 rng(7);
    Problem p = simulate::observe(s.target, s.camera, s.poses, 0.0, false, rng);
    Parameters init = initial_values(p, {s.camera.width, s.camera.height});
    Options opt; // all 10 + 30 parameters free
    Result r = adjust::adjust(p, init, opt);
    assert_true(r.converged);
    // 1e-6 relative (absolute 1e-6 for values below 1, e.g. angles in rad, Tx = 0 mm); the
    // distortion coefficients relative to the size of their effect (1e-6 of the true value).
    for (int k = 0; k < kIntrinsics; k++) {
        double t = s.camera.intrinsics(k), e = r.parameters.intrinsics(k);
        double tol = (k >= A1 && k <= P3) ? 1e-6 * std::fabs(t) : 1e-6 * std::max(1.0, std::fabs(t));
        if (!(std::fabs(e - t) <= tol))
            std::printf("%s: true %.12g estimated %.12g\n", intrinsic_name(k), t, e);
        assert_true(std::fabs(e - t) <= tol);
    }
    for (size_t j = 0; j < s.poses.size(); j++)
        for (int k = 0; k < kExtrinsics; k++)
            assert_true(std::fabs(r.parameters.poses[j](k) - s.poses[j](k)) <= 1e-6 * std::max(1.0, std::fabs(s.poses[j](k))));
    assert_true(r.statistics.rms < 1e-8);
}

static void noisy_estimates_agree_with_truth_within_four_sigma(void **state)
{
    (void)state;
    simulate::Scenario s = distorted_scenario(5);
    s.fixed.intrinsics(P3) = true; // p3 ~ 1e-7 is not resolvable at 0.2 px noise
    const double sigma = 0.2;
    std::mt19937_64 rng(11);
    Problem p = simulate::observe(s.target, s.camera, s.poses, sigma, false, rng);
    Parameters init = initial_values(p, {s.camera.width, s.camera.height});
    init.intrinsics(P3) = s.camera.intrinsics(P3);
    Options opt;
    opt.fixed = s.fixed;
    opt.full_covariance = true;
    Result r = adjust::adjust(p, init, opt);
    const Statistics &st = r.statistics;
    // A correct sigma gives |error| < 4 sigma for each of the 39 parameters with probability
    // 1 - 39 x 6e-5 (fixed seed, so deterministic); a wrong derivative or cofactor fails it.
    for (int k = 0; k < kIntrinsics; k++) {
        if (s.fixed.intrinsics(k))
            continue;
        double err = std::fabs(r.parameters.intrinsics(k) - s.camera.intrinsics(k));
        std::printf("%-3s err %.3g sigma %.3g\n", intrinsic_name(k), err, st.sigma_intrinsics(k));
        assert_true(st.sigma_intrinsics(k) > 0);
        assert_true(err < 4 * st.sigma_intrinsics(k));
    }
    for (size_t j = 0; j < s.poses.size(); j++)
        for (int k = 0; k < kExtrinsics; k++)
            assert_true(std::fabs(r.parameters.poses[j](k) - s.poses[j](k)) < 4 * st.sigma_poses[j](k));
    // sigma0 estimates the noise: with r ~ 3500 its relative spread is 1/sqrt(2r) ~ 1.2 %.
    std::printf("sigma0 %.4f (true %.2f), r = %d\n", st.sigma0, sigma, st.redundancy);
    assert_true(std::fabs(st.sigma0 - sigma) < 0.05 * sigma);
    // Section 3.4 identities: r = N - u, q = r/N, the redundancy numbers sum to r.
    assert_int_equal(st.redundancy, st.equations - st.unknowns);
    assert_int_equal(st.unknowns, 9 + 30);
    double sum_r = 0;
    for (const auto &im : st.points)
        for (const auto &ps : im)
            sum_r += ps.redundancy.sum();
    assert_true(std::fabs(sum_r - st.redundancy) < 1e-6 * st.redundancy);
    assert_true(std::fabs(st.relative_redundancy - double(st.redundancy) / st.equations) < 1e-15);
    // Correlations are a correlation matrix: unit diagonal, symmetric, within [-1, 1].
    for (int a = 0; a < st.unknowns; a++) {
        assert_true(std::fabs(st.correlation(a, a) - 1) < 1e-12);
        for (int b = 0; b < st.unknowns; b++)
            assert_true(std::fabs(st.correlation(a, b)) <= 1 + 1e-12);
    }
}

static void fixed_principal_point_stays_and_beta_absorbs_the_offset(void **state)
{
    (void)state;
    // Table 5: x0 fixed 5 px off the truth; beta compensates by about -5/fx rad.
    simulate::Scenario s = simulate::scenario("case-I", 1);
    std::mt19937_64 rng(3);
    Problem p = simulate::observe(s.target, s.camera, s.poses, 0.0, false, rng);
    Parameters init;
    init.intrinsics = s.camera.intrinsics;
    init.intrinsics(X0) = 355;
    init.poses = s.poses;
    Options opt;
    opt.fixed = s.fixed;
    opt.fixed.intrinsics(X0) = true;
    Result r = adjust::adjust(p, init, opt);
    assert_true(r.parameters.intrinsics(X0) == 355);
    assert_true(r.statistics.sigma_intrinsics(X0) == 0);
    assert_int_equal(r.statistics.unknowns, 9);
    const double beta = r.parameters.poses[0](BETA);
    std::printf("beta %.4f deg for x0 +5 px (-5/fx = %.4f deg)\n", simulate::to_deg(beta), simulate::to_deg(-5.0 / 1000));
    // The paper's -0.274 deg; exact compensation of a 5 px shift at the image centre is
    // -0.286 deg, the parallax of the 3 planes makes it partial: within 20 % of that.
    assert_true(std::fabs(beta - (-5.0 / 1000)) < 0.2 * 5.0 / 1000);
    // y0, alpha barely move (they are uncorrelated with x0 in case I).
    assert_true(std::fabs(r.parameters.intrinsics(Y0) - 350) < 0.05);
}

static void weights_make_sigma0_the_unit_weight_error(void **state)
{
    (void)state;
    // Two images with 0.1 px noise and two with 0.5 px, each weighted 1/sigma^2: sigma0 ~ 1.
    simulate::Scenario s = simulate::scenario("case-I", 4);
    std::mt19937_64 rng(5);
    std::vector<Pose> a(s.poses.begin(), s.poses.begin() + 2), b(s.poses.begin() + 2, s.poses.end());
    Problem pa = simulate::observe(s.target, s.camera, a, 0.1, true, rng);
    Problem pb = simulate::observe(s.target, s.camera, b, 0.5, true, rng);
    Problem p = pa;
    for (auto &im : pb.images) {
        im.name += "b";
        p.images.push_back(im);
    }
    Parameters init = initial_values(p, {700, 700});
    Options opt;
    opt.fixed = s.fixed;
    Result weighted = adjust::adjust(p, init, opt);
    std::printf("weighted sigma0 %.4f\n", weighted.statistics.sigma0);
    // r ~ 2900: sigma0's spread ~1.3 %; 5 % bounds.
    assert_true(std::fabs(weighted.statistics.sigma0 - 1) < 0.05);
    // The same data unweighted: sigma0 is then the pooled noise in px, between 0.1 and 0.5.
    Problem pu = p;
    for (auto &im : pu.images)
        for (auto &pt : im.points)
            pt.weight = 1;
    Result unweighted = adjust::adjust(pu, init, opt);
    const double pooled = std::sqrt((0.1 * 0.1 + 0.5 * 0.5) / 2);
    assert_true(std::fabs(unweighted.statistics.sigma0 - pooled) < 0.05 * pooled);
    // Weighting helps: predicted sigma of fx is smaller with the right weights.
    assert_true(weighted.statistics.sigma_intrinsics(FX) < unweighted.statistics.sigma_intrinsics(FX));
}

static void fronto_parallel_plane_is_refused_naming_fx_fy_tz(void **state)
{
    (void)state;
    // One plane parallel to the image: focal length and distance trade exactly.
    simulate::Scenario s = simulate::scenario("case-I", 1);
    s.target = simulate::shifted_planes(11, 11, 80, 1, 0);
    std::mt19937_64 rng(1);
    Problem p = simulate::observe(s.target, s.camera, s.poses, 0.0, false, rng);
    Parameters init;
    init.intrinsics = s.camera.intrinsics;
    init.poses = s.poses;
    Options opt;
    opt.fixed = s.fixed;
    try {
        adjust::adjust(p, init, opt);
        fail_msg("a fronto-parallel plane was not refused");
    } catch (const SingularError &e) {
        std::printf("refusal: %s\n", e.what());
        const auto &n = e.parameters();
        auto has = [&](const std::string &x) { return std::find(n.begin(), n.end(), x) != n.end(); };
        for (const char *name : {"x0", "y0", "fx", "fy", "Tx[img1]", "Ty[img1]", "Tz[img1]"})
            assert_true(has(name));
        assert_true(std::string(e.what()).find("fx") != std::string::npos);
    }
    // The plane also ties the principal point to the position in the plane (x0-Tx, y0-Ty):
    // fixing x0, y0 and the distance Tz resolves all three.
    opt.fixed.intrinsics(X0) = opt.fixed.intrinsics(Y0) = true;
    opt.fixed.poses.assign(1, Eigen::Matrix<bool, 6, 1>::Constant(false));
    opt.fixed.poses[0](TZ) = true;
    Result r = adjust::adjust(p, init, opt);
    assert_true(std::fabs(r.parameters.intrinsics(FX) - 1000) < 1e-6);
}

static Problem problem_from_csv(const std::string &csv)
{
    return problem_from_observations(parse_observations(csv, "obs.csv"), "obs.csv", 200);
}

static void bad_input_is_refused_naming_file_and_line(void **state)
{
    (void)state;
    simulate::Scenario s = simulate::scenario("case-I", 1);
    std::mt19937_64 rng(1);
    Problem p = simulate::observe(s.target, s.camera, s.poses, 0.2, false, rng);
    p.source = "obs.csv";
    Parameters init;
    init.intrinsics = s.camera.intrinsics;
    init.poses = s.poses;
    Options opt;
    opt.fixed = s.fixed;
    // Non-finite observation (the API path; the CSV parser refuses them too).
    Problem bad = p;
    bad.images[0].points[4].x(1) = NAN;
    bad.images[0].points[4].line = 6;
    try {
        adjust::adjust(bad, init, opt);
        fail_msg("NaN accepted");
    } catch (const InputError &e) {
        std::printf("%s\n", e.what());
        assert_non_null(std::strstr(e.what(), "obs.csv:6"));
        assert_non_null(std::strstr(e.what(), "non-finite"));
    }
    // A point id that names two different world points.
    const char *csv = "image,point,X,Y,Z,x,y\n"
                      "a,p1,0,0,0,1,1\n"
                      "a,p2,1,0,0,2,1\n"
                      "a,p3,0,1,0,1,2\n"
                      "b,p1,0,0,0,1,1\n"
                      "b,p2,1,0,5,2,1\n"
                      "b,p3,0,1,0,1,2\n";
    try {
        validate(problem_from_csv(csv), Options());
        fail_msg("inconsistent point id accepted");
    } catch (const InputError &e) {
        std::printf("%s\n", e.what());
        assert_non_null(std::strstr(e.what(), "obs.csv:6"));
        assert_non_null(std::strstr(e.what(), "p2"));
    }
    // Fewer equations than unknowns: 3 points (6 equations) for 10 + 6 unknowns.
    const char *few = "image,point,X,Y,Z,x,y\na,p1,0,0,0,1,1\na,p2,1,0,0,2,1\na,p3,0,1,0,1,2\n";
    try {
        validate(problem_from_csv(few), Options());
        fail_msg("3 points for 16 unknowns accepted");
    } catch (const InputError &e) {
        std::printf("%s\n", e.what());
        assert_non_null(std::strstr(e.what(), "6 equations for 16 free unknowns"));
    }
    // An image with too few points for its pose.
    Problem two = p;
    two.images[0].points.resize(2);
    try {
        validate(two, opt);
        fail_msg("2-point image accepted");
    } catch (const InputError &e) {
        assert_non_null(std::strstr(e.what(), "img1"));
    }
}

static void data_snooping_removes_the_blunders_and_only_them(void **state)
{
    (void)state;
    // Three images of the 3-plane object (~1000 points), 5 observations moved by 5 px.
    simulate::Scenario s = simulate::scenario("case-I", 3);
    std::mt19937_64 rng(21);
    Problem clean = simulate::observe(s.target, s.camera, s.poses, 0.2, false, rng);
    size_t total = 0;
    for (const auto &im : clean.images)
        total += im.points.size();
    assert_true(total >= 900);
    Problem dirty = clean;
    const size_t which[5][2] = {{0, 10}, {0, 200}, {1, 57}, {2, 3}, {2, 150}};
    const double dir[5][2] = {{5, 0}, {0, -5}, {3.5355, 3.5355}, {-5, 0}, {0, 5}};
    std::vector<std::string> blunders;
    for (int b = 0; b < 5; b++) {
        auto &pt = dirty.images[which[b][0]].points[which[b][1]];
        pt.x += Eigen::Vector2d(dir[b][0], dir[b][1]);
        blunders.push_back(dirty.images[which[b][0]].name + "/" + pt.point);
    }
    Parameters init = initial_values(dirty, {700, 700});
    Options opt;
    opt.fixed = s.fixed;
    SnoopingResult sr = adjust_with_data_snooping(dirty, init, opt);
    // The five blunders (|w| ~ 5 px / 0.2 px = 25) go first; after them only the test's false
    // alarms, P(|w| > 3.29) = 0.001 per coordinate, ~2 expected among ~2000 (at most 6 here).
    assert_true(sr.removed.size() >= 5 && sr.removed.size() <= 11);
    for (size_t k = 0; k < sr.removed.size(); k++) {
        const auto &rp = sr.removed[k];
        std::printf("removed %s/%s w = %.1f\n", rp.image.c_str(), rp.point.c_str(), rp.w);
        bool blunder = std::find(blunders.begin(), blunders.end(), rp.image + "/" + rp.point) != blunders.end();
        assert_true(blunder == (k < 5));
        if (!blunder)
            assert_true(rp.w < 4.5);
    }
    // Unaffected: the cleaned estimate is the adjustment of the blunder-free observations
    // less the removed points (same data: equal to 1e-6 sigma), and within 4 sigma of truth.
    Problem ref_problem = clean;
    for (auto &im : ref_problem.images)
        im.points.erase(std::remove_if(im.points.begin(), im.points.end(),
                                       [&](const ImagePoint &pt) {
                                           for (const auto &rp : sr.removed)
                                               if (rp.image == im.name && rp.point == pt.point)
                                                   return true;
                                           return false;
                                       }),
                        im.points.end());
    Result ref = adjust::adjust(ref_problem, init, opt);
    for (int k : {X0, Y0, FX, FY}) {
        double d = std::fabs(sr.result.parameters.intrinsics(k) - ref.parameters.intrinsics(k));
        assert_true(d < 1e-6 * ref.statistics.sigma_intrinsics(k));
        assert_true(std::fabs(sr.result.parameters.intrinsics(k) - s.camera.intrinsics(k)) <
                    4 * sr.result.statistics.sigma_intrinsics(k));
    }
    assert_true(std::fabs(sr.result.statistics.sigma0 - 0.2) < 0.01);
    // Blunder-free data: nothing removed at 3.29 (P(any |w| > 3.29) over ~2000 is ~0.9 per
    // run... so the check uses the critical value of a 0.001 family-wise test instead: 4.9).
    SnoopingOptions strict;
    strict.critical = 4.9;
    SnoopingResult none = adjust_with_data_snooping(clean, init, opt, strict);
    assert_int_equal(none.removed.size(), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(noise_free_data_recovers_every_parameter),
        cmocka_unit_test(noisy_estimates_agree_with_truth_within_four_sigma),
        cmocka_unit_test(fixed_principal_point_stays_and_beta_absorbs_the_offset),
        cmocka_unit_test(weights_make_sigma0_the_unit_weight_error),
        cmocka_unit_test(fronto_parallel_plane_is_refused_naming_fx_fy_tz),
        cmocka_unit_test(bad_input_is_refused_naming_file_and_line),
        cmocka_unit_test(data_snooping_removes_the_blunders_and_only_them),
    };
    return cmocka_run_group_tests_name("calibrate/adjust_solve", tests, NULL, NULL);
}
