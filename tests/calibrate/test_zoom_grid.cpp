// Calibration over a zoom x focus grid (zoom/zoom_grid.h) against a simulated zoom lens whose
// intrinsics at every motor setting are known: per-setting recovery within the reported
// sigmas, GRID.csv that `table build` reads, a table whose lookups between the calibrated
// settings follow the lens, and the errors for manifests and observations that do not fit.
#include <cmath>
#include <functional>
#include <cstdio>
#include <random>
#include <string>

#include "adjust/parameters.h"
#include "simulate/scenarios.h"
#include "table/builder.h"
#include "table/grid.h"
#include "zoom/zoom_grid.h"
#include "zoomcal/zoomcal.h"

// cmocka last: its macros clash with the C++ standard headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc;
using adjust::Intrinsics;

namespace {

// The simulated lens: fx from 1300 to 11000 px over zoom 0..1000 steps (exponential, as
// zoom lenses roughly are), a few per cent of focus breathing over focus 0..1000, barrel
// distortion that fades towards the tele end, and a principal point that stays put (the
// paper finds it stable within 0.5 px under zooming, section 6.1).
Intrinsics lens_at(double zoom, double focus)
{
    const double z = zoom / 1000, f = focus / 1000;
    Intrinsics k = Intrinsics::Zero();
    k(adjust::FX) = 1300 * std::exp(std::log(11000.0 / 1300.0) * z) * (1 + 0.03 * (f - 0.5));
    k(adjust::FY) = k(adjust::FX) * 1.0004;
    k(adjust::X0) = 350.7;
    k(adjust::Y0) = 348.6;
    k(adjust::A1) = -3e-3 * (1 - 0.8 * z);
    k(adjust::A2) = 1e-4 * (1 - z);
    k(adjust::P1) = 2e-6;
    k(adjust::P2) = -1e-6;
    return k;
}

// Three images of the paper's 3-plane object (simulate "case-I"), the camera's distance
// scaled with fx so the object fills the same part of the image at every zoom.
void observe_setting(double zoom, double focus, int index, std::vector<Observation> &obs,
                     std::string &manifest, std::mt19937_64 &rng)
{
    simulate::Scenario s = simulate::scenario("case-I", 3);
    s.camera.intrinsics = lens_at(zoom, focus);
    const double scale = s.camera.intrinsics(adjust::FX) / 1000.0;
    for (auto &p : s.poses)
        for (int c = 0; c < 3; c++)
            p(c) = s.aim(c) + (p(c) - s.aim(c)) * scale;
    adjust::Problem p = simulate::observe(s.target, s.camera, s.poses, 0.1, false, rng);
    for (size_t i = 0; i < p.images.size(); i++) {
        char file[64];
        std::snprintf(file, sizeof file, "capture_%04d.pgm", index * 10 + int(i));
        char row[160];
        std::snprintf(row, sizeof row, "%s,%g,%g,,32,1765597513.%06d\n", file, zoom, focus, index);
        manifest += row;
        for (const auto &ip : p.images[i].points) {
            Observation o;
            o.image = std::string("frames/") + file; // matched by base name
            o.point = ip.point;
            o.X = ip.X(0);
            o.Y = ip.X(1);
            o.Z = ip.X(2);
            o.x = ip.x(0);
            o.y = ip.x(1);
            o.line = int(obs.size()) + 2;
            obs.push_back(o);
        }
    }
}

const double kZoom[] = {0, 250, 500, 750, 1000};
const double kFocus[] = {0, 500, 1000};

struct Simulated {
    std::vector<Observation> obs;
    std::vector<zoom::Capture> captures;
};

Simulated simulate_grid()
{
    Simulated s;
    std::mt19937_64 rng(2024);
    std::string manifest = "file,zoom,focus,iris,frames,timestamp\n";
    int index = 0;
    for (double z : kZoom)
        for (double f : kFocus)
            observe_setting(z, f, index++, s.obs, manifest, rng);
    s.captures = zoom::parse_manifest(manifest, "captures.csv");
    return s;
}

// As the paper calibrates: p3 fixed, the principal point fixed where zooming found it.
zoom::GridOptions default_options()
{
    zoom::GridOptions opt;
    opt.fixed.intrinsics(adjust::P3) = true;
    opt.size = {700, 700};
    opt.principal_point = Eigen::Vector2d(350.7, 348.6);
    return opt;
}

} // namespace

