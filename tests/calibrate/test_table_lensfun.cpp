// `zoomcal table import-lensfun` on real entries of lensfun's database (Debian
// liblensfun-data-v1; skipped with a message when it is absent): the fitted model against
// lensfun's own distortion map at pixels not used by the fit, the zero-distortion focal length,
// the GRID.csv it writes building a table, and the errors for unknown names and unfit entries.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <lensfun/lensfun.h>
#include <unistd.h>

#include "cli/command.h"
#include "io/observations.h"
#include "table/builder.h"
#include "table/grid.h"
#include "table/import_lensfun.h"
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

static const char *const kMaker = "Canon", *const kModel = "Canon EF-S 18-55mm f/3.5-5.6 IS";
static const int W = 5184, H = 3456; // a 1.6-crop Canon sensor

// No C++ object may be alive at skip(): cmocka leaves the test by longjmp.
#define SKIP_WITHOUT_DATABASE()                                                                    \
    do {                                                                                           \
        if (!lensfun_database_available()) {                                                       \
            print_message("skipped: lensfun's database is not installed (liblensfun-data-v1)\n");  \
            skip();                                                                                \
        }                                                                                          \
    } while (0)

static void expect_error(const std::function<void()> &fn, const std::string &part)
{
    try {
        fn();
    } catch (const zc::InputError &e) {
        if (std::string(e.what()).find(part) == std::string::npos)
            fail_msg("message '%s' lacks '%s'", e.what(), part.c_str());
        return;
    }
    fail_msg("no InputError (expected '%s')", part.c_str());
}

static void fitted_model_matches_lensfuns_own_map(void **state)
{
    (void)state;
    SKIP_WITHOUT_DATABASE();
    const LensfunImport im = import_lensfun(kMaker, kModel, W, H, 0, 0, 10);
    assert_int_equal(im.rows.size(), 7); // 18 21 24 28 35 44 55 mm
    assert_true(im.rows.front().focal_mm == 18 && im.rows.back().focal_mm == 55);
    assert_true(std::fabs(im.crop - 1.622) < 1e-6);
    assert_true(im.r0 == 0.5 * H);
    // At 35 mm the database's terms are 0: no distortion, the same ideal image.
    const LensfunRow &f35 = im.rows[4];
    assert_true(f35.focal_mm == 35);
    assert_true(std::fabs(f35.a1) < 1e-6 && std::fabs(f35.a2) < 1e-6 && std::fabs(f35.a3) < 1e-6);
    assert_true(std::fabs(f35.scale - 1) < 1e-6);
    // At every focal length: lensfun's modifier maps ideal pixels to observed ones; zoomcal's
    // model, from the observed pixel, must give back the ideal one (times s). Checked at pixels
    // off the fit's 16 rays. Bound: the fit's reported largest residual (on the rays) plus 10 %
    // and 0.05 px, so this checks that the residual it reports is honest off the samples too;
    // and 10 px, the default refusal limit (a1..a3 cannot follow ptlens exactly: 1.7 px at
    // 18 mm, 4.7 px at 55 mm on this 5184-px image).
    lfDatabase db;
    assert_int_equal(db.Load(), LF_NO_ERROR);
    const lfLens **found = db.FindLenses(nullptr, kMaker, kModel);
    assert_non_null(found);
    const lfLens *lens = found[0];
    const double cx = 0.5 * (W - 1), cy = 0.5 * (H - 1);
    for (const LensfunRow &r : im.rows) {
        lfModifier mod(lens, float(im.crop), W, H);
        mod.Initialize(lens, LF_PF_F32, float(r.focal_mm), 8, 1000, 1, lens->Type,
                       LF_MODIFY_DISTORTION, false);
        double worst = 0;
        for (int k = 0; k < 200; k++) {
            const double x = 13 + (W - 26) * std::fmod(k * 0.6180339887, 1.0),
                         y = 11 + (H - 22) * std::fmod(k * 0.7548776662, 1.0);
            alignas(16) float obs[2];
            assert_true(mod.ApplyGeometryDistortion(float(x), float(y), 1, 1, obs));
            const double xo = obs[0] - cx, yo = obs[1] - cy;
            const double q = (xo * xo + yo * yo) / (im.r0 * im.r0);
            const double B = r.a1 * (q - 1) + r.a2 * (q * q - 1) + r.a3 * (q * q * q - 1);
            const double xi = (xo - xo * B) / r.scale, yi = (yo - yo * B) / r.scale;
            worst = std::max(worst, std::hypot(xi - (double(float(x)) - cx), yi - (double(float(y)) - cy)));
        }
        print_message("%g mm: a1 %.4g a2 %.4g a3 %.4g s %.5f; residual rms %.3g max %.3g px; "
                      "off-ray check max %.3g px\n",
                      r.focal_mm, r.a1, r.a2, r.a3, r.scale, r.rms_px, r.max_px, worst);
        assert_true(worst <= 1.1 * r.max_px + 0.05);
        assert_true(r.max_px < 10);
    }
    lf_free(found);
    // Its GRID.csv builds a table over focal length that reproduces the rows.
    const GridCsv parsed = parse_grid_csv(im.grid_csv, "lensfun.csv");
    // The image size travels in the file, as `zoomcal grid` writes it.
    assert_int_equal(parsed.image_width, W);
    assert_int_equal(parsed.image_height, H);
    const Grid g = to_grid(parsed);
    BuildOptions opt;
    opt.zoom_is_focal = true;
    opt.r0 = im.r0;
    const TableImage t(build_table(g, opt).image);
    for (const LensfunRow &r : im.rows) {
        zc_real v;
        assert_int_equal(zc_table_eval(&t.table(), 0, zc_real(r.focal_mm), 0, &v), ZC_OK);
        assert_true(std::fabs(double(v) - r.a1) <= 1e-9 * std::max(1.0, std::fabs(r.a1)));
    }
}

