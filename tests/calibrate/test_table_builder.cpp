// Table builder core (calibrate/table/): derivative schemes, GRID.csv parsing and its errors,
// node data through lib, per-channel choice by leave-one-out, 1-D grids, sigmas, --emit-c text,
// and the `table` subcommand's exit paths.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "cli/command.h"
#include "io/observations.h"
#include "table/builder.h"
#include "table/emit_c.h"
#include "table/grid.h"
#include "table/interp.h"
#include "table/table_cmd.h"
#include "table/table_image.h"
#include "zoomcal/zoomcal.h"

// cmocka last: its fail() macro would clash with the iostreams of the headers above.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc::table;

// Expects `fn` to throw zc::InputError whose message contains every string in `parts`.
static void expect_input_error(const std::function<void()> &fn, const std::vector<std::string> &parts)
{
    try {
        fn();
    } catch (const zc::InputError &e) {
        const std::string msg = e.what();
        for (const std::string &p : parts)
            if (msg.find(p) == std::string::npos) {
                print_error("message '%s' lacks '%s'\n", msg.c_str(), p.c_str());
                fail();
            }
        return;
    }
    fail_msg("no InputError");
}

// GRID.csv text of f(zoom, focus) on the given axes (one channel).
static std::string grid_text(const std::vector<double> &zs, const std::vector<double> &fs,
                             const std::function<double(double, double)> &f,
                             const std::string &name = "fx")
{
    std::ostringstream o;
    o.precision(17);
    o << "zoom,focus," << name << "\n";
    for (double z : zs)
        for (double fo : fs)
            o << z << "," << fo << "," << f(z, fo) << "\n";
    return o.str();
}

static Grid grid_of(const std::string &text) { return to_grid(parse_grid_csv(text, "GRID.csv")); }

static void every_scheme_is_exact_for_straight_lines(void **state)
{
    (void)state;
    const std::vector<double> x = {1, 4, 8, 12, 16, 19, 22}; // the paper's uneven focus steps
    std::vector<double> y;
    for (double v : x)
        y.push_back(3 - 0.5 * v);
    for (Scheme s : all_schemes()) {
        const std::vector<double> d = node_slopes(s, x, y);
        for (double v : d)
            assert_true(std::fabs(v + 0.5) < 1e-14);
        assert_true(std::fabs(hermite_at(x, y, d, 13.7) - (3 - 0.5 * 13.7)) < 1e-13);
    }
    // Degenerate lengths: one node has slope 0, two the secant.
    assert_true(node_slopes(Scheme::akima, {2}, {5})[0] == 0);
    const std::vector<double> two = node_slopes(Scheme::natural, {0, 2}, {1, 5});
    assert_true(two[0] == 2 && two[1] == 2);
}

static void parabolic_is_exact_for_quadratics_and_natural_matches_a_known_spline(void **state)
{
    (void)state;
    const std::vector<double> x = {0, 1, 3, 4, 7};
    std::vector<double> y;
    for (double v : x)
        y.push_back(2 + v - 0.25 * v * v);
    const std::vector<double> d = node_slopes(Scheme::parabolic, x, y);
    for (size_t i = 0; i < x.size(); i++)
        assert_true(std::fabs(d[i] - (1 - 0.5 * x[i])) < 1e-13);
    // Natural spline through (0,0), (1,1), (2,0): M1 = -3 from 4 M1 = 6 (1 - 2 + 0) / 1,
    // so the slopes are d0 = 1 + 1/2 = 1.5, d1 = 0, d2 = -1.5.
    const std::vector<double> n = node_slopes(Scheme::natural, {0, 1, 2}, {0, 1, 0});
    assert_true(std::fabs(n[0] - 1.5) < 1e-14 && std::fabs(n[1]) < 1e-14 &&
                std::fabs(n[2] + 1.5) < 1e-14);
}

static void pchip_does_not_overshoot_a_step(void **state)
{
    (void)state;
    const std::vector<double> x = {0, 1, 2, 3, 4, 5}, y = {0, 0, 0, 1, 1, 1};
    const std::vector<double> dp = node_slopes(Scheme::pchip, x, y);
    const std::vector<double> dn = node_slopes(Scheme::natural, x, y);
    double lo = 0, hi = 1, lo_n = 0, hi_n = 1;
    for (double t = 0; t <= 5; t += 0.01) {
        lo = std::min(lo, hermite_at(x, y, dp, t));
        hi = std::max(hi, hermite_at(x, y, dp, t));
        lo_n = std::min(lo_n, hermite_at(x, y, dn, t));
        hi_n = std::max(hi_n, hermite_at(x, y, dn, t));
    }
    assert_true(lo >= 0 && hi <= 1);         // monotone data stay within [0, 1]
    assert_true(lo_n < -0.01 && hi_n > 1.01); // while the natural spline rings
    // Akima is local: a spike two cells away does not move the slopes here.
    std::vector<double> y2 = {0, 1, 2, 3, 40, 5};
    assert_true(node_slopes(Scheme::akima, x, y2)[0] == node_slopes(Scheme::akima, x, {0, 1, 2, 3, 4, 5})[0]);
}