static void every_setting_is_recovered_within_its_sigmas(void **state)
{
    (void)state;
    Simulated s = simulate_grid();
    zoom::GridResult g = zoom::calibrate_grid(s.obs, "obs.csv", s.captures, "captures.csv", default_options());
    assert_int_equal(g.settings.size(), 15);
    assert_true(g.unobserved.empty());
    double worst_rel = 0;
    for (const auto &r : g.settings) {
        const Intrinsics t = lens_at(r.zoom, r.focus);
        assert_true(r.converged);
        assert_int_equal(r.images.size(), 3);
        // 0.1 px noise: sigma0 within 15 % of it (a few hundred redundant equations).
        assert_true(std::fabs(r.sigma0 - 0.1) < 0.015);
        for (int k : {adjust::FX, adjust::FY, adjust::A1}) {
            // 4.5 sigma: 15 settings x 3 parameters, a false alarm is < 1e-3 likely.
            if (!(std::fabs(r.value(k) - t(k)) < 4.5 * r.sigma(k)))
                std::printf("zoom %g focus %g %s: true %.6g est %.6g sigma %.3g\n", r.zoom, r.focus,
                            adjust::intrinsic_name(k), t(k), r.value(k), r.sigma(k));
            assert_true(std::fabs(r.value(k) - t(k)) < 4.5 * r.sigma(k));
        }
        worst_rel = std::max(worst_rel, std::fabs(r.value(adjust::FX) / t(adjust::FX) - 1));
    }
    std::printf("zoom grid: 15 settings, fx 1300..11000 px, worst relative fx error %.2e\n", worst_rel);
    assert_true(worst_rel < 2e-3);
}

static void grid_csv_builds_a_table_that_follows_the_lens(void **state)
{
    (void)state;
    Simulated s = simulate_grid();
    zoom::GridOptions opt = default_options();
    zoom::GridResult g = zoom::calibrate_grid(s.obs, "obs.csv", s.captures, "captures.csv", opt);
    const std::string csv = zoom::format_grid_csv(g, opt);
    // The image size first (the options' 700 x 700), for table build; then the header.
    assert_true(csv.rfind("# image_size: 700x700\nzoom,focus,fx,fy,x0,y0,a1,a2,a3,p1,p2,sigma_fx,", 0) == 0);
    assert_true(csv.find("p3") == std::string::npos); // fixed at zero: no channel
    const table::GridCsv parsed = table::parse_grid_csv(csv, "GRID.csv");
    assert_int_equal(parsed.image_width, 700);
    assert_int_equal(parsed.image_height, 700);
    table::Grid grid = table::to_grid(parsed);
    table::BuildOptions bo;
    bo.image_width = 700;
    bo.image_height = 700;
    table::BuiltTable t = table::build_table(grid, bo);
    zc_table tab;
    assert_int_equal(zc_table_open(&tab, t.image.data(), t.image.size()), ZC_OK);
    // Between the calibrated settings (zoom steps 250 apart, a factor 1.7 in fx) the bicubic
    // table follows the exponential lens within 1.5 %; at the nodes within the calibration's
    // own error (< 0.2 %).
    double worst_mid = 0, worst_node = 0;
    for (double z = 0; z <= 1000; z += 125)
        for (double f : {0.0, 250.0, 500.0, 1000.0}) {
            zc_intrinsics in;
            int st = zc_table_lookup(&tab, z, f, &in);
            assert_true(st == ZC_OK);
            const double rel = std::fabs(in.fx / lens_at(z, f)(adjust::FX) - 1);
            const bool node = std::fmod(z, 250) == 0 && f != 250;
            (node ? worst_node : worst_mid) = std::max(node ? worst_node : worst_mid, rel);
        }
    std::printf("table from the grid: fx error at nodes %.2e, between them %.2e (relative)\n", worst_node, worst_mid);
    assert_true(worst_node < 2e-3);
    assert_true(worst_mid < 1.5e-2);
    zc_intrinsics clamped;
    assert_int_equal(zc_table_lookup(&tab, 1200, 500, &clamped), ZC_WARN_CLAMPED);
}

