// Leave-one-out on real data: the paper's Table 10 (fx of the KTH zoom lens, 9 zoom x 7 focus
// steps; tables/kth-table10.csv). Each interior zoom row (focus column) is removed, a table is
// built from the rest with the builder's defaults (which run their own inner leave-one-out on
// the reduced grid to pick space and schemes), written, opened with lib and read back at the
// removed settings with zc_table_eval. Printed with plain bilinear interpolation of the raw
// values for comparison.
//
// Targets (issue #3): zoom rows median <= 0.8 %, max <= 5 %; focus columns median <= 0.9 %,
// max <= 5.5 %. The bilinear figures are asserted too: the issue measured 3.7 % / 19.7 % on the
// zoom rows, which checks the CSV against the paper independently of the default's numbers.
// Also, with $ZC_SHARED_DIR present, the CSV is compared number by number with the paper's text.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "io/observations.h"
#include "table/builder.h"
#include "table/grid.h"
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

static std::string source_dir()
{
    const char *s = std::getenv("ZC_SOURCE_DIR");
    return s ? s : ".";
}

static Grid table10()
{
    const std::string path = source_dir() + "/tables/kth-table10.csv";
    return to_grid(parse_grid_csv(zc::read_text_file(path), path));
}

struct Figures {
    ErrorStats table, bilinear;
};

// Removes every interior line along `axis`, rebuilds, reads it back.
static Figures leave_lines_out(const Grid &g, Axis axis)
{
    std::vector<double> e_table, e_bilinear;
    const size_t lines = axis == Axis::zoom ? g.nz() : g.nf();
    for (size_t k = 1; k + 1 < lines; k++) {
        const Grid rest = axis == Axis::zoom ? without_zoom_row(g, k) : without_focus_column(g, k);
        const TableImage img(build_table(rest, BuildOptions{}).image);
        const size_t across = axis == Axis::zoom ? g.nf() : g.nz();
        for (size_t m = 0; m < across; m++) {
            const size_t i = axis == Axis::zoom ? k : m, j = axis == Axis::zoom ? m : k;
            const double z = g.zoom[i], f = g.focus[j], truth = g.values[0][g.node(i, j)];
            zc_real v;
            assert_int_equal(zc_table_eval(&img.table(), 0, zc_real(z), zc_real(f), &v), ZC_OK);
            e_table.push_back(std::fabs(double(v) - truth) / truth);
            e_bilinear.push_back(std::fabs(bilinear_at(rest, 0, z, f) - truth) / truth);
        }
    }
    return {error_stats(e_table), error_stats(e_bilinear)};
}

static void print_figures(const char *what, const Figures &f)
{
    print_message("Table 10 leave-one-out, %s (n %zu): default median %.2f %% max %.2f %%; "
                  "bilinear median %.2f %% max %.2f %%\n",
                  what, f.table.n, 100 * f.table.median, 100 * f.table.max,
                  100 * f.bilinear.median, 100 * f.bilinear.max);
}

static void zoom_rows_read_back_within_target(void **state)
{
    (void)state;
    const Grid g = table10();
    assert_int_equal(g.nz(), 9);
    assert_int_equal(g.nf(), 7);
    const Figures f = leave_lines_out(g, Axis::zoom);
    print_figures("interior zoom rows", f);
    assert_int_equal(f.table.n, 7 * 7);
    assert_true(f.table.median <= 0.008);
    assert_true(f.table.max <= 0.05);
    // The bilinear baseline, 3.7 % / 19.7 %, to the printed precision.
    assert_true(std::fabs(f.bilinear.median - 0.037) < 0.0005);
    assert_true(std::fabs(f.bilinear.max - 0.197) < 0.0005);
}

static void focus_columns_read_back_within_target(void **state)
{
    (void)state;
    const Figures f = leave_lines_out(table10(), Axis::focus);
    print_figures("interior focus columns", f);
    assert_int_equal(f.table.n, 5 * 9);
    assert_true(f.table.median <= 0.009);
    assert_true(f.table.max <= 0.055);
}

// Table 10 in the paper's text: a "zoom step" row of 8 numbers per zoom step.
static void csv_matches_the_paper_text(void **state)
{
    (void)state;
    const char *shared = std::getenv("ZC_SHARED_DIR");
    // No C++ object may be alive at skip(): cmocka leaves the test by longjmp.
    if (!shared || !std::ifstream(std::string(shared) + "/seed/000_3c387d49054dba46.txt")) {
        print_message("skipped: the paper's text is not available ($ZC_SHARED_DIR/seed)\n");
        skip();
    }
    const std::string path = std::string(shared) + "/seed/000_3c387d49054dba46.txt";
    const std::string text = zc::read_text_file(path);
    const size_t at = text.find("Table 10: Calibration results of focal length");
    assert_true(at != std::string::npos);
    std::istringstream in(text.substr(at, 2000));
    std::string line;
    const Grid g = table10();
    size_t rows = 0;
    while (std::getline(in, line) && rows < 9) {
        std::vector<double> v;
        std::istringstream ls(line);
        for (std::string w; ls >> w;) {
            const auto x = zc::cli::parse_real(w);
            if (!x)
                break;
            v.push_back(*x);
        }
        if (v.size() != 8)
            continue; // header, blank or caption lines
        assert_true(v[0] == g.zoom[rows]);
        for (size_t j = 0; j < 7; j++)
            assert_true(v[j + 1] == g.values[0][g.node(rows, j)]);
        rows++;
    }
    assert_int_equal(rows, 9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(zoom_rows_read_back_within_target),
        cmocka_unit_test(focus_columns_read_back_within_target),
        cmocka_unit_test(csv_matches_the_paper_text),
    };
    return cmocka_run_group_tests_name("calibrate/table_loo", tests, NULL, NULL);
}
