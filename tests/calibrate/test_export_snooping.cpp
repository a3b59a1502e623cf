// Data snooping with a family-wise error rate (adjust/snooping.h): the critical value from
// alpha over all tests, clean Gaussian data losing nothing, gross blunders all found in
// batches, and the options validated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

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

static void critical_value_follows_sidak(void **)
{
    // One test: the two-sided 0.1 % point of the standard normal, 3.2905.
    assert_true(std::fabs(family_wise_critical(0.001, 1) - 3.29053) < 1e-4);
    // n tests: each at 1 - (1 - alpha)^(1/n); for n = 23,040, 4.342e-8 two-sided: 5.476
    // (the normal quantile tabulated by scipy.stats.norm.isf(4.342e-8 / 2) = 5.4763).
    const double c = family_wise_critical(0.001, 23040);
    std::printf("critical value, alpha 0.001 over 23040 tests: %.4f\n", c);
    assert_true(std::fabs(c - 5.4763) < 1e-3);
    // The family-wise rate of n independent tests at that value is alpha.
    const double per_test = std::erfc(c / std::sqrt(2.0));
    assert_true(std::fabs(-std::expm1(23040 * std::log1p(-per_test)) - 0.001) < 1e-8);
    bool threw = false;
    try {
        family_wise_critical(0, 10);
    } catch (const std::invalid_argument &) {
        threw = true;
    }
    assert_true(threw);
}

// Many points, Gaussian noise of the given sigma and nothing else.
static Problem clean_problem(int images, unsigned seed, simulate::Scenario &s)
{
    s = simulate::scenario("case-I", images);
    std::mt19937_64 rng(seed);
    return simulate::observe(s.target, s.camera, s.poses, 0.2, true, rng);
}

static void clean_data_loses_nothing(void **)
{
    simulate::Scenario s;
    Problem p = clean_problem(12, 5, s);
    size_t total = 0;
    for (const auto &im : p.images)
        total += im.points.size();
    assert_true(total > 4000);
    Options opt;
    opt.fixed = s.fixed;
    // Several independent noise draws: with alpha = 0.001 each loses a point with probability
    // 0.001, so all five clean (a per-observation 3.29 would remove ~8 points from each).
    for (unsigned seed = 1; seed <= 5; seed++) {
        Problem q = clean_problem(12, seed, s);
        SnoopingResult sr = adjust_with_data_snooping(q, initial_values(q, {700, 700}), opt);
        std::printf("clean, seed %u: %zu points, %d tests, critical %.3f, removed %zu\n", seed, total, sr.tests,
                    sr.critical, sr.removed.size());
        assert_int_equal(sr.removed.size(), 0);
        assert_true(sr.family_wise && sr.critical > 4.5);
        // For contrast, the old per-observation value does remove good points here.
        if (seed == 1) {
            SnoopingOptions per;
            per.critical = 3.29;
            SnoopingResult old = adjust_with_data_snooping(q, initial_values(q, {700, 700}), opt, per);
            std::printf("clean, per-observation 3.29: removed %zu good points\n", old.removed.size());
        }
    }
}

static void gross_blunders_are_all_found(void **)
{
    simulate::Scenario s;
    Problem clean = clean_problem(12, 9, s);
    Problem dirty = clean;
    std::mt19937_64 rng(77);
    std::set<std::string> blunders;
    // 60 blunders of 3 to 30 px (15 to 150 sigma) in random directions, at most 6 per image.
    std::uniform_real_distribution<double> mag(3, 30), ang(0, 2 * M_PI);
    for (int b = 0; b < 60; b++) {
        const size_t j = size_t(b) % dirty.images.size();
        std::uniform_int_distribution<size_t> pick(0, dirty.images[j].points.size() - 1);
        size_t k = pick(rng);
        while (blunders.count(dirty.images[j].name + "/" + dirty.images[j].points[k].point))
            k = pick(rng);
        const double m = mag(rng), a = ang(rng);
        dirty.images[j].points[k].x += Eigen::Vector2d(m * std::cos(a), m * std::sin(a));
        blunders.insert(dirty.images[j].name + "/" + dirty.images[j].points[k].point);
    }
    Options opt;
    opt.fixed = s.fixed;
    SnoopingResult sr = adjust_with_data_snooping(dirty, initial_values(dirty, {700, 700}), opt);
    size_t found = 0, good = 0;
    for (const auto &rp : sr.removed)
        (blunders.count(rp.image + "/" + rp.point) ? found : good)++;
    std::printf("60 blunders of 3-30 px: %zu found, %zu good points removed, %d rounds, sigma0 %.4f\n", found, good,
                sr.rounds, sr.result.statistics.sigma0);
    assert_int_equal(found, 60);
    assert_int_equal(good, 0);
    // In batches: far fewer adjustments than removals.
    assert_true(sr.rounds < 20);
    assert_true(std::fabs(sr.result.statistics.sigma0 - 1) < 0.05); // weights 1/0.2^2: sigma0 ~ 1
}

static void bad_options_are_refused(void **)
{
    simulate::Scenario s;
    Problem p = clean_problem(2, 1, s);
    Options opt;
    opt.fixed = s.fixed;
    const Parameters init = initial_values(p, {700, 700});
    for (double c : {-1.0, double(NAN), double(INFINITY)}) {
        SnoopingOptions o;
        o.critical = c;
        bool threw = false;
        try {
            adjust_with_data_snooping(p, init, opt, o);
        } catch (const InputError &) {
            threw = true;
        }
        assert_true(threw);
    }
    for (double a : {0.0, 1.0, -0.5, double(NAN)}) {
        SnoopingOptions o;
        o.alpha = a;
        bool threw = false;
        try {
            adjust_with_data_snooping(p, init, opt, o);
        } catch (const InputError &) {
            threw = true;
        }
        assert_true(threw);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(critical_value_follows_sidak),
        cmocka_unit_test(clean_data_loses_nothing),
        cmocka_unit_test(gross_blunders_are_all_found),
        cmocka_unit_test(bad_options_are_refused),
    };
    return cmocka_run_group_tests_name("calibrate/export_snooping", tests, NULL, NULL);
}
