// Interpolation that follows lenses (issue 12): abscissas along a zoom axis of focal lengths
// (1/f, ln f) on a refined stored axis, inserted nodes that leave lookups unchanged, and the
// interpolation-error estimate recorded in the table (zc_table_interp_error, `table lookup`).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "cli/command.h"
#include "io/observations.h"
#include "table/builder.h"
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

// Focal lengths bunched at the wide end, as real zoom calibrations are.
static const std::vector<double> kFocal = {18, 24, 35, 50, 70, 105, 135, 200};

static Grid focal_grid(double (*f)(double), const char *name = "k1")
{
    std::ostringstream o;
    o.precision(17);
    o << "zoom,focus," << name << "\n";
    for (double z : kFocal)
        o << z << ",0," << f(z) << "\n";
    return to_grid(parse_grid_csv(o.str(), "focal.csv"));
}

static double inverse_law(double f) { return 0.02 - 1.5 / f; }

static void a_term_linear_in_inverse_focal_length_is_followed(void **state)
{
    (void)state;
    const Grid g = focal_grid(inverse_law);
    BuildOptions opt;
    opt.zoom_is_focal = true;
    const BuiltTable t = build_table(g, opt);
    // Every scheme is exact for a straight line in u = -1/f, so leave-one-out picks 1/zoom.
    assert_true(t.channels[0].choice.abscissa == Abscissa::inverse);
    assert_true(t.zoom.size() > 2 * kFocal.size()); // refined: ratio <= 1.1
    for (size_t k = 1; k < t.zoom.size(); k++)
        assert_true(t.zoom[k] / t.zoom[k - 1] <= kRefineRatio * (1 + 1e-12));
    const TableImage img(t.image);
    // lib's Hermite cubic in zoom on sub-cells of ratio <= 1.1, with exact values and slopes
    // of a + b/f: the error bound (h/f)^4 / 16 |b/f| (the fourth derivative 24 b / f^5 times
    // h^4 / 384) is 6e-6 |b/f| <= 6e-6 * 1.5 / 18 = 5e-7; 1e-6 allows for rounding.
    double worst = 0;
    for (double z = 18; z <= 200; z += 0.37) {
        zc_real v;
        assert_int_equal(zc_table_eval(&img.table(), 0, zc_real(z), 0, &v), ZC_OK);
        worst = std::max(worst, std::fabs(double(v) - inverse_law(z)));
    }
    print_message("1/f term: largest lookup error %.3g (term range %.3g)\n", worst,
                  inverse_law(200) - inverse_law(18));
    assert_true(worst < 1e-6);
    // Over the motor axis (no --zoom-axis focal) the same term is worse by far: the check
    // above is not trivially met.
    const TableImage motor(build_table(g, BuildOptions{}).image);
    double worst_motor = 0;
    for (double z = 18; z <= 200; z += 0.37) {
        zc_real v;
        assert_int_equal(zc_table_eval(&motor.table(), 0, zc_real(z), 0, &v), ZC_OK);
        worst_motor = std::max(worst_motor, std::fabs(double(v) - inverse_law(z)));
    }
    assert_true(worst_motor > 100 * worst);
}

static void inserted_nodes_leave_lookups_unchanged(void **state)
{
    (void)state;
    // A 2-D grid on a motor axis: the stored table has every cell's midpoint inserted; its
    // lookups equal the calibrated grid's Hermite patch (hermite_at along each axis of the
    // chosen scheme, the same interpolant), to rounding.
    std::ostringstream o;
    o.precision(17);
    o << "zoom,focus,fx\n";
    const std::vector<double> zs = {1, 4, 8, 12, 20}, fs = {1, 5, 9, 22};
    for (double z : zs)
        for (double f : fs)
            o << z << "," << f << "," << 1000 + 30 * z + 0.7 * z * z + 3 * f - 0.05 * f * z << "\n";
    const Grid g = to_grid(parse_grid_csv(o.str(), "g.csv"));
    BuildOptions opt;
    opt.scheme = Scheme::parabolic; // exact for this biquadratic-in-zoom, quadratic-in-focus
    opt.space = Space::value;
    const BuiltTable t = build_table(g, opt);
    assert_int_equal(t.zoom.size(), 2 * zs.size() - 1);
    assert_int_equal(t.focus.size(), 2 * fs.size() - 1);
    const TableImage img(t.image);
    for (double z = 1; z <= 20; z += 0.5)
        for (double f = 1; f <= 22; f += 0.75) {
            zc_real v;
            assert_int_equal(zc_table_eval(&img.table(), 0, zc_real(z), zc_real(f), &v), ZC_OK);
            const double truth = 1000 + 30 * z + 0.7 * z * z + 3 * f - 0.05 * f * z;
            assert_true(std::fabs(double(v) - truth) < 1e-9 * truth);
        }
}