static void damped_blends_the_chord_with_the_monotone_slope(void **state)
{
    (void)state;
    // x = 0, 1, 3, 4; y = 0, 2, 3, 1. Node 1: secants 2 and 0.5, chord 3/3 = 1; Fritsch-Butland
    // weights w1 = 2*2 + 1 = 5, w2 = 2 + 2*1 = 4: (5 + 4) / (5/2 + 4/0.5) = 9 / 10.5. Node 2:
    // secants 0.5 and -2 differ in sign, so the monotone part is 0; chord (1 - 2) / 3.
    // Ends: the end cells' secants, 2 and -2.
    const std::vector<double> d = node_slopes(Scheme::damped, {0, 1, 3, 4}, {0, 2, 3, 1});
    const double w = kDampedChord;
    assert_true(std::fabs(d[0] - 2) < 1e-15 && std::fabs(d[3] + 2) < 1e-15);
    assert_true(std::fabs(d[1] - (w * 1 + (1 - w) * 9 / 10.5)) < 1e-14);
    assert_true(std::fabs(d[2] - w * (-1.0 / 3)) < 1e-14);
    Scheme parsed;
    assert_true(parse_scheme("damped", &parsed) && parsed == Scheme::damped);
}

static void bilinear_grid_is_reproduced_through_lib(void **state)
{
    (void)state;
    const std::vector<double> zs = {0, 100, 250, 400, 1000}, fs = {1, 4, 8, 12, 16, 19, 22};
    auto f = [](double z, double fo) { return 7 - 0.003 * z + 0.4 * fo + 0.0002 * z * fo; };
    BuildOptions opt;
    opt.space = Space::value;
    for (Scheme s : all_schemes()) {
        opt.scheme = s;
        const BuiltTable t = build_table(grid_of(grid_text(zs, fs, f, "k")), opt);
        const TableImage img(t.image);
        // Every scheme gives exact slopes for lines, so d2g/dzdf is exact too and the bicubic
        // patch reproduces the bilinear function: only rounding (values ~ 10) remains.
        for (double z = 0; z <= 1000; z += 37)
            for (double fo = 1; fo <= 22; fo += 1.3) {
                zc_real v;
                assert_int_equal(zc_table_eval(&img.table(), 0, z, fo, &v), ZC_OK);
                assert_true(std::fabs(double(v) - f(z, fo)) < 1e-12);
            }
    }
}

static void biquadratic_grid_is_reproduced_by_the_parabolic_scheme(void **state)
{
    (void)state;
    // parabolic slopes are exact for quadratics on uneven nodes, so all four node words of a
    // biquadratic are exact and the bicubic patch reproduces it everywhere (the promise the
    // natural spline, with its end conditions, does not make).
    const std::vector<double> zs = {1, 4, 8, 12, 16, 20, 24, 28, 32}, fs = {1, 4, 8, 12, 16, 19, 22};
    auto f = [](double z, double fo) {
        return (1000 + 20 * z + 0.9 * z * z) * (1 - 0.004 * fo + 0.00005 * fo * fo);
    };
    BuildOptions opt;
    opt.space = Space::value;
    opt.scheme = Scheme::parabolic;
    const TableImage img(build_table(grid_of(grid_text(zs, fs, f)), opt).image);
    double worst = 0, worst_natural = 0;
    opt.scheme = Scheme::natural;
    const TableImage nat(build_table(grid_of(grid_text(zs, fs, f)), opt).image);
    for (double z = 1; z <= 32; z += 0.7)
        for (double fo = 1; fo <= 22; fo += 0.45) {
            zc_real v, w;
            assert_int_equal(zc_table_eval(&img.table(), 0, z, fo, &v), ZC_OK);
            assert_int_equal(zc_table_eval(&nat.table(), 0, z, fo, &w), ZC_OK);
            worst = std::max(worst, std::fabs(double(v) - f(z, fo)) / f(z, fo));
            worst_natural = std::max(worst_natural, std::fabs(double(w) - f(z, fo)) / f(z, fo));
        }
    assert_true(worst < 1e-13);          // rounding only (values ~ 1e3)
    assert_true(worst_natural > 1e-6);   // and the test can tell a scheme that is not exact
}

