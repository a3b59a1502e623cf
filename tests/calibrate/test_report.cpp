// The report's parts: tick choice, the readers of its inputs (tolerant of missing optional
// keys, precise about wrong ones), the figures chosen for what is given (a result without
// distortion, a grid with one focus, missing optional files), gnuplot's failures as errors,
// and inline SVGs whose ids do not collide.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "cli/command.h"
#include "io/output_file.h"
#include "report/figures.h"
#include "report/gnuplot.h"
#include "report/html.h"
#include "report/inputs.h"
#include "report/ticks.h"
#include "table/builder.h"

#include "cm.h"

using namespace zc;
using namespace zc::report;

namespace {

std::string tmp(const std::string &name) { return "/tmp/zc_test_report_" + std::to_string(::getpid()) + "_" + name; }

void write(const std::string &path, const std::string &text) { io::write_file_atomic(path, text); }

bool contains(const std::string &s, const std::string &what) { return s.find(what) != std::string::npos; }

template <class F> std::string error_of(F f)
{
    try {
        f();
    } catch (const std::exception &e) {
        return e.what();
    }
    return "";
}

// A step is nice when it is 1, 2 or 5 times a power of ten.
bool nice_step(double step)
{
    const double m = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    return std::fabs(m - 1) < 1e-9 || std::fabs(m - 2) < 1e-9 || std::fabs(m - 5) < 1e-9;
}

void check_ticks(double lo, double hi, int max_ticks)
{
    const Ticks t = nice_ticks(lo, hi, max_ticks);
    assert_true(nice_step(t.step));
    if (!(t.lo <= std::min(lo, hi) + 1e-6 * t.step && t.hi >= std::max(lo, hi) - 1e-6 * t.step))
        fail_msg("ticks for [%.17g, %.17g] in %d: %.17g..%.17g step %g", lo, hi, max_ticks, t.lo, t.hi, t.step);
    assert_true(t.values.size() >= 2);
    assert_true(t.values.size() <= size_t(std::max(max_ticks, 2)) + 1);
    for (double v : t.values)
        assert_true(std::fabs(v / t.step - std::round(v / t.step)) < 1e-6 + 1e-13 * std::fabs(v / t.step)); // on the multiples
    // Not wastefully coarse: the data fill at least a third of the axis.
    // (With 4 or more intervals; with 1 or 2 a range straddling a coarse tick must take two steps.)
    const double span = std::max(lo, hi) - std::min(lo, hi);
    if (max_ticks >= 4 && span > 1e-9 * std::max(std::fabs(lo), std::fabs(hi)))
        if (span < (t.hi - t.lo) / 3)
            fail_msg("ticks for [%g, %g] in %d: %g..%g step %g", lo, hi, max_ticks, t.lo, t.hi, t.step);
}

} // namespace