static void the_principal_point_is_kept_where_fixed_and_uncertain_at_tele_when_free(void **state)
{
    (void)state;
    Simulated s = simulate_grid();
    zoom::GridOptions opt = default_options();
    zoom::GridResult g = zoom::calibrate_grid(s.obs, "obs.csv", s.captures, "captures.csv", opt);
    for (const auto &r : g.settings) {
        assert_true(r.value(adjust::X0) == 350.7 && r.value(adjust::Y0) == 348.6);
        assert_true(r.sigma(adjust::X0) == 0);
    }
    const std::string csv = zoom::format_grid_csv(g, opt);
    assert_true(csv.find("sigma_x0") == std::string::npos && csv.find(",x0,") != std::string::npos);
    // Why the paper fixes it (section 6.1): free, the principal point of the same object and
    // geometry is determined to a fraction of a pixel at the wide end and only to tens of
    // pixels at the tele end, where it trades against the rotation angles.
    std::vector<Observation> ends;
    for (const auto &o : s.obs) {
        const std::string base = o.image.substr(o.image.find('/') + 1);
        for (const auto &c : s.captures)
            if (c.file == base && c.focus == 500 && (c.zoom == 0 || c.zoom == 1000))
                ends.push_back(o);
    }
    opt.principal_point.reset();
    zoom::GridResult free = zoom::calibrate_grid(ends, "obs.csv", s.captures, "captures.csv", opt);
    assert_int_equal(free.settings.size(), 2);
    const double wide = free.settings[0].sigma(adjust::X0), tele = free.settings[1].sigma(adjust::X0);
    std::printf("free principal point: sigma_x0 %.2f px at fx 1300, %.1f px at fx 11000\n", wide, tele);
    assert_true(wide < 1.0);
    assert_true(tele > 10 * wide);
}

static void expect_input_error(const std::function<void()> &f, const char *needle)
{
    try {
        f();
    } catch (const InputError &e) {
        if (std::string(e.what()).find(needle) == std::string::npos)
            std::printf("message '%s' lacks '%s'\n", e.what(), needle);
        assert_true(std::string(e.what()).find(needle) != std::string::npos);
        return;
    }
    fail_msg("no InputError (expected one mentioning '%s')", needle);
}

static void bad_manifests_and_unknown_images_are_named(void **state)
{
    (void)state;
    const std::string h = "file,zoom,focus,iris,frames,timestamp\n";
    expect_input_error([&] { zoom::parse_manifest("file,zoom\n", "m.csv"); }, "m.csv:1: header");
    expect_input_error([&] { zoom::parse_manifest(h + "a.pgm,10,,,1,1.0\n", "m.csv"); }, "m.csv:2:10: field 'focus'");
    expect_input_error([&] { zoom::parse_manifest(h + "a.pgm,x,1,,1,1.0\n", "m.csv"); }, "m.csv:2:7: field 'zoom'");
    expect_input_error([&] { zoom::parse_manifest(h + "a.pgm,1,1,,1,1.0\na.pgm,2,1,,1,2.0\n", "m.csv"); },
                       "m.csv:3:1: field 'file'");
    expect_input_error([&] { zoom::parse_manifest("", "m.csv"); }, "m.csv: empty manifest");
    // The host tool's one CSV reader (io/csv.h): quotes, a byte-order mark, CRLF and comments
    // are read as RFC 4180 has them; the field rules stay the firmware's (no comma in a name).
    expect_input_error([&] { zoom::parse_manifest(h + "a.pgm,1,1,,1,1.0,7\n", "m.csv"); },
                       "m.csv:2:1: 7 fields, expected 6");
    expect_input_error([&] { zoom::parse_manifest(h + "\"a,b.pgm\",1,1,,1,1.0\n", "m.csv"); }, "m.csv:2:1: field 'file'");
    expect_input_error([&] { zoom::parse_manifest(h + "\"a.pgm,1,1,,1,1.0\n", "m.csv"); }, "m.csv:2:1");
    {
        auto q = zoom::parse_manifest("\xEF\xBB\xBF" + h.substr(0, h.size() - 1) + "\r\n# a comment\r\n\"a.pgm\",1,\"2.5\",,1,1.0\r\n",
                                      "m.csv");
        assert_int_equal(q.size(), 1);
        assert_string_equal(q[0].file.c_str(), "a.pgm");
        assert_true(q[0].focus == 2.5 && q[0].line == 3);
    }
    auto caps = zoom::parse_manifest(h + "a.pgm,1,1,,1,1.0\n", "m.csv");
    Observation o;
    o.image = "b.pgm";
    o.point = "1";
    o.line = 7;
    expect_input_error([&] { zoom::calibrate_grid({o}, "obs.csv", caps, "m.csv", default_options()); },
                       "obs.csv:7: column 'image': 'b.pgm' is not a file of the manifest");
    // Too few points for a setting: the error names the setting.
    o.image = "a.pgm";
    expect_input_error([&] { zoom::calibrate_grid({o}, "obs.csv", caps, "m.csv", default_options()); },
                       "(zoom 1, focus 1)");
}

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_setting_is_recovered_within_its_sigmas),
        cmocka_unit_test(grid_csv_builds_a_table_that_follows_the_lens),
        cmocka_unit_test(the_principal_point_is_kept_where_fixed_and_uncertain_at_tele_when_free),
        cmocka_unit_test(bad_manifests_and_unknown_images_are_named),
    };
    return cmocka_run_group_tests_name("calibrate/zoom_grid", tests, nullptr, nullptr);
}