static void a_clearly_better_scheme_wins_over_the_simplest(void **state)
{
    (void)state;
    // A ramp between two plateaus along zoom (a lens group running into its stops), on uneven
    // nodes: the parabola rounds the kinks off into its neighbours, Akima keeps them local.
    // Akima's leave-one-out error is more than one standard error below parabolic's, so the
    // rule must take it rather than fall back to the simplest scheme.
    std::vector<double> zs;
    for (int i = 0; i < 12; i++)
        zs.push_back(i + 0.3 * (i % 3));
    auto f = [](double z, double fo) {
        return (z < 3 ? 1.0 : z < 7 ? 1 + (z - 3) * 0.5 : 3.0) + 0.01 * fo;
    };
    BuildOptions opt;
    opt.space = Space::value;
    const ChannelChoice c = choose(grid_of(grid_text(zs, {0, 1, 2}, f, "k")), 0, opt);
    double parabolic_mse = 0;
    for (const auto &[s, st] : c.zoom.candidates)
        if (s == Scheme::parabolic)
            parabolic_mse = st.mse;
    assert_int_equal(int(c.zoom.scheme), int(Scheme::akima));
    assert_true(c.zoom.loo.mse + c.zoom.loo.mse_se < parabolic_mse);
    // Along focus the channel is a straight line: every scheme is exact, the simplest is kept.
    assert_int_equal(int(c.focus.scheme), int(Scheme::parabolic));
}

static void builder_prefers_log_space_for_exponential_growth(void **state)
{
    (void)state;
    // fx growing geometrically with zoom (as a zoom lens does): ln(fx) is linear in zoom, so
    // the log space reads removed rows back exactly and must win; errors there ~ rounding.
    const std::vector<double> zs = {0, 1, 2, 3, 4, 5, 6}, fs = {0, 1, 2};
    auto f = [](double z, double fo) { return 1000 * std::exp(0.35 * z) * (1 + 0.01 * fo); };
    const Grid g = grid_of(grid_text(zs, fs, f));
    const ChannelChoice c = choose(g, 0, BuildOptions{});
    assert_int_equal(int(c.space), int(Space::log));
    assert_true(c.zoom.loo.max < 1e-12);
    assert_int_equal(c.zoom.loo.n, 5 * 3);
    assert_int_equal(c.focus.loo.n, 1 * 7);
    assert_int_equal(c.space_scores.size(), 2);
    assert_true(c.space_scores[0].second > 1e-4); // the value space does measurably worse
    // A channel with a zero cannot be log: only the value space is tried, and forcing log
    // is an error naming the row and column.
    const std::string text = "zoom,focus,a1\n0,0,0.5\n0,1,0\n1,0,0.25\n1,1,0.125\n";
    assert_int_equal(choose(grid_of(text), 0, BuildOptions{}).space_scores.size(), 1);
    BuildOptions log_only;
    log_only.space = Space::log;
    expect_input_error([&] { choose(grid_of(text), 0, log_only); },
                       {"GRID.csv:3: column 3 (a1)", "not > 0", "log"});
}