static void ticks_are_nice_and_cover_the_data(void **state)
{
    (void)state;
    // The old plots' ticks (issue: 0.419, 0.838, "2.8, 4.6 images").
    Ticks t = nice_ticks(0, 0.838, 5);
    assert_true(std::fabs(t.step - 0.2) < 1e-12);
    assert_true(std::fabs(t.hi - 1.0) < 1e-12);
    assert_int_equal(t.decimals, 1);
    assert_string_equal(tick_label(t.values[2], t.decimals).c_str(), "0.4");
    t = nice_ticks(1, 10, 6);
    assert_true(std::fabs(t.step - 2) < 1e-12);
    assert_int_equal(t.decimals, 0);
    assert_true(t.lo == 0 && t.hi == 10);
    t = nice_ticks(1300, 11000, 6);
    assert_true(std::fabs(t.step - 2000) < 1e-9);
    assert_true(t.lo == 0 && t.hi == 12000);
    t = nice_ticks(-0.0031, 0.0042, 6);
    assert_true(std::fabs(t.step - 0.002) < 1e-15);
    assert_int_equal(t.decimals, 3);
    assert_string_equal(tick_label(t.values[2], t.decimals).c_str(), "0.000"); // never "-0.000"
    assert_string_equal(tick_label(-1e-17, 2).c_str(), "0.00");
    // Equal bounds are widened, reversed bounds accepted.
    t = nice_ticks(5, 5, 4);
    assert_true(t.lo <= 4.95 && t.hi >= 5.05 && t.hi - t.lo <= 0.2);
    t = nice_ticks(0, 0, 4);
    assert_true(t.lo <= -1 && t.hi >= 1);
    for (double lo : {-7.3, 0.0, 0.01, 3.0, 1e-6, -2e5})
        for (double span : {1e-5, 0.37, 1.0, 9.99, 123.0, 4e6})
            for (int m : {1, 2, 4, 6, 10})
                check_ticks(lo, lo + span, m);
    assert_true(contains(error_of([] { nice_ticks(0, NAN); }), "not finite"));
    assert_true(contains(error_of([] { nice_ticks(0, 1, 0); }), "tick"));
    assert_true(nice_below(0.0734) == 0.05 && nice_below(7.2) == 5 && nice_below(1.99) == 1 && nice_below(200) == 200);
}

static const char *const kMinimalResult = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                          "intrinsics:\n  x0: 320.5\n  y0: 240.25\n  fx: 1000.\n  fy: 1000.4\n";

static void a_result_without_optional_keys_reads_and_reports_what_is_missing(void **state)
{
    (void)state;
    const std::string p = tmp("min.yaml");
    write(p, kMinimalResult);
    const Result r = read_result(p);
    assert_int_equal(r.width, 640);
    assert_true(r.value("fx") == 1000 && r.value("a1") == 0 && r.r0 == 200);
    assert_true(std::isnan(r.sigma0) && r.redundancy == -1 && !r.has_residuals && r.correlation.size() == 0);
    std::vector<std::string> notes;
    const auto figs = setting_figures(r, nullptr, &notes);
    // Nothing to draw but every absence named: residuals, rms, distortion, correlation, sigma, poses.
    assert_int_equal(figs.size(), 0);
    std::string all;
    for (const auto &n : notes)
        all += n + "\n";
    for (const char *what : {"no residuals", "rms", "no distortion", "correlation", "sigma", "poses"})
        assert_true(contains(all, what));
    std::remove(p.c_str());
}

static void a_bad_result_is_named_by_file_and_key(void **state)
{
    (void)state;
    const std::string p = tmp("bad.yaml");
    write(p, "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\nintrinsics:\n  x0: 1\n  y0: 2\n  fx: 1000\n");
    std::string e = error_of([&] { read_result(p); });
    assert_true(contains(e, p) && contains(e, "intrinsics.fy") && contains(e, "missing"));
    write(p, std::string(kMinimalResult) + "sigma0: abc\n");
    e = error_of([&] { read_result(p); });
    assert_true(contains(e, "'sigma0' must be a number"));
    write(p, "%YAML:1.0\n---\nintrinsics:\n  x0: 1\n  y0: 2\n  fx: 1000\n  fy: 1000\n");
    e = error_of([&] { read_result(p); });
    assert_true(contains(e, "image_width"));
    write(p, std::string(kMinimalResult) + "parameters: [fx, fy]\ncorrelation: !!opencv-matrix\n  rows: 2\n  cols: 2\n"
                                           "  dt: d\n  data: [1., 1.7, 1.7, 1.]\n");
    e = error_of([&] { read_result(p); });
    assert_true(contains(e, "correlation") && contains(e, "[-1, 1]"));
    e = error_of([&] { read_result(tmp("absent.yaml")); });
    assert_true(contains(e, "absent.yaml"));
    write(p, "%YAML:1.0\n---\nx0: [1, 2]\ny0: 3\n");
    e = error_of([&] { read_principal_point(p); });
    if (!contains(e, "'x0' must be a number"))
        fail_msg("%s", e.c_str());
    std::remove(p.c_str());
}

