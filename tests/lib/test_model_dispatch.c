/*
 * The batch forms' two builds agree bit for bit. With GCC on x86-64 lib compiles its batch
 * kernels for the baseline ISA and for AVX2 and picks one at run time (model.c, ZC_DISPATCH);
 * this machine runs one of them through the library. This translation unit compiles model.c
 * again with ZC_NO_DISPATCH (baseline kernels only, names prefixed zcb_) and checks that both
 * give identical points, statuses and failing indices, over whole images and over batches
 * that hit every error, at every offset within a lockstep block.
 */
#define MODEL_PREFIX zcb_
#define ZC_NO_DISPATCH
#include "model_rename.h"
#include "model_rename_end.h"
#include "zoomcal/model.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#define DEG (M_PI / 180.0)
#define NPTS 4096

/* KTH-like: several px radial, about 1 px tangential at the corners of 768 x 576. */
static const zc_intrinsics kth = {384.0, 288.0, 1000.0, 1000.0, 200.0, -2.5e-3, 1e-5, -2e-7,
                                  2e-6, -1.5e-6, 1e-7};

static zcb_intrinsics same(const zc_intrinsics *k)
{
    zcb_intrinsics b = {k->x0, k->y0, k->fx, k->fy, k->r0, k->a1, k->a2, k->a3, k->p1, k->p2, k->p3};
    return b;
}

/* Points over the image and 60 px beyond it, on a grid with an irrational-ish step. */
static void image_points(double *xy, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = -60 + fmod(i * 7.31, 888.0);
        xy[2 * i + 1] = -60 + fmod(i * 3.77 + 0.5 * (double)(i / 121), 696.0);
    }
}

static void both_maps_agree(int inverse, const double *xy, size_t n, int expect)
{
    static double a[2 * NPTS], b[2 * NPTS];
    zcb_intrinsics kb = same(&kth);
    size_t ia = (size_t)-1, ib = (size_t)-1;
    int sa, sb;
    memset(a, 0, sizeof a);
    memset(b, 0, sizeof b);
    sa = inverse ? zc_distort_points(&kth, xy, a, n, &ia) : zc_undistort_points(&kth, xy, a, n, &ia);
    sb = inverse ? zcb_distort_points(&kb, xy, b, n, &ib) : zcb_undistort_points(&kb, xy, b, n, &ib);
    assert_int_equal(sa, expect);
    assert_int_equal(sa, sb);
    if (sa != ZC_OK)
        assert_int_equal(ia, ib);
    assert_memory_equal(a, b, sizeof a);
}

static void maps_agree_bit_for_bit(void **state)
{
    static double xy[2 * NPTS];
    (void)state;
    image_points(xy, NPTS);
    both_maps_agree(0, xy, NPTS, ZC_OK);
    both_maps_agree(1, xy, NPTS, ZC_OK);
    /* A bad point at every offset within a block of up to 16: same status, same index. */
    for (size_t k = 0; k < 16; k++) {
        double keep = xy[2 * (40 + k)];
        xy[2 * (40 + k)] = NAN;
        both_maps_agree(0, xy, 100, ZC_ERR_INVAL);
        both_maps_agree(1, xy, 100, ZC_ERR_INVAL);
        xy[2 * (40 + k)] = keep;
    }
}

static void projections_agree_bit_for_bit(void **state)
{
    static double X[3 * NPTS], a[2 * NPTS], b[2 * NPTS];
    const double poses[][6] = {{40, -30, 1100, 5, -4, 2}, {-300, 200, 1500, 10, -25, 170}};
    zcb_intrinsics kb = same(&kth);
    (void)state;
    for (size_t i = 0; i < NPTS; i++) {
        X[3 * i] = -270 + fmod(i * 13.7, 540.0);
        X[3 * i + 1] = -210 + fmod(i * 5.3 + (double)(i / 64), 420.0);
        X[3 * i + 2] = fmod(i * 1.9, 200.0);
    }
    for (size_t k = 0; k < sizeof poses / sizeof poses[0]; k++) {
        zc_pose p = {poses[k][0], poses[k][1], poses[k][2], poses[k][3] * DEG, poses[k][4] * DEG,
                     poses[k][5] * DEG};
        zcb_pose pb = {p.tx, p.ty, p.tz, p.alpha, p.beta, p.gamma};
        size_t ia = 0, ib = 1;
        memset(a, 0, sizeof a);
        memset(b, 0, sizeof b);
        assert_int_equal(zc_project_points(&kth, &p, X, a, NPTS, &ia), ZC_OK);
        assert_int_equal(zcb_project_points(&kb, &pb, X, b, NPTS, &ib), ZC_OK);
        assert_memory_equal(a, b, sizeof a);
        /* A point behind the camera at each offset of a block. */
        for (size_t j = 0; j < 16; j++) {
            double keep = X[3 * (40 + j) + 2];
            X[3 * (40 + j) + 2] = p.tz + 500; /* behind: the camera looks along -z */
            if (k == 0) {
                assert_int_equal(zc_project_points(&kth, &p, X, a, 100, &ia), ZC_ERR_BEHIND);
                assert_int_equal(zcb_project_points(&kb, &pb, X, b, 100, &ib), ZC_ERR_BEHIND);
                assert_int_equal(ia, 40 + j);
                assert_int_equal(ib, 40 + j);
                assert_memory_equal(a, b, sizeof a);
            }
            X[3 * (40 + j) + 2] = keep;
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(maps_agree_bit_for_bit),
        cmocka_unit_test(projections_agree_bit_for_bit),
    };
    return cmocka_run_group_tests_name("lib/model_dispatch", tests, NULL, NULL);
}