// A noisy distortion term that crosses zero (as lensfun's ptlens terms do) and a smooth
// focal length in pixels over the same focal axis.
static double noisy_term(double f)
{
    static const double noise[] = {0.002, -0.003, 0.001, 0.0025, -0.002, 0.0015, -0.001, 0.002};
    size_t i = 0;
    while (i < 7 && kFocal[i] != f)
        i++;
    return 0.02 - 0.9 / f + noise[i];
}

static void focal_axis_default_and_a_clearly_better_free_choice(void **state)
{
    (void)state;
    std::ostringstream o;
    o.precision(17);
    o << "zoom,focus,a,fx\n";
    for (double z : kFocal)
        o << z << ",0," << noisy_term(z) << "," << 40 * z << "\n";
    const Grid g = to_grid(parse_grid_csv(o.str(), "focal2.csv"));
    BuildOptions opt;
    opt.zoom_is_focal = true;
    const BuiltTable t = build_table(g, opt);
    // The noisy term keeps the default (value, 1/f, damped) ...
    const ChannelChoice &a = t.channels[0].choice;
    assert_true(a.space == Space::value && a.abscissa == Abscissa::inverse &&
                a.zoom.scheme == Scheme::damped);
    // ... while fx = 40 f, a straight line in f that 1/f bends, takes its free choice: every
    // scheme over the zoom abscissa is exact for it (leave-one-out error ~ rounding).
    const ChannelChoice &fx = t.channels[1].choice;
    assert_true(fx.abscissa == Abscissa::zoom);
    const TableImage img(t.image);
    for (double z = 18; z <= 200; z += 3.1) {
        zc_real v;
        assert_int_equal(zc_table_eval(&img.table(), 1, zc_real(z), 0, &v), ZC_OK);
        assert_true(std::fabs(double(v) - 40 * z) < 1e-9 * 40 * z);
    }
    assert_true(t.provenance.find("damped") != std::string::npos);
}

static double wavy(double f) { return 0.01 * std::sin(f / 20.0) - 0.3 / f; }

static void interpolation_error_is_recorded_and_looked_up(void **state)
{
    (void)state;
    const Grid g = focal_grid(wavy);
    BuildOptions opt;
    opt.zoom_is_focal = true;
    const BuiltTable t = build_table(g, opt);
    const TableImage img(t.image);
    assert_int_equal(img->n_interp, 1);
    zc_real e;
    for (double z : kFocal) { // 0 at calibrated settings
        assert_int_equal(zc_table_interp_error(&img.table(), 0, zc_real(z), 0, &e), ZC_OK);
        assert_true(double(e) == 0);
    }
    assert_true(t.channels[0].amplitude_zoom > 0);
    assert_int_equal(zc_table_interp_error(&img.table(), 0, 42.5, 0, &e), ZC_OK);
    assert_true(e > 0);
    // The estimate's model, A h^3 4 s (1 - s) (h and s in the abscissa, as builder.h says), at
    // the stored nodes inside the calibrated cell 35 .. 50 mm, where the table holds it exactly
    // (to rounding); between them lib interpolates it linearly.
    const Abscissa ab = t.channels[0].choice.abscissa;
    const double u0 = abscissa_of(ab, 35), u1 = abscissa_of(ab, 50);
    int inside = 0;
    for (double z : t.zoom)
        if (z > 35 && z < 50) {
            const double s = (abscissa_of(ab, z) - u0) / (u1 - u0);
            const double model =
                t.channels[0].amplitude_zoom * std::pow(u1 - u0, kErrorExponent) * 4 * s * (1 - s);
            assert_int_equal(zc_table_interp_error(&img.table(), 0, zc_real(z), 0, &e), ZC_OK);
            assert_true(std::fabs(double(e) - model) < 1e-9 * model);
            inside++;
        }
    assert_true(inside >= 1);

    // `table lookup --json` reports it next to the sigma.
    char dir[] = "/tmp/zc_table_ie_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string d = dir;
    std::ofstream(d + "/t.zct", std::ios::binary)
        .write(reinterpret_cast<const char *>(t.image.data()), std::streamsize(t.image.size()));
    std::string args[] = {"table", "lookup", d + "/t.zct", "--zoom", "42.5", "--focus", "0", "--json"};
    char *argv[8];
    for (int i = 0; i < 8; i++)
        argv[i] = &args[i][0];
    const std::string out_path = d + "/out.json";
    std::fflush(stdout);
    const int saved = dup(1), fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_true(saved >= 0 && fd >= 0);
    dup2(fd, 1);
    const int rc = run_table_command(8, argv);
    std::fflush(stdout);
    dup2(saved, 1);
    close(saved);
    close(fd);
    assert_int_equal(rc, 0);
    const std::string json = zc::read_text_file(out_path);
    assert_true(json.find("\"interp_error\": {\"k1\": ") != std::string::npos);
    std::remove(out_path.c_str());
    std::remove((d + "/t.zct").c_str());
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_term_linear_in_inverse_focal_length_is_followed),
        cmocka_unit_test(inserted_nodes_leave_lookups_unchanged),
        cmocka_unit_test(interpolation_error_is_recorded_and_looked_up),
        cmocka_unit_test(focal_axis_default_and_a_clearly_better_free_choice),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
