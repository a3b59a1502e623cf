/*
 * Zoom/focus tables (lib/src/table.c, table_encode.c): reproduction of nodes, bilinear and
 * bicubic functions, C1 continuity, clamping, 1-D tables, lookup into zc_intrinsics, sigmas,
 * and every malformed-table error of zc_table_open.
 *
 * Ground truth is analytic: tables are encoded from functions whose derivatives are known, so
 * the bicubic Hermite patch must reproduce them to rounding. Also built with -DZC_REAL_FLOAT
 * (tables/tables.mk): tolerances scale with ZC_EPS.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <float.h>
#include <string.h>
#include "zoomcal/zoomcal.h"

#ifdef ZC_REAL_FLOAT
#define REAL_EPS FLT_EPSILON
#else
#define REAL_EPS DBL_EPSILON
#endif

/* Room for the largest test table; a union keeps it 8-byte aligned. */
#define IMAGE_CAP 65536
static union {
    double align;
    unsigned char bytes[IMAGE_CAP];
} image;

/* A function of (zoom, focus) with its derivatives: out = {g, dg/dz, dg/df, d2g/dzdf}. */
typedef void (*field_fn)(double z, double f, double out[4]);

/* Bilinear: 3 + 0.5 z - 0.25 f + 0.125 z f. */
static void bilinear(double z, double f, double o[4])
{
    o[0] = 3 + 0.5 * z - 0.25 * f + 0.125 * z * f;
    o[1] = 0.5 + 0.125 * f;
    o[2] = -0.25 + 0.125 * z;
    o[3] = 0.125;
}

/* Bicubic (cubic in each variable): (1 + z - 0.3 z^2 + 0.02 z^3)(2 - f + 0.1 f^2 + 0.01 f^3). */
static void bicubic(double z, double f, double o[4])
{
    const double p = 1 + z - 0.3 * z * z + 0.02 * z * z * z, dp = 1 - 0.6 * z + 0.06 * z * z;
    const double q = 2 - f + 0.1 * f * f + 0.01 * f * f * f, dq = -1 + 0.2 * f + 0.03 * f * f;
    o[0] = p * q;
    o[1] = dp * q;
    o[2] = p * dq;
    o[3] = dp * dq;
}

/* Smooth, not polynomial: sin/exp mix; used for continuity and 1-D tables. */
static void smooth(double z, double f, double o[4])
{
    o[0] = sin(0.3 * z) * exp(0.1 * f) + 0.05 * z * f;
    o[1] = 0.3 * cos(0.3 * z) * exp(0.1 * f) + 0.05 * f;
    o[2] = 0.1 * sin(0.3 * z) * exp(0.1 * f) + 0.05 * z;
    o[3] = 0.03 * cos(0.3 * z) * exp(0.1 * f) + 0.05;
}

/* Uneven axes like the paper's (focus 1, 4, 8, 12, 16, 19, 22). */
static const double zoom_axis[] = {1, 4, 8, 12, 16, 20, 24, 28, 32};
static const double focus_axis[] = {1, 4, 8, 12, 16, 19, 22};
#define NZ 9
#define NF 7

static double node_data[4][NZ * NF * 4];
static double sigma_data[NZ * NF];

static void sample(field_fn fn, const double *za, int nz, const double *fa, int nf, double *out)
{
    for (int i = 0; i < nz; i++)
        for (int j = 0; j < nf; j++) {
            fn(za[i], fa[j], out + (i * nf + j) * 4);
            if (nz == 1) /* no derivative along a one-node axis (FORMAT.md) */
                out[(i * nf + j) * 4 + 1] = out[(i * nf + j) * 4 + 3] = 0;
            if (nf == 1)
                out[(i * nf + j) * 4 + 2] = out[(i * nf + j) * 4 + 3] = 0;
        }
}

/* Encodes `n` channels already in node_data[0..n-1] into `image`, opens it into *t. */
static size_t encode_open(zc_table *t, const zc_table_channel_spec *ch, int n, int nz, int nf,
                          const double *za, const double *fa)
{
    zc_table_spec spec;
    size_t size = 0;
    memset(&spec, 0, sizeof spec);
    spec.n_zoom = (uint32_t)nz;
    spec.n_focus = (uint32_t)nf;
    spec.zoom = za;
    spec.focus = fa;
    spec.n_channels = (uint32_t)n;
    spec.channels = ch;
    spec.image_width = 768;
    spec.image_height = 576;
    spec.r0 = 200;
    spec.provenance = "test_table";
    assert_int_equal(zc_table_encode(&spec, image.bytes, sizeof image.bytes, &size), ZC_OK);
    assert_int_equal(zc_table_open(t, image.bytes, size), ZC_OK);
    return size;
}

/* One value channel sampled from fn on the 9 x 7 grid. */
static size_t one_channel(zc_table *t, field_fn fn, const char *name)
{
    zc_table_channel_spec ch = {name, ZC_TABLE_SPACE_VALUE, node_data[0], NULL};
    sample(fn, zoom_axis, NZ, focus_axis, NF, node_data[0]);
    return encode_open(t, &ch, 1, NZ, NF, zoom_axis, focus_axis);
}