static void unknown_names_and_unfit_entries_are_refused(void **state)
{
    (void)state;
    SKIP_WITHOUT_DATABASE();
    expect_error([] { import_lensfun("Zzyzx Optics", "Any", W, H, 0, 0, 10); },
                 "no lens of maker 'Zzyzx Optics'");
    expect_error([] { import_lensfun("canon", "Canon EF-S 18-56mm f/3.5-5.6 IS", W, H, 0, 0, 10); },
                 "has no lens model 'Canon EF-S 18-56mm f/3.5-5.6 IS'");
    expect_error([] { import_lensfun(kMaker, kModel, W, H, 0, 0, 1e-9); },
                 "at 18 mm: zoomcal's model (a1..a3) does not fit");
}

static void command_writes_the_grid_atomically(void **state)
{
    (void)state;
    SKIP_WITHOUT_DATABASE();
    char dir[] = "/tmp/zc_lensfun_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const std::string d = dir, out = d + "/g.csv";
    auto run = [](std::vector<std::string> args) {
        args.insert(args.begin(), {"table", "import-lensfun"});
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
    };
    assert_int_equal(run({"--maker", kMaker, "--model", kModel, "--image-size", "5184x3456", "-o", out}), 0);
    const std::string text = zc::read_text_file(out);
    assert_true(text.find("zoom,focus,a1,a2,a3\n18,0,") != std::string::npos);
    // A failure leaves it alone.
    assert_int_equal(run({"--maker", kMaker, "--model", "nope", "--image-size", "5184x3456", "-o", out}), 11);
    assert_int_equal(run({"--maker", kMaker, "--model", kModel, "--image-size", "5184", "-o", out}), 12);
    assert_true(zc::read_text_file(out) == text);
    std::remove(out.c_str());
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fitted_model_matches_lensfuns_own_map),
        cmocka_unit_test(unknown_names_and_unfit_entries_are_refused),
        cmocka_unit_test(command_writes_the_grid_atomically),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
