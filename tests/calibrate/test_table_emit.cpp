// The generated C source of the paper's Table 10 (tables/kth-table10.c, from
// `zoomcal table build --emit-c`), compiled by the build with the C compiler as firmware
// would and linked in here: its array must open in place, equal tables/kth-table10.zct byte
// for byte, and give the same lookups as a table built afresh from tables/kth-table10.csv
// (the provenance's date may differ; the numbers may not).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../../tables/kth-table10.h"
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

static void linked_array_opens_in_place_and_equals_the_zct_file(void **state)
{
    (void)state;
    zc_table t;
    assert_int_equal(uintptr_t(zc_table_kth_table10) % ZC_TABLE_ALIGN, 0);
    assert_int_equal(zc_table_open(&t, zc_table_kth_table10, zc_table_kth_table10_size), ZC_OK);
    assert_true(t.image == zc_table_kth_table10); // a view, not a copy
    // 9 x 7 calibrated nodes, every cell's midpoint inserted (tables/FORMAT.md): 17 x 13.
    assert_int_equal(t.n_zoom, 17);
    assert_int_equal(t.n_focus, 13);
    assert_int_equal(t.n_interp, 1); // v2: with the interpolation-error estimate
    const std::string file = zc::read_text_file(source_dir() + "/tables/kth-table10.zct");
    assert_int_equal(file.size(), zc_table_kth_table10_size);
    assert_memory_equal(file.data(), zc_table_kth_table10, file.size());
}

static void linked_array_gives_the_lookups_of_a_fresh_build(void **state)
{
    (void)state;
    const std::string csv = source_dir() + "/tables/kth-table10.csv";
    const Grid g = to_grid(parse_grid_csv(zc::read_text_file(csv), csv));
    const TableImage fresh(build_table(g, BuildOptions{}).image);
    zc_table linked;
    assert_int_equal(zc_table_open(&linked, zc_table_kth_table10, zc_table_kth_table10_size), ZC_OK);
    // On a fine lattice of settings inside the grid, plus the nodes themselves.
    for (double z = 1; z <= 32; z += 0.37)
        for (double f = 1; f <= 22; f += 0.29) {
            zc_real a, b;
            assert_int_equal(zc_table_eval(&linked, 0, zc_real(z), zc_real(f), &a), ZC_OK);
            assert_int_equal(zc_table_eval(&fresh.table(), 0, zc_real(z), zc_real(f), &b), ZC_OK);
            assert_true(a == b);
        }
    for (size_t i = 0; i < g.nz(); i++)
        for (size_t j = 0; j < g.nf(); j++) {
            zc_intrinsics in;
            const double truth = g.values[0][g.node(i, j)];
            // The table has no image size, so zc_table_lookup has no default principal point.
            assert_int_equal(zc_table_lookup(&linked, zc_real(g.zoom[i]), zc_real(g.focus[j]), &in),
                             ZC_ERR_CHANNEL);
            zc_real v;
            assert_int_equal(zc_table_eval(&linked, 0, zc_real(g.zoom[i]), zc_real(g.focus[j]), &v),
                             ZC_OK);
            // Log space: exp(ln(fx)) returns the node to a few ulps.
            assert_true(std::fabs(double(v) - truth) <= 8 * 2.3e-16 * truth);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(linked_array_opens_in_place_and_equals_the_zct_file),
        cmocka_unit_test(linked_array_gives_the_lookups_of_a_fresh_build),
    };
    return cmocka_run_group_tests_name("calibrate/table_emit", tests, NULL, NULL);
}