static void grid_errors_name_the_file_row_and_column(void **state)
{
    (void)state;
    auto parse = [](const std::string &t) { return [t] { grid_of(t); }; };
    expect_input_error(parse("zoom,fokus,fx\n1,1,1\n"), {"GRID.csv:1: column 2", "'focus'"});
    expect_input_error(parse("zoom,focus\n1,1\n"), {"GRID.csv:1", "no channel"});
    expect_input_error(parse("zoom,focus,f-x\n1,1,1\n"), {"GRID.csv:1: column 3 (f-x)"});
    expect_input_error(parse("zoom,focus,fx,fx\n1,1,1,1\n"), {"column 4 (fx)", "duplicate"});
    expect_input_error(parse("zoom,focus,zoom\n1,1,1\n"), {"column 3 (zoom)", "duplicate"});
    expect_input_error(parse("zoom,focus,fx,sigma_fy\n1,1,1,1\n"), {"column 4 (sigma_fy)", "no channel 'fy'"});
    expect_input_error(parse("zoom,focus,a_very_long_name\n1,1,1\n"), {"column 3 (a_very_long_name)", "15"});
    expect_input_error(parse("zoom,focus,fx\n1,1,1\n\n# note\n2,1,abc\n"),
                       {"GRID.csv:5: column 3 (fx)", "'abc'", "is not a number"});
    expect_input_error(parse("zoom,focus,fx\n1,1,\n"), {"GRID.csv:2: column 3 (fx)", "empty"});
    expect_input_error(parse("zoom,focus,fx\n1,nan,1\n"), {"GRID.csv:2: column 2 (focus)"});
    expect_input_error(parse("zoom,focus,fx\n1,1,1,1\n"), {"GRID.csv:2", "4 fields", "3"});
    expect_input_error(parse("zoom,focus,fx,sigma_fx\n1,1,1,-2\n"), {"GRID.csv:2: column 4 (sigma_fx)", "negative"});
    expect_input_error(parse("zoom,focus,fx\n1,1,1\n2,1,2\n1,1,3\n"),
                       {"GRID.csv:4: columns 1-2", "duplicate setting zoom 1, focus 1", "line 2"});
    expect_input_error(parse("zoom,focus,fx\n1,1,1\n1,2,1\n2,1,2\n"),
                       {"missing node zoom 2, focus 2", "not a rectilinear grid"});
    // Slightly jittered settings are not a grid either: reported as the node they leave out.
    expect_input_error(parse("zoom,focus,fx\n1,1,1\n1,2,1\n2,1,2\n2.001,2,2\n"),
                       {"missing node zoom 2, focus 2"});
    expect_input_error(parse("# only a comment\n"), {"GRID.csv", "no header"});
    expect_input_error(parse("zoom,focus,fx\n"), {"GRID.csv", "no data rows"});
}

static void one_dimensional_grid_and_sigmas_are_built(void **state)
{
    (void)state;
    // One focus column with sigmas: a 1-D table over zoom; rows in any order.
    const std::string text = "zoom,focus,fx,sigma_fx,x0\n"
                             "30,5,3000,3.0,320\n0,5,1000,1.0,321\n10,5,1500,1.5,322\n20,5,2100,2.1,323\n";
    const Grid g = grid_of(text);
    assert_int_equal(g.nz(), 4);
    assert_int_equal(g.nf(), 1);
    const BuiltTable t = build_table(g, BuildOptions{});
    const TableImage img(t.image);
    zc_real v, s;
    assert_int_equal(zc_table_eval(&img.table(), 0, 20, 5, &v), ZC_OK);
    assert_true(std::fabs(double(v) - 2100) < 1e-9);       // node reproduced
    assert_int_equal(zc_table_sigma(&img.table(), 0, 25, 5, &s), ZC_OK);
    assert_true(std::fabs(double(s) - 2.55) < 1e-12);      // bilinear in the node sigmas
    assert_int_equal(zc_table_sigma(&img.table(), 1, 25, 5, &s), ZC_ERR_NOSIGMA);
    assert_int_equal(zc_table_eval(&img.table(), 0, 25, 6, &v), ZC_WARN_CLAMPED);
    assert_int_equal(t.channels[0].choice.focus.loo.n, 0); // no interior focus node
    assert_true(t.provenance.find("n/a (fewer than 3 nodes)") != std::string::npos);
    // A single row is a constant table.
    const BuiltTable one = build_table(grid_of("zoom,focus,fx\n3,4,1234.5\n"), BuildOptions{});
    const TableImage img1(one.image);
    assert_int_equal(zc_table_eval(&img1.table(), 0, 3, 4, &v), ZC_OK);
    assert_true(double(v) == 1234.5 || std::fabs(double(v) - 1234.5) < 1e-9);
}

static void emitted_c_declares_an_aligned_array_and_its_size(void **state)
{
    (void)state;
    const std::vector<uint8_t> bytes = {1, 2, 3, 250};
    const EmittedC c = emit_c(bytes, "zc_table_demo", "demo.h", "line one\nsays */ here\n");
    assert_true(c.source.find("const unsigned char zc_table_demo[4]") != std::string::npos);
    assert_true(c.source.find("0x01, 0x02, 0x03, 0xfa,") != std::string::npos);
    assert_true(c.source.find("__attribute__((aligned(8)))") != std::string::npos);
    assert_true(c.source.find("const size_t zc_table_demo_size = sizeof zc_table_demo;") != std::string::npos);
    assert_true(c.source.find("#include \"demo.h\"") != std::string::npos);
    assert_true(c.source.find("says * / here") != std::string::npos); // comment kept closed
    assert_true(c.header.find("extern const unsigned char zc_table_demo[4];") != std::string::npos);
    assert_true(c.header.find("extern \"C\"") != std::string::npos);
    assert_string_equal(default_symbol("tables/kth-table10.c").c_str(), "zc_table_kth_table10");
    assert_string_equal(header_path_for("out/x.y/t.c").c_str(), "out/x.y/t.h");
    bool threw = false;
    try {
        emit_c(bytes, "9bad", "x.h", "");
    } catch (const std::invalid_argument &) {
        threw = true;
    }
    assert_true(threw);
}