static void a_result_without_distortion_has_no_distortion_figures(void **state)
{
    (void)state;
    const std::string p = tmp("nodist.yaml");
    write(p, std::string(kMinimalResult) +
                 "intrinsics_sigma:\n  x0: 0.1\n  y0: 0.1\n  fx: 0.5\n  fy: 0.5\n  a1: 0\n"
                 "fixed: [a1, a2, a3, p1, p2, p3]\nsigma0: 0.2\nrms: 0.19\nredundancy: 10\n"
                 "parameters: [x0, y0, fx, fy, \"Tx[a]\"]\ncorrelation: !!opencv-matrix\n  rows: 5\n  cols: 5\n  dt: d\n"
                 "  data: [1, 0.1, 0, 0, 0, 0.1, 1, 0, 0, 0, 0, 0, 1, 0.9, 0, 0, 0, 0.9, 1, 0, 0, 0, 0, 0, 1]\n"
                 "images:\n  - { name: a, Tx: 0, Ty: 0, Tz: 1000, alpha: 0, beta: 0, gamma: 0, rms: 0.2, points: 2 }\n"
                 "residuals:\n  - { image: a, point: p1, vx: 0.1, vy: -0.2, redundancy_x: 0.8, redundancy_y: 0.8 }\n"
                 "  - { image: a, point: p2, vx: -0.1, vy: 0.25, redundancy_x: 0.8, redundancy_y: 0.8 }\n"
                 "removed_blunders: []\n");
    const Result r = read_result(p);
    assert_int_equal(r.residuals.size(), 2);
    assert_true(r.is_fixed("a1"));
    std::vector<std::string> notes;
    const auto figs = setting_figures(r, nullptr, &notes);
    std::vector<std::string> keys;
    for (const auto &f : figs)
        keys.push_back(f.key);
    const std::vector<std::string> expected = {"rms-per-image", "residual-distribution", "correlation", "sigma", "poses"};
    assert_true(keys == expected);
    std::string all;
    for (const auto &n : notes)
        all += n;
    assert_true(contains(all, "no distortion") && contains(all, "no observations"));
    if (!gnuplot_available()) {
        std::printf("SKIP rendering: gnuplot is not installed\n");
        std::remove(p.c_str());
        return;
    }
    ReportInputs in;
    in.result = r;
    in.date = "2026-01-01 00:00:00 UTC";
    const Report rep = build_report(in);
    assert_int_equal(rep.figures, 5);
    assert_true(contains(rep.html, "Not shown") && contains(rep.html, "no distortion"));
    assert_true(contains(rep.html, "640 x 480 px") && contains(rep.html, "2026-01-01"));
    // One <svg> per figure, the figures' ids prefixed apart.
    size_t svgs = 0;
    for (size_t at = rep.html.find("<svg"); at != std::string::npos; at = rep.html.find("<svg", at + 1))
        svgs++;
    assert_int_equal(svgs, 5);
    assert_false(contains(rep.html, "id='gp"));
    assert_true(contains(rep.html, "id='f1_gp") && contains(rep.html, "#f5_gp"));
    assert_false(contains(rep.html, "<?xml"));
    std::remove(p.c_str());
}