/* Deterministic pseudo-random in [0, 1) (no global state: the caller owns the seed). */
static double next_uniform(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

static void nodes_are_reproduced_exactly(void **state)
{
    (void)state;
    zc_table t;
    zc_real v;
    double ref[4];
    one_channel(&t, smooth, "g");
    for (int i = 0; i < NZ; i++)
        for (int j = 0; j < NF; j++) {
            assert_int_equal(zc_table_eval(&t, 0, (zc_real)zoom_axis[i], (zc_real)focus_axis[j], &v),
                             ZC_OK);
            smooth(zoom_axis[i], focus_axis[j], ref);
            /* Hermite weights are exactly (1, 0, 0, 0) at a node: the stored value comes back
               bit for bit (after the one conversion to zc_real). */
            assert_true(v == (zc_real)ref[0]);
        }
}

/* Max relative error of channel 0 against fn over 2000 random settings inside the grid. */
static double max_error_inside(const zc_table *t, field_fn fn)
{
    uint32_t seed = 12345;
    double worst = 0;
    for (int k = 0; k < 2000; k++) {
        const double z = 1 + 31 * next_uniform(&seed), f = 1 + 21 * next_uniform(&seed);
        double ref[4];
        zc_real v;
        assert_int_equal(zc_table_eval(t, 0, (zc_real)z, (zc_real)f, &v), ZC_OK);
        fn((double)(zc_real)z, (double)(zc_real)f, ref);
        worst = fmax(worst, fabs((double)v - ref[0]) / fmax(1, fabs(ref[0])));
    }
    return worst;
}

static void bilinear_function_is_reproduced(void **state)
{
    (void)state;
    zc_table t;
    one_channel(&t, bilinear, "g");
    /* A bilinear function is a bicubic one with exact derivatives: only rounding remains,
       a few dozen operations of relative size 1 (values up to ~130). */
    assert_true(max_error_inside(&t, bilinear) < 200 * REAL_EPS);
}

static void bicubic_function_with_exact_derivatives_is_reproduced(void **state)
{
    (void)state;
    zc_table t;
    one_channel(&t, bicubic, "g");
    /* The tensor Hermite patch reproduces any polynomial of degree <= 3 in each variable from
       exact node derivatives; values reach ~1e3 here, so allow rounding relative to that. */
    assert_true(max_error_inside(&t, bicubic) < 2e4 * REAL_EPS);
}

/* Value and both first derivatives just below and above every interior cell border. */
static void value_and_first_derivatives_are_continuous_across_cells(void **state)
{
    (void)state;
    zc_table t;
    one_channel(&t, smooth, "g");
#ifdef ZC_REAL_FLOAT
    const double d = 1e-2, tol_v = 1e-4, tol_d = 5e-2; /* float: coarser step, rounding ~1e-6 */
#else
    const double d = 1e-5, tol_v = 1e-8, tol_d = 1e-4;
#endif
    /* One-sided difference quotients over d: each approximates its side's derivative to
       O(d |g''|) with |g''| < 1 here (the quotient pairs differ by d |g''| and 3 d |g''|),
       so a jump in the derivative larger than tol_d would show. The value step over 2d is
       below rounding plus 2 d max|g'| (|g'| < 4 here). */
    for (int i = 1; i < NZ - 1; i++)
        for (int j = 0; j < 5; j++) {
            const zc_real z = (zc_real)zoom_axis[i], f = (zc_real)(2.5 + 4 * j);
            zc_real lo, lo2, mid, hi, hi2;
            assert_true(zc_table_eval(&t, 0, z - (zc_real)(2 * d), f, &lo2) == ZC_OK);
            assert_true(zc_table_eval(&t, 0, z - (zc_real)d, f, &lo) == ZC_OK);
            assert_true(zc_table_eval(&t, 0, z, f, &mid) == ZC_OK);
            assert_true(zc_table_eval(&t, 0, z + (zc_real)d, f, &hi) == ZC_OK);
            assert_true(zc_table_eval(&t, 0, z + (zc_real)(2 * d), f, &hi2) == ZC_OK);
            assert_true(fabs((double)(hi - lo)) < tol_v + 8 * d);
            assert_true(fabs((double)((mid - lo) - (hi - mid))) / d < tol_d);
            assert_true(fabs((double)((lo - lo2) - (hi2 - hi))) / d < tol_d);
        }
    for (int j = 1; j < NF - 1; j++)
        for (int i = 0; i < 5; i++) {
            const zc_real z = (zc_real)(2.5 + 6 * i), f = (zc_real)focus_axis[j];
            zc_real lo, mid, hi;
            assert_true(zc_table_eval(&t, 0, z, f - (zc_real)d, &lo) == ZC_OK);
            assert_true(zc_table_eval(&t, 0, z, f, &mid) == ZC_OK);
            assert_true(zc_table_eval(&t, 0, z, f + (zc_real)d, &hi) == ZC_OK);
            assert_true(fabs((double)((mid - lo) - (hi - mid))) / d < tol_d);
        }
}

static void outside_the_axes_clamps_to_the_edge_and_warns(void **state)
{
    (void)state;
    zc_table t;
    zc_real edge, v;
    one_channel(&t, smooth, "g");
    assert_int_equal(zc_table_eval(&t, 0, 1, 10, &edge), ZC_OK);
    assert_int_equal(zc_table_eval(&t, 0, -5, 10, &v), ZC_WARN_CLAMPED);
    assert_true(v == edge);
    assert_int_equal(zc_table_eval(&t, 0, 32, 22, &edge), ZC_OK);
    assert_int_equal(zc_table_eval(&t, 0, 1e6, 1e6, &v), ZC_WARN_CLAMPED);
    assert_true(v == edge);
    assert_int_equal(zc_table_eval(&t, 0, 20, 0.5, &v), ZC_WARN_CLAMPED);
    assert_int_equal(zc_table_eval(&t, 0, 20, 1, &edge), ZC_OK);
    assert_true(v == edge);
    /* NaN and Inf are errors, and the output is not written. */
    v = 42;
    assert_int_equal(zc_table_eval(&t, 0, (zc_real)NAN, 5, &v), ZC_ERR_INVAL);
    assert_int_equal(zc_table_eval(&t, 0, 5, (zc_real)NAN, &v), ZC_ERR_INVAL);
    assert_int_equal(zc_table_eval(&t, 0, (zc_real)INFINITY, 5, &v), ZC_ERR_INVAL);
    assert_true(v == 42);
    assert_int_equal(zc_table_eval(&t, 1, 5, 5, &v), ZC_ERR_CHANNEL);
    assert_int_equal(zc_table_eval(&t, -1, 5, 5, &v), ZC_ERR_CHANNEL);
    assert_int_equal(zc_table_eval(NULL, 0, 5, 5, &v), ZC_ERR_INVAL);
    assert_int_equal(zc_table_eval(&t, 0, 5, 5, NULL), ZC_ERR_INVAL);
}

/* 1-D Hermite reference: cubic through (x0, y0, d0), (x1, y1, d1) at x. */
static double hermite_1d(double x0, double x1, double y0, double y1, double d0, double d1,
                         double x)
{
    const double h = x1 - x0, s = (x - x0) / h;
    return (2 * s * s * s - 3 * s * s + 1) * y0 + (s * s * s - 2 * s * s + s) * h * d0 +
           (-2 * s * s * s + 3 * s * s) * y1 + (s * s * s - s * s) * h * d1;
}

static void one_focus_column_is_a_curve_over_zoom(void **state)
{
    (void)state;
    const double focus_one[1] = {7};
    zc_table t;
    zc_real v, w;
    zc_table_channel_spec ch = {"g", ZC_TABLE_SPACE_VALUE, node_data[0], NULL};
    sample(smooth, zoom_axis, NZ, focus_one, 1, node_data[0]);
    encode_open(&t, &ch, 1, NZ, 1, zoom_axis, focus_one);
    /* Inside cell [8, 12]: exactly the 1-D Hermite cubic of the zoom data. */
    const double *n8 = node_data[0] + 2 * 4, *n12 = node_data[0] + 3 * 4;
    assert_int_equal(zc_table_eval(&t, 0, 10.5, 7, &v), ZC_OK);
    assert_true(fabs((double)v - hermite_1d(8, 12, n8[0], n12[0], n8[1], n12[1], 10.5)) <
                20 * REAL_EPS);
    /* Another focus is outside the single-node axis: clamped to it, flagged. */
    assert_int_equal(zc_table_eval(&t, 0, 10.5, 9, &w), ZC_WARN_CLAMPED);
    assert_true(v == w);
}

static void one_zoom_row_and_a_single_node(void **state)
{
    (void)state;
    const double zoom_one[1] = {3};
    zc_table t;
    zc_real v;
    zc_table_channel_spec ch = {"g", ZC_TABLE_SPACE_VALUE, node_data[0], NULL};
    sample(smooth, zoom_one, 1, focus_axis, NF, node_data[0]);
    encode_open(&t, &ch, 1, 1, NF, zoom_one, focus_axis);
    const double *a = node_data[0] + 5 * 4, *b = node_data[0] + 6 * 4; /* focus 19, 22 */
    assert_int_equal(zc_table_eval(&t, 0, 3, 20, &v), ZC_OK);
    assert_true(fabs((double)v - hermite_1d(19, 22, a[0], b[0], a[2], b[2], 20)) < 20 * REAL_EPS);
    assert_int_equal(zc_table_eval(&t, 0, 2, 20, &v), ZC_WARN_CLAMPED);

    /* One node on both axes: a constant, clamped everywhere else. */
    sample(smooth, zoom_one, 1, focus_axis + 2, 1, node_data[0]);
    encode_open(&t, &ch, 1, 1, 1, zoom_one, focus_axis + 2);
    assert_int_equal(zc_table_eval(&t, 0, 3, 8, &v), ZC_OK);
    assert_true(v == (zc_real)node_data[0][0]);
    assert_int_equal(zc_table_eval(&t, 0, 30, 0, &v), ZC_WARN_CLAMPED);
    assert_true(v == (zc_real)node_data[0][0]);
}

static void long_axis_is_searched_correctly(void **state)
{
    (void)state;
    /* 40 uneven zoom nodes (more than the short-axis count path handles: bisection), one focus
       node; a straight line in zoom with exact slopes is reproduced everywhere, and every node
       and every cell interior is found. */
    static double za[40];
    const double focus_one[1] = {0};
    zc_table t;
    zc_table_channel_spec ch = {"g", ZC_TABLE_SPACE_VALUE, node_data[0], NULL};
    for (int i = 0; i < 40; i++)
        za[i] = 10 * i + (i % 3) * 2.5;
    for (int i = 0; i < 40; i++) {
        double *n = node_data[0] + i * 4;
        n[0] = 5 - 0.25 * za[i];
        n[1] = -0.25;
        n[2] = n[3] = 0;
    }
    encode_open(&t, &ch, 1, 40, 1, za, focus_one);
    for (int i = 0; i < 40; i++) {
        zc_real v;
        assert_int_equal(zc_table_eval(&t, 0, (zc_real)za[i], 0, &v), ZC_OK);
        assert_true(v == (zc_real)node_data[0][i * 4]);
        if (i + 1 < 40) {
            const double z = 0.3 * za[i] + 0.7 * za[i + 1];
            assert_int_equal(zc_table_eval(&t, 0, (zc_real)z, 0, &v), ZC_OK);
            assert_true(fabs((double)v - (5 - 0.25 * (double)(zc_real)z)) < 400 * REAL_EPS);
        }
    }
}

/* ln(fx) bilinear in the log channel: the lookup returns exp of it. */
static void log_fx(double z, double f, double o[4])
{
    bilinear(z, f, o);
    o[0] = 7 + 0.06 * z - 0.01 * f;
    o[1] = 0.06;
    o[2] = -0.01;
    o[3] = 0;
}

static void lookup_fills_intrinsics_from_named_channels(void **state)
{
    (void)state;
    zc_table t;
    zc_intrinsics in;
    unsigned mask = 0;
    zc_table_channel_spec ch[3] = {
        {"fx", ZC_TABLE_SPACE_LOG, node_data[0], NULL},
        {"a1", ZC_TABLE_SPACE_VALUE, node_data[1], NULL},
        {"temperature", ZC_TABLE_SPACE_VALUE, node_data[2], NULL},
    };
    sample(log_fx, zoom_axis, NZ, focus_axis, NF, node_data[0]);
    sample(bilinear, zoom_axis, NZ, focus_axis, NF, node_data[1]);
    sample(smooth, zoom_axis, NZ, focus_axis, NF, node_data[2]);
    encode_open(&t, ch, 3, NZ, NF, zoom_axis, focus_axis);
    assert_int_equal(zc_table_lookup(&t, 10, 5, &in), ZC_OK);
    const double fx = exp(7 + 0.06 * 10 - 0.01 * 5);
    assert_true(fabs((double)in.fx - fx) / fx < 100 * REAL_EPS);
    assert_true(in.fy == in.fx);                            /* no fy channel: square pixels */
    assert_true(fabs((double)in.x0 - 383.5) < 1e-12);       /* image centre (768 - 1) / 2 */
    assert_true(fabs((double)in.y0 - 287.5) < 1e-12);
    assert_true(fabs((double)in.a1 - (3 + 5 - 1.25 + 6.25)) < 100 * REAL_EPS);
    assert_true(in.a2 == 0 && in.a3 == 0 && in.p1 == 0 && in.p2 == 0 && in.p3 == 0);
    assert_true(in.r0 == 200);
    assert_int_equal(zc_table_lookup_fields(&t, &mask), ZC_OK);
    assert_int_equal(mask, ZC_TABLE_FIELD_BIT(ZC_TABLE_FIELD_FX) | ZC_TABLE_FIELD_BIT(ZC_TABLE_FIELD_A1));
    assert_int_equal(zc_table_lookup(&t, 40, 5, &in), ZC_WARN_CLAMPED);
    assert_int_equal(zc_table_lookup(&t, (zc_real)NAN, 5, &in), ZC_ERR_INVAL);

    /* eval_all equals eval channel by channel; too small an output array is refused. */
    zc_real all[3], one;
    assert_int_equal(zc_table_eval_all(&t, 13.25, 17.5, all, 3), ZC_OK);
    for (int c = 0; c < 3; c++) {
        assert_int_equal(zc_table_eval(&t, c, 13.25, 17.5, &one), ZC_OK);
        assert_true(one == all[c]);
    }
    assert_int_equal(zc_table_eval_all(&t, 13.25, 17.5, all, 2), ZC_ERR_NOSPACE);

    /* Channel directory. */
    int idx = -1, has_sigma = -1;
    const char *name = NULL;
    zc_table_space space;
    assert_int_equal(zc_table_channel(&t, "temperature", &idx), ZC_OK);
    assert_int_equal(idx, 2);
    assert_int_equal(zc_table_channel(&t, "temp", &idx), ZC_ERR_CHANNEL);
    assert_int_equal(zc_table_channel_info(&t, 0, &name, &space, &has_sigma), ZC_OK);
    assert_string_equal(name, "fx");
    assert_int_equal(space, ZC_TABLE_SPACE_LOG);
    assert_int_equal(has_sigma, 0);
    assert_int_equal(zc_table_channel_info(&t, 3, &name, NULL, NULL), ZC_ERR_CHANNEL);
    const char *prov;
    size_t prov_len;
    assert_int_equal(zc_table_provenance(&t, &prov, &prov_len), ZC_OK);
    assert_string_equal(prov, "test_table");
    assert_int_equal(prov_len, 10);
    const double *za, *fa;
    size_t nz, nf;
    assert_int_equal(zc_table_axes(&t, &za, &nz, &fa, &nf), ZC_OK);
    assert_int_equal(nz, NZ);
    assert_int_equal(nf, NF);
    assert_true(za[8] == 32 && fa[5] == 19);
}

static void put_u32(unsigned char *p, uint32_t v);

static void negative(double z, double f, double o[4])
{
    bilinear(z, f, o);
    for (int i = 0; i < 4; i++)
        o[i] = -o[i];
}

static void lookup_without_focal_length_or_centre_is_an_error(void **state)
{
    (void)state;
    zc_table t;
    zc_intrinsics in;
    size_t size;
    one_channel(&t, bilinear, "a1");
    assert_int_equal(zc_table_lookup(&t, 10, 5, &in), ZC_ERR_CHANNEL);
    /* A value-space channel fx interpolating to <= 0 fails zc_intrinsics_check. */
    one_channel(&t, negative, "fx");
    assert_int_equal(zc_table_lookup(&t, 10, 5, &in), ZC_ERR_VALUE);
    /* fx, but no x0/y0 channel and an unknown image size: no principal point to default to. */
    size = one_channel(&t, bilinear, "fx");
    assert_int_equal(zc_table_lookup(&t, 10, 5, &in), ZC_OK);
    memset(image.bytes + 48, 0, 8); /* image width 0 */
    put_u32(image.bytes + size - 8, zc_crc32(0, image.bytes, size - 8));
    assert_int_equal(zc_table_open(&t, image.bytes, size), ZC_OK);
    assert_int_equal(zc_table_lookup(&t, 10, 5, &in), ZC_ERR_CHANNEL);
}

static void sigma_is_bilinear_in_the_node_sigmas(void **state)
{
    (void)state;
    zc_table t;
    zc_real s;
    for (int i = 0; i < NZ; i++)
        for (int j = 0; j < NF; j++)
            sigma_data[i * NF + j] = 1 + 0.1 * zoom_axis[i] + 0.2 * focus_axis[j] +
                                     0.01 * zoom_axis[i] * focus_axis[j];
    zc_table_channel_spec ch[2] = {
        {"fx", ZC_TABLE_SPACE_LOG, node_data[0], NULL},
        {"fy", ZC_TABLE_SPACE_LOG, node_data[1], sigma_data},
    };
    sample(log_fx, zoom_axis, NZ, focus_axis, NF, node_data[0]);
    sample(log_fx, zoom_axis, NZ, focus_axis, NF, node_data[1]);
    encode_open(&t, ch, 2, NZ, NF, zoom_axis, focus_axis);
    assert_int_equal(zc_table_sigma(&t, 1, 13, 17, &s), ZC_OK);
    assert_true(fabs((double)s - (1 + 1.3 + 3.4 + 0.01 * 13 * 17)) < 100 * REAL_EPS);
    assert_int_equal(zc_table_sigma(&t, 1, 0, 17, &s), ZC_WARN_CLAMPED);
    assert_true(fabs((double)s - (1 + 0.1 + 3.4 + 0.01 * 17)) < 100 * REAL_EPS);
    assert_int_equal(zc_table_sigma(&t, 0, 13, 17, &s), ZC_ERR_NOSIGMA);
    assert_int_equal(zc_table_sigma(&t, 2, 13, 17, &s), ZC_ERR_CHANNEL);
    int has_sigma = 0;
    assert_int_equal(zc_table_channel_info(&t, 1, NULL, NULL, &has_sigma), ZC_OK);
    assert_int_equal(has_sigma, 1);
}

/* ---------------------------------------------------------------- malformed images */

static void put_u32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static void put_f64(unsigned char *p, double v)
{
    memcpy(p, &v, 8); /* the test host is little-endian (checked in main) */
}

/* Recomputes the CRC so that a mutation reaches the checks behind it. */
static void fix_crc(unsigned char *b, size_t size)
{
    put_u32(b + size - 8, zc_crc32(0, b, size - 8));
}

/* A 3 x 2 table with 2 channels (one with sigma); returns its size. */
static size_t small_table(void)
{
    static const double za[3] = {0, 10, 30}, fa[2] = {5, 6};
    zc_table t;
    zc_table_channel_spec ch[2] = {
        {"fx", ZC_TABLE_SPACE_LOG, node_data[0], NULL},
        {"k", ZC_TABLE_SPACE_VALUE, node_data[1], sigma_data},
    };
    sample(log_fx, za, 3, fa, 2, node_data[0]);
    sample(bilinear, za, 3, fa, 2, node_data[1]);
    for (int i = 0; i < 6; i++)
        sigma_data[i] = 0.5;
    return encode_open(&t, ch, 2, 3, 2, za, fa);
}

/* Offsets in small_table(): 72 header, zoom 72..96, focus 96..112, descriptors 112..160,
   nodes 160..544, sigma 544..592, provenance 592..608 ("test_table" + NUL + pad), crc 608. */
enum { ST_FOCUS = 96, ST_DESC = 112, ST_NODES = 160, ST_SIGMA = 544, ST_PROV = 592, ST_SIZE = 616 };

static int open_mutated(size_t size)
{
    zc_table t;
    return zc_table_open(&t, image.bytes, size);
}

static void every_malformed_table_has_its_own_error(void **state)
{
    (void)state;
    static unsigned char pristine[ST_SIZE];
    zc_table t;
    size_t size = small_table();
    unsigned char *b = image.bytes;
    assert_int_equal(size, ST_SIZE);
    memcpy(pristine, b, size);
#define RESET() memcpy(b, pristine, size)

    assert_int_equal(zc_table_open(NULL, b, size), ZC_ERR_INVAL);
    assert_int_equal(zc_table_open(&t, NULL, size), ZC_ERR_INVAL);
    memmove(b + 4, b, size); /* misaligned copy */
    assert_int_equal(zc_table_open(&t, b + 4, size), ZC_ERR_ALIGN);
    RESET();
    assert_int_equal(open_mutated(71), ZC_ERR_TRUNCATED);
    assert_int_equal(open_mutated(size - 1), ZC_ERR_TRUNCATED);
    assert_int_equal(open_mutated(size + 100), ZC_OK); /* trailing bytes ignored */
    b[3] ^= 1;
    assert_int_equal(open_mutated(size), ZC_ERR_MAGIC);
    RESET();
    put_u32(b + 8, 3);
    assert_int_equal(open_mutated(size), ZC_ERR_VERSION);
    RESET();
    put_u32(b + 8, 0);
    assert_int_equal(open_mutated(size), ZC_ERR_VERSION);
    RESET();
    for (int i = 0; i < 8; i++) /* 1.5 stored big-endian */
        b[40 + i] = pristine[47 - i];
    assert_int_equal(open_mutated(size), ZC_ERR_BYTEORDER);
    RESET();

    /* Sizes: each count, the reserved word, the padding, the total. */
    const struct {
        size_t off;
        uint32_t value;
    } size_cases[] = {
        {12, ST_SIZE + 8},   /* total size not the sum of the sections */
        {16, 0},             /* no zoom node */
        {20, 0},             /* no focus node */
        {24, 0},             /* no channel */
        {24, 65},            /* too many channels */
        {28, 3},             /* more sigma slots than channels */
        {32, 12},            /* provenance size not a multiple of 8 */
        {32, 0},             /* no provenance section */
        {36, 1},             /* reserved (v1) */
        {16, 0x40000000u},   /* counts whose sizes overflow */
        {ST_SIZE - 4, 1},    /* trailer padding */
    };
    for (size_t k = 0; k < sizeof size_cases / sizeof size_cases[0]; k++) {
        put_u32(b + size_cases[k].off, size_cases[k].value);
        assert_int_equal(open_mutated(size), ZC_ERR_SIZE);
        RESET();
    }
    put_u32(b + 16, 0xFFFFFFFFu);
    put_u32(b + 20, 0xFFFFFFFFu);
    put_u32(b + 28, 64);
    put_u32(b + 24, 64);
    assert_int_equal(open_mutated(size), ZC_ERR_SIZE);
    RESET();

    b[ST_NODES + 3] ^= 0x10;
    assert_int_equal(open_mutated(size), ZC_ERR_CRC);
    RESET();
    b[size - 8] ^= 1;
    assert_int_equal(open_mutated(size), ZC_ERR_CRC);
    RESET();

    /* Behind the CRC: mutate, then re-seal. */
    const struct {
        size_t off;
        double value;
        int expect;
    } real_cases[] = {
        {72 + 8, 0.0, ZC_ERR_AXIS},           /* zoom 0, 0, 30: not strictly increasing */
        {72 + 16, 5.0, ZC_ERR_AXIS},          /* zoom 0, 10, 5: decreasing */
        {ST_FOCUS, NAN, ZC_ERR_AXIS},         /* focus NaN */
        {ST_FOCUS + 8, INFINITY, ZC_ERR_AXIS},
        {64, 0.0, ZC_ERR_VALUE},              /* r0 = 0 */
        {64, NAN, ZC_ERR_VALUE},
        {48, -1.0, ZC_ERR_VALUE},             /* negative width */
        {ST_NODES + 8 * 17, NAN, ZC_ERR_VALUE},     /* a derivative */
        {ST_NODES + 8 * 40, INFINITY, ZC_ERR_VALUE},
        {ST_SIGMA + 8, -0.5, ZC_ERR_VALUE},   /* negative sigma */
        {ST_SIGMA, NAN, ZC_ERR_VALUE},
    };
    for (size_t k = 0; k < sizeof real_cases / sizeof real_cases[0]; k++) {
        put_f64(b + real_cases[k].off, real_cases[k].value);
        fix_crc(b, size);
        assert_int_equal(open_mutated(size), real_cases[k].expect);
        RESET();
    }
    /* Finite values, infinite step: -DBL_MAX, 0.9 DBL_MAX, DBL_MAX. */
    put_f64(b + 72, -DBL_MAX);
    put_f64(b + 80, 0.9 * DBL_MAX);
    put_f64(b + 88, DBL_MAX);
    fix_crc(b, size);
    assert_int_equal(open_mutated(size), ZC_ERR_AXIS);
    RESET();
    /* Provenance: not terminated, or garbage after the NUL. */
    memset(b + ST_PROV, 'x', 16);
    fix_crc(b, size);
    assert_int_equal(open_mutated(size), ZC_ERR_VALUE);
    RESET();
    b[ST_PROV + 15] = 'x';
    fix_crc(b, size);
    assert_int_equal(open_mutated(size), ZC_ERR_VALUE);
    RESET();

    /* Channels: names, spaces, sigma slots. */
    const struct {
        size_t off;
        const char *bytes;
        size_t n;
    } name_cases[] = {
        {ST_DESC, "\0", 1},                          /* empty name */
        {ST_DESC, "f-", 2},                          /* not [A-Za-z0-9_] */
        {ST_DESC, "fx\0z", 4},                       /* not NUL-padded */
        {ST_DESC, "abcdefghijklmnop", 16},           /* no NUL in 16 bytes */
        {ST_DESC + 24, "fx", 2},                     /* duplicate (k -> fx) */
        {ST_DESC + 16, "\2\0\0\0", 4},               /* unknown space */
        {ST_DESC + 24 + 20, "\1\0\0\0", 4},          /* sigma slot 1, expected 0 */
        {ST_DESC + 20, "\0\0\0\0", 4},               /* two channels claim slot 0 */
    };
    for (size_t k = 0; k < sizeof name_cases / sizeof name_cases[0]; k++) {
        memcpy(b + name_cases[k].off, name_cases[k].bytes, name_cases[k].n);
        fix_crc(b, size);
        assert_int_equal(open_mutated(size), ZC_ERR_CHANNEL);
        RESET();
    }
    /* A channel without sigma while the header counts one. */
    put_u32(b + ST_DESC + 24 + 20, ZC_TABLE_NO_SIGMA);
    fix_crc(b, size);
    assert_int_equal(open_mutated(size), ZC_ERR_CHANNEL);
    RESET();
    assert_int_equal(open_mutated(size), ZC_OK);
#undef RESET
}

static void encode_refuses_what_would_not_open(void **state)
{
    (void)state;
    const double za[2] = {0, 1}, bad[2] = {1, 1}, fa[1] = {0};
    double nodes[2 * 4] = {1, 0, 0, 0, 2, 0, 0, 0};
    zc_table_channel_spec ch = {"fx", ZC_TABLE_SPACE_VALUE, nodes, NULL};
    zc_table_spec spec = {2, 1, za, fa, 1, &ch, 640, 480, 200, NULL};
    size_t size = 0;
    assert_int_equal(zc_table_encode(&spec, NULL, 0, &size), ZC_OK);
    assert_int_equal(size, 72 + 16 + 8 + 24 + 64 + 8 + 8);
    assert_int_equal(zc_table_encode(&spec, image.bytes, size - 1, &size), ZC_ERR_NOSPACE);
    assert_int_equal(zc_table_encode(&spec, image.bytes + 4, IMAGE_CAP - 8, &size), ZC_ERR_ALIGN);
    spec.zoom = bad;
    assert_int_equal(zc_table_encode(&spec, image.bytes, IMAGE_CAP, &size), ZC_ERR_AXIS);
    spec.zoom = za;
    ch.name = "a_name_too_long_";
    assert_int_equal(zc_table_encode(&spec, image.bytes, IMAGE_CAP, &size), ZC_ERR_CHANNEL);
    ch.name = "fx";
    spec.r0 = -1;
    assert_int_equal(zc_table_encode(&spec, image.bytes, IMAGE_CAP, &size), ZC_ERR_VALUE);
    spec.r0 = 200;
    spec.n_channels = 0;
    assert_int_equal(zc_table_encode(&spec, image.bytes, IMAGE_CAP, &size), ZC_ERR_SIZE);
    assert_int_equal(zc_table_encode(NULL, image.bytes, IMAGE_CAP, &size), ZC_ERR_INVAL);
}

/* A v2 image by hand (tables/FORMAT.md): the v1 image of `spec` with `n_err` estimate slots
   (the channel count, or a wrong count for the refusal test) of values e[slot][node] inserted
   before the provenance, version 2 and the count at offset 36, the CRC recomputed. */
static size_t encode_v2(const zc_table_spec *spec, const double *const *e, uint32_t n_err,
                        uint32_t count_field)
{
    static unsigned char v1[IMAGE_CAP] __attribute__((aligned(8)));
    zc_table t;
    size_t size = 0, at, npc, out;
    uint32_t k;
    assert_int_equal(zc_table_encode(spec, v1, sizeof v1, &size), ZC_OK);
    assert_int_equal(zc_table_open(&t, v1, size), ZC_OK);
    npc = (size_t)t.n_zoom * t.n_focus;
    at = (size_t)((const unsigned char *)t.provenance - v1);
    memcpy(image.bytes, v1, at);
    for (k = 0; k < n_err; k++)
        memcpy(image.bytes + at + k * npc * 8, e[k], npc * 8); /* little-endian host */
    out = at + n_err * npc * 8;
    memcpy(image.bytes + out, v1 + at, size - 8 - at);
    out += size - 8 - at;
    memset(image.bytes + out, 0, 8);
    out += 8;
    put_u32(image.bytes + 8, 2);
    put_u32(image.bytes + 12, (uint32_t)out);
    put_u32(image.bytes + 36, count_field);
    put_u32(image.bytes + out - 8, zc_crc32(0, image.bytes, out - 8));
    return out;
}

/* Version 2: interpolation-error estimates per channel and node, read by
   zc_table_interp_error (bilinear, like the sigmas); version 1 images still open and answer
   ZC_ERR_NOSIGMA; a v2 count that is neither 0 nor the channel count is refused. */
static void version_2_holds_interpolation_errors_and_version_1_still_opens(void **state)
{
    (void)state;
    static double e0[NZ * NF], e1[NZ * NF], sg[NZ * NF];
    const double *errs[2] = {e0, e1};
    zc_table_channel_spec ch[2] = {{"fx", ZC_TABLE_SPACE_VALUE, node_data[0], NULL},
                                   {"g", ZC_TABLE_SPACE_VALUE, node_data[1], sg}};
    zc_table_spec spec;
    zc_table t;
    zc_real v;
    size_t size = 0;
    int i, j;
    sample(smooth, zoom_axis, NZ, focus_axis, NF, node_data[0]);
    for (i = 0; i < NZ * NF * 4; i++)
        node_data[0][i] = node_data[0][i] * 0.01 + (i % 4 == 0 ? 1000 : 0); /* fx > 0 */
    sample(smooth, zoom_axis, NZ, focus_axis, NF, node_data[1]);
    for (i = 0; i < NZ; i++)
        for (j = 0; j < NF; j++) {
            e0[i * NF + j] = 0.5 * i;
            e1[i * NF + j] = 2.0 * j;
            sg[i * NF + j] = 7;
        }
    memset(&spec, 0, sizeof spec);
    spec.n_zoom = NZ;
    spec.n_focus = NF;
    spec.zoom = zoom_axis;
    spec.focus = focus_axis;
    spec.n_channels = 2;
    spec.channels = ch;
    spec.r0 = 200;
    size = encode_v2(&spec, errs, 2, 2);
    assert_int_equal(zc_table_open(&t, image.bytes, size), ZC_OK);
    assert_int_equal(t.n_interp, 2);
    assert_int_equal(t.n_sigma, 1);
    /* Nodes exactly; between them bilinear; the sigma slot is unaffected. */
    assert_int_equal(zc_table_interp_error(&t, 0, (zc_real)zoom_axis[3], (zc_real)focus_axis[2], &v), ZC_OK);
    assert_true(fabs((double)v - 1.5) < 1e-6);
    assert_int_equal(zc_table_interp_error(&t, 1, (zc_real)zoom_axis[3],
                                           (zc_real)(0.25 * focus_axis[2] + 0.75 * focus_axis[3]), &v),
                     ZC_OK);
    assert_true(fabs((double)v - 5.5) < 1e-5);
    assert_int_equal(zc_table_sigma(&t, 1, (zc_real)zoom_axis[3], (zc_real)focus_axis[2], &v), ZC_OK);
    assert_true(fabs((double)v - 7) < 1e-6);
    assert_int_equal(zc_table_interp_error(&t, 2, 0, 0, &v), ZC_ERR_CHANNEL);
    assert_int_equal(zc_table_interp_error(&t, 0, 0, 0, NULL), ZC_ERR_INVAL);
    assert_int_equal(zc_table_interp_error(&t, 0, (zc_real)(zoom_axis[NZ - 1] + 5), 0, &v),
                     ZC_WARN_CLAMPED);
    /* A count other than 0 or the channel count; a count in a v1 image; a negative estimate. */
    size = encode_v2(&spec, errs, 1, 1);
    assert_int_equal(zc_table_open(&t, image.bytes, size), ZC_ERR_SIZE);
    size = encode_v2(&spec, errs, 2, 2);
    put_u32(image.bytes + 8, 1);
    put_u32(image.bytes + size - 8, zc_crc32(0, image.bytes, size - 8));
    assert_int_equal(zc_table_open(&t, image.bytes, size), ZC_ERR_SIZE);
    e1[5] = -1;
    size = encode_v2(&spec, errs, 2, 2);
    assert_int_equal(zc_table_open(&t, image.bytes, size), ZC_ERR_VALUE);
    e1[5] = 0;
    /* Version 1, as zc_table_encode writes it: no estimates. */
    assert_int_equal(zc_table_encode(&spec, image.bytes, sizeof image.bytes, &size), ZC_OK);
    assert_int_equal(image.bytes[8], 1);
    assert_int_equal(zc_table_open(&t, image.bytes, size), ZC_OK);
    assert_int_equal(t.n_interp, 0);
    assert_int_equal(zc_table_interp_error(&t, 0, 0, 0, &v), ZC_ERR_NOSIGMA);
    assert_int_equal(zc_table_sigma(&t, 1, (zc_real)zoom_axis[3], (zc_real)focus_axis[2], &v), ZC_OK);
}

static void crc32_matches_the_standard_check_value(void **state)
{
    (void)state;
    /* The CRC-32/ISO-HDLC check value of "123456789". */
    assert_int_equal(zc_crc32(0, "123456789", 9), 0xCBF43926u);
    assert_int_equal(zc_crc32(zc_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);
    assert_int_equal(zc_crc32(0, NULL, 0), 0);
}

int main(void)
{
    const double one = 1.0;
    unsigned char first;
    memcpy(&first, &one, 1);
    if (first != 0) {
        print_message("test_table: the malformed-table cases assume a little-endian host\n");
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(nodes_are_reproduced_exactly),
        cmocka_unit_test(bilinear_function_is_reproduced),
        cmocka_unit_test(bicubic_function_with_exact_derivatives_is_reproduced),
        cmocka_unit_test(value_and_first_derivatives_are_continuous_across_cells),
        cmocka_unit_test(outside_the_axes_clamps_to_the_edge_and_warns),
        cmocka_unit_test(one_focus_column_is_a_curve_over_zoom),
        cmocka_unit_test(one_zoom_row_and_a_single_node),
        cmocka_unit_test(long_axis_is_searched_correctly),
        cmocka_unit_test(lookup_fills_intrinsics_from_named_channels),
        cmocka_unit_test(lookup_without_focal_length_or_centre_is_an_error),
        cmocka_unit_test(sigma_is_bilinear_in_the_node_sigmas),
        cmocka_unit_test(every_malformed_table_has_its_own_error),
        cmocka_unit_test(encode_refuses_what_would_not_open),
        cmocka_unit_test(crc32_matches_the_standard_check_value),
        cmocka_unit_test(version_2_holds_interpolation_errors_and_version_1_still_opens),
    };
    return cmocka_run_group_tests_name("lib/table", tests, NULL, NULL);
}