// Runs `zoomcal table ARGS...` in process; returns its status, or 10 + 1/2 for
// InputError/UsageError (as main maps them to 1/2).
static int run(std::vector<std::string> args)
{
    args.insert(args.begin(), "table");
    std::vector<char *> argv;
    for (std::string &a : args)
        argv.push_back(&a[0]);
    try {
        return run_table_command(int(argv.size()), argv.data());
    } catch (const zc::InputError &) {
        return 11;
    } catch (const zc::UsageError &) {
        return 12;
    }
}

static void table_command_builds_files_and_refuses_bad_input(void **state)
{
    (void)state;
    char dir[] = "/tmp/zc_table_test_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string d = dir, grid = d + "/g.csv", zct = d + "/t.zct", c = d + "/t.c";
    std::ofstream(grid) << grid_text({1, 2, 3}, {1, 2}, [](double z, double f) { return 100 * z + f; });
    assert_int_equal(run({"build", "--quiet", "--grid", grid, "-o", zct, "--emit-c", c, "--r0", "150",
                          "--image-size", "640x480"}),
                     0);
    const TableImage img = TableImage::read(zct);
    assert_true(img->r0 == 150 && img->image_width == 640 && img->image_height == 480);
    zc_intrinsics in;
    assert_int_equal(zc_table_lookup(&img.table(), 2, 1, &in), ZC_OK);
    assert_true(std::fabs(double(in.fx) - 201) < 1e-9 && in.fy == in.fx && in.x0 == 319.5);
    const std::string src = zc::read_text_file(c), hdr = zc::read_text_file(d + "/t.h");
    assert_true(src.find("zc_table_t[" + std::to_string(img->size) + "]") != std::string::npos);
    assert_true(hdr.find("zc_table_t_size") != std::string::npos);
    assert_int_equal(run({"lookup", zct, "--zoom", "2", "--focus", "1"}), 0);
    assert_int_equal(run({"info", zct}), 0);
    assert_int_equal(run({"check", zct, "--grid", grid}), 0);
    // Usage errors (exit 2) and input errors (exit 1).
    assert_int_equal(run({"build", "--grid", grid}), 12);                     // no -o
    assert_int_equal(run({"build", "--grid", grid, "-o", zct, "--method", "cubic"}), 12);
    assert_int_equal(run({"frobnicate"}), 12);
    assert_int_equal(run({"lookup", zct, "--zoom", "x", "--focus", "1"}), 12);
    assert_int_equal(run({"build", "--grid", d + "/missing.csv", "-o", zct}), 11);
    std::ofstream(d + "/bad.zct") << "ZCTABLE but not really a table";
    assert_int_equal(run({"info", d + "/bad.zct"}), 11);
    std::ofstream(d + "/other.csv") << "zoom,focus,fy\n1,1,5\n";
    assert_int_equal(run({"check", zct, "--grid", d + "/other.csv"}), 11);    // no channel fy
    for (const char *f : {"g.csv", "t.zct", "t.c", "t.h", "bad.zct", "other.csv"})
        std::remove((d + "/" + f).c_str());
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_scheme_is_exact_for_straight_lines),
        cmocka_unit_test(parabolic_is_exact_for_quadratics_and_natural_matches_a_known_spline),
        cmocka_unit_test(pchip_does_not_overshoot_a_step),
        cmocka_unit_test(damped_blends_the_chord_with_the_monotone_slope),
        cmocka_unit_test(bilinear_grid_is_reproduced_through_lib),
        cmocka_unit_test(biquadratic_grid_is_reproduced_by_the_parabolic_scheme),
        cmocka_unit_test(a_clearly_better_scheme_wins_over_the_simplest),
        cmocka_unit_test(builder_prefers_log_space_for_exponential_growth),
        cmocka_unit_test(grid_errors_name_the_file_row_and_column),
        cmocka_unit_test(one_dimensional_grid_and_sigmas_are_built),
        cmocka_unit_test(emitted_c_declares_an_aligned_array_and_its_size),
        cmocka_unit_test(table_command_builds_files_and_refuses_bad_input),
    };
    return cmocka_run_group_tests_name("calibrate/table_builder", tests, NULL, NULL);
}