static void a_grid_with_one_focus_plots_curves(void **state)
{
    (void)state;
    const std::string gp = tmp("grid1.csv"), tp = tmp("grid1.zct");
    write(gp, "zoom,focus,fx,fy,a1,sigma_fx\n0,500,1300,1300.5,-0.002,0.1\n400,500,2900,2901,-0.0015,0.3\n"
              "700,500,5600,5602,-0.001,0.8\n1000,500,11000,11004,-0.0004,6\n");
    const table::Grid g = read_grid(gp);
    assert_int_equal(g.nf(), 1);
    table::BuildOptions opt;
    opt.image_width = 640;
    opt.image_height = 480;
    const table::BuiltTable built = table::build_table(g, opt);
    write(tp, std::string(built.image.begin(), built.image.end()));
    const TableInput t = read_table(tp);
    assert_int_equal(t.focus.size(), 1);
    assert_true(t.width == 640);
    assert_true(std::fabs(table_value(t, 0, 400, 500) - 1300 * 0 - 2900) < 1e-6 * 2900);
    ZoomInputs zi;
    zi.grid = &g;
    zi.table = &t;
    std::vector<std::string> notes;
    const auto figs = zoom_figures(zi, &notes);
    assert_int_equal(figs.size(), 3);
    assert_string_equal(figs[0].key.c_str(), "intrinsics-vs-zoom");
    assert_string_equal(figs[1].key.c_str(), "distortion-vs-zoom");
    assert_string_equal(figs[2].key.c_str(), "table-surfaces");
    assert_true(contains(figs[2].body, "along the calibrated axis")); // curves, not a surface
    assert_true(contains(figs[0].body, "yerrorbars"));                 // sigma_fx drawn
    assert_true(notes.size() == 1 && contains(notes[0], "zoom sequence"));
    if (gnuplot_available())
        for (const auto &f : figs)
            assert_true(contains(render(f.body, f.width, f.height, Format::svg), "<svg"));
    std::remove(gp.c_str());
    std::remove(tp.c_str());
}

static void missing_or_bad_input_files_are_named(void **state)
{
    (void)state;
    std::string e = error_of([] { read_grid("/nonexistent/grid.csv"); });
    assert_true(contains(e, "/nonexistent/grid.csv"));
    const std::string tp = tmp("bad.zct");
    write(tp, "not a table");
    e = error_of([&] { read_table(tp); });
    assert_true(contains(e, tp) && contains(e, "not a valid zoomcal table"));
    std::remove(tp.c_str());
    e = error_of([] { build_report(ReportInputs{}); });
    assert_true(contains(e, "nothing to report"));
}

static void gnuplot_failures_and_absence_are_clear_errors(void **state)
{
    (void)state;
    if (!gnuplot_available()) {
        std::printf("SKIP: gnuplot is not installed\n");
        return;
    }
    std::string e = error_of([] { render("plot $nosuchblock using 1:2 with lines", 300, 200, Format::svg); });
    assert_true(contains(e, "gnuplot failed"));
    e = error_of([] { render("plot x", 10, 200, Format::svg); });
    assert_true(contains(e, "out of range"));
    const std::string png = render(line_plot("t", "x (px)", "y (px)", {{"a", {1, 2, 3}, {1, 4, 9}, {}}}), 300, 200,
                                   Format::png);
    assert_true(png.size() > 8 && png.compare(1, 3, "PNG") == 0);
    // Without gnuplot on PATH the report says what to install.
    const char *old = std::getenv("PATH");
    const std::string saved = old ? old : "";
    ::setenv("PATH", "/nonexistent-zoomcal-path", 1);
    e = error_of([] { require_gnuplot("zoomcal report"); });
    ::setenv("PATH", saved.c_str(), 1);
    assert_true(contains(e, "zoomcal report") && contains(e, "gnuplot-nox"));
    // Labels are plain text: quotes and underscores survive.
    assert_string_equal(quote("it's a_1").c_str(), "'it''s a_1'");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ticks_are_nice_and_cover_the_data),
        cmocka_unit_test(a_result_without_optional_keys_reads_and_reports_what_is_missing),
        cmocka_unit_test(a_bad_result_is_named_by_file_and_key),
        cmocka_unit_test(a_result_without_distortion_has_no_distortion_figures),
        cmocka_unit_test(a_grid_with_one_focus_plots_curves),
        cmocka_unit_test(missing_or_bad_input_files_are_named),
        cmocka_unit_test(gnuplot_failures_and_absence_are_clear_errors),
    };
    return cmocka_run_group_tests_name("calibrate/report", tests, NULL, NULL);
}
