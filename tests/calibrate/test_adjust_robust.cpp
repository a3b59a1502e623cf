// The robust start (adjust/initial.h): gross blunders in the observations of the demo's target
// (scripts/demo.sh: the 11 x 9 line grid, 20 mm, three oblique views at zoom 0, focus 0 of the
// simulated 640 x 480 lens) do not capture the initial values, and the least squares with
// data snooping that follows (as `zoomcal calibrate`, `grid` and `principal-point` run it)
// recovers the calibration of the clean data.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <stdexcept>

#include "adjust/from_observations.h"
#include "adjust/initial.h"
#include "adjust/robust.h"
#include "render/render.h"
#include "target/target.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;
using namespace zc::adjust;

namespace {

constexpr double kSigma = 0.01; // px, the detector's own sigmas on rendered grids (0.006-0.03)

// The demo's captures at zoom 0, focus 0 (scripts/demo.sh: fx_of, a1_of, the three eyes),
// projected exactly (render's ground truth), with Gaussian noise of kSigma and that sigma.
std::vector<Observation> demo_observations(std::mt19937_64 &rng)
{
    TargetParams tp;
    tp.rows = 9;
    tp.cols = 11;
    tp.spacing = 20;
    Target target = make_target(TargetKind::grid, tp);
    Camera cam;
    cam.width = 640;
    cam.height = 480;
    const double fx = 1300 * (1 + 0.03 * (0 - 0.5));
    cam.in.fx = fx;
    cam.in.fy = fx * 1.0004;
    cam.in.x0 = 322.4;
    cam.in.y0 = 236.8;
    cam.in.r0 = 200;
    cam.in.a1 = -2e-3;
    const double d = fx * 200 / 420;
    const double views[3][2] = {{0.45, 0.05}, {-0.35, 0.3}, {0.05, -0.45}};
    std::normal_distribution<double> noise(0, kSigma);
    std::vector<Observation> all;
    for (int v = 0; v < 3; v++) {
        const double a = views[v][0], b = views[v][1], n = std::sqrt(1 + a * a + b * b);
        cam.pose = pose_looking_at({100 + d * a / n, 80 + d * b / n, d / n}, {100, 80, 0}, 0, {0, 1, 0});
        auto obs = ground_truth(target, cam, "capture_000" + std::to_string(v + 1) + ".png");
        for (auto &o : obs) {
            o.x += noise(rng);
            o.y += noise(rng);
            o.sigma = kSigma;
        }
        all.insert(all.end(), obs.begin(), obs.end());
    }
    return all;
}

// What `zoomcal calibrate` and `grid` do with OBS.csv (p3 fixed, snooping at its default).
SnoopingResult calibrate(const std::vector<Observation> &obs)
{
    Problem p = problem_from_observations(obs, "OBS.csv", 200);
    Options opt;
    opt.fixed.intrinsics(P3) = true;
    validate(p, opt);
    Parameters init = initial_values(p, {640, 480});
    return adjust_robustly(p, init, opt);
}

void fifty_blunder_trials_recover_the_clean_calibration(void **state)
{
    (void)state;
    std::mt19937_64 rng(17);
    const std::vector<Observation> clean = demo_observations(rng);
    assert_int_equal(clean.size(), 297); // 99 crossings in each of the 3 views
    const SnoopingResult ref = calibrate(clean);
    assert_true(ref.result.converged);
    assert_true(ref.removed.size() <= 3); // clean data: at most the test's false alarms
    const Intrinsics &sig = ref.result.statistics.sigma_intrinsics;
    int passed = 0, trials = 0;
    double worst = 0;
    // Under AddressSanitizer (make test's second build) every 4th trial, both kinds: the
    // sanitizers look for memory and undefined-behaviour errors, which every trial exercises
    // alike; all 50 run in the plain build.
#if defined(__SANITIZE_ADDRESS__)
    const int stride = 4;
#else
    const int stride = 1;
#endif
    for (int t = 0; t < 50; t += stride) {
        trials++;
        // Trials 0-19: one blunder; 20-49: 2 to 14 (5 % of 297 is 14.85).
        const int nb = t < 20 ? 1 : std::uniform_int_distribution<int>(2, 14)(rng);
        std::vector<Observation> dirty = clean;
        std::set<size_t> chosen;
        while (chosen.size() < size_t(nb))
            chosen.insert(std::uniform_int_distribution<size_t>(0, dirty.size() - 1)(rng));
        for (size_t k : chosen) {
            // A mislabelled cross or a reflection: 30 to 300 px away, any direction.
            const double r = std::uniform_real_distribution<double>(30, 300)(rng);
            const double phi = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
            dirty[k].x += r * std::cos(phi);
            dirty[k].y += r * std::sin(phi);
        }
        SnoopingResult sr;
        bool ok = true;
        try {
            sr = calibrate(dirty);
        } catch (const InputError &e) {
            std::printf("trial %d (%d blunders): %s\n", t, nb, e.what());
            ok = false;
        }
        double dev = INFINITY;
        if (ok) {
            // Every blunder found.
            std::set<std::string> removed;
            for (const auto &rp : sr.removed)
                removed.insert(rp.image + "/" + rp.point);
            for (size_t k : chosen)
                ok = ok && removed.count(dirty[k].image + "/" + dirty[k].point);
            dev = 0;
            for (int k : {X0, Y0, A1, A2, A3, P1, P2, FX, FY})
                dev = std::max(dev, std::fabs(sr.result.parameters.intrinsics(k) - ref.result.parameters.intrinsics(k)) /
                                        sig(k));
            ok = ok && sr.result.converged && dev <= 3;
        }
        worst = std::max(worst, dev);
        if (ok)
            passed++;
        else
            std::printf("trial %d (%d blunders) FAILED: converged %d, %zu removed, deviation %.2f sigma\n", t, nb,
                        ok ? 1 : int(sr.result.converged), sr.removed.size(), dev);
    }
    std::printf("robust start: %d of %d trials recovered the clean calibration; worst deviation %.3f sigma\n", passed,
                trials, worst);
    assert_int_equal(passed, trials);
    assert_true(worst <= 3);
}

// The initial values themselves: 14 blunders of 100 px leave the start near the truth
// (focal length within 1 %, principal point within 10 px), where the plain closed form on all
// points would be pulled away.
void initial_values_ignore_gross_blunders(void **state)
{
    (void)state;
    std::mt19937_64 rng(5);
    std::vector<Observation> obs = demo_observations(rng);
    for (size_t k = 3; k < obs.size(); k += 21) {
        obs[k].x += 100;
        obs[k].y -= 60;
    }
    Problem p = problem_from_observations(obs, "OBS.csv", 200);
    Parameters init = initial_values(p, {640, 480});
    const double fx = 1300 * (1 - 0.015);
    std::printf("initial fx %.2f (truth %.2f), x0 %.2f, y0 %.2f\n", init.intrinsics(FX), fx, init.intrinsics(X0),
                init.intrinsics(Y0));
    assert_true(std::fabs(init.intrinsics(FX) / fx - 1) < 0.01);
    assert_true(std::fabs(init.intrinsics(X0) - 322.4) < 10);
    assert_true(std::fabs(init.intrinsics(Y0) - 236.8) < 10);
}


// On clean data every point is moderate at the initial values, so the robust pass's first round
// is the data snooping's own first adjustment (adjust/robust.cpp) and the snooping goes on from
// it: the result is bitwise that of adjust_with_data_snooping from the same initial values
// (the robust pass adds nothing, not even an iteration). data_snooping_from refuses a first
// adjustment without statistics for every point.
void clean_data_snoop_from_the_first_round(void **state)
{
    (void)state;
    std::mt19937_64 rng(23);
    const std::vector<Observation> clean = demo_observations(rng);
    Problem p = problem_from_observations(clean, "OBS.csv", 200);
    Options opt;
    opt.fixed.intrinsics(P3) = true;
    validate(p, opt);
    const Parameters init = initial_values(p, {640, 480});
    const SnoopingResult robust = adjust_robustly(p, init, opt);
    const SnoopingResult plain = adjust_with_data_snooping(p, init, opt);
    assert_int_equal(robust.removed.size(), plain.removed.size());
    assert_int_equal(robust.result.iterations, plain.result.iterations);
    assert_true((robust.result.parameters.intrinsics.array() == plain.result.parameters.intrinsics.array()).all());
    assert_int_equal(robust.result.parameters.poses.size(), plain.result.parameters.poses.size());
    for (size_t j = 0; j < plain.result.parameters.poses.size(); j++)
        assert_true((robust.result.parameters.poses[j].array() == plain.result.parameters.poses[j].array()).all());
    assert_true(robust.result.statistics.sigma0 == plain.result.statistics.sigma0);
    assert_true(robust.first.statistics.sigma0 == plain.first.statistics.sigma0);

    Options no_stats = opt;
    no_stats.statistics = false;
    Result bare = zc::adjust::adjust(p, init, no_stats);
    bool refused = false;
    try {
        data_snooping_from(p, bare, opt);
    } catch (const std::invalid_argument &) {
        refused = true;
    }
    assert_true(refused);
}
} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(initial_values_ignore_gross_blunders),
        cmocka_unit_test(clean_data_snoop_from_the_first_round),
        cmocka_unit_test(fifty_blunder_trials_recover_the_clean_calibration),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
