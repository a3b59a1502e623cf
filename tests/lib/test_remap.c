/*
 * Image undistortion (zoomcal/remap.h) against an exact per-pixel reference built from
 * zc_distort_point: source coordinates, 8- and 16-bit output, region of interest, another
 * output camera, the constant outside, band order, and every bad-input error.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <math.h>
#include "zoomcal/zoomcal.h"

/* A 640 x 480 lens: about 6 px radial and 1 px decentring displacement at the corners. */
static zc_intrinsics vga_lens(void)
{
    zc_intrinsics c = {322.5, 236.0, 800.0, 805.0, 200.0, -5e-3, 1e-4, -1e-5, 3e-6, -2e-6, 1e-7};
    return c;
}

/* The VGA lens with pincushion distortion (a1 > 0): its fold lies far outside the image. */
static zc_intrinsics pincushion_lens(void)
{
    zc_intrinsics c = {322.5, 236.0, 800.0, 805.0, 200.0, 1e-2, -1e-4, 0, 3e-6, -2e-6, 1e-7};
    return c;
}

/* Uniform in [0, 1) from a 32-bit LCG: reproducible random cases. */
static double uniform(uint32_t *seed)
{
    *seed = *seed * 1664525u + 1013904223u;
    return (double)(*seed >> 8) / 16777216.0;
}

/* A 1920 x 1080 lens with strong barrel distortion: about 21 px at the corners. */
static zc_intrinsics hd_lens(void)
{
    zc_intrinsics c = {955.3, 545.7, 1500.0, 1500.0, 600.0, -1e-2, 5e-4, -2e-5, 1e-6, -5e-7, 1e-8};
    return c;
}

static zc_remap_config config_for(zc_intrinsics cam, size_t w, size_t h, int format)
{
    zc_remap_config c;
    memset(&c, 0, sizeof c);
    c.src_cam = cam;
    c.dst_cam = cam;
    c.src_width = c.dst_width = c.roi_width = w;
    c.src_height = c.dst_height = c.roi_height = h;
    c.format = format;
    c.outside = 0;
    return c;
}

/*
 * Exact source position (o-xy) of output pixel (column i, row j) of the full output image,
 * written out from remap.h's definition rather than taken from the library's internals.
 * Returns 0 when the distortion cannot be inverted there.
 */
static int exact_source(const zc_remap_config *c, size_t i, size_t j, double *x, double *y)
{
    const double u = (double)i, v = (double)(c->dst_height - 1 - j);
    const double xu = c->src_cam.x0 + c->src_cam.fx / c->dst_cam.fx * (u - c->dst_cam.x0);
    const double yu = c->src_cam.y0 + c->src_cam.fy / c->dst_cam.fy * (v - c->dst_cam.y0);
    zc_real xo, yo;
    if (zc_distort_point(&c->src_cam, (zc_real)xu, (zc_real)yu, &xo, &yo) != ZC_OK)
        return 0;
    *x = xo;
    *y = yo;
    return 1;
}

/* ------------------------------------------------------------------ images */

/* Smooth synthetic scene, 0..255, largest gradient about 17 grey levels per pixel. */
static double scene(size_t i, size_t j)
{
    const double pi = 3.14159265358979;
    return 127.5 + 60 * sin(2 * pi * (double)i / 37) * cos(2 * pi * (double)j / 29) +
           40 * sin(2 * pi * (double)(i + 2 * j) / 113) + 20 * cos(2 * pi * (double)i / 301);
}

/* The scene as 8-bit, as 16-bit near the top of the range (65280 + scene: the same
   gradient, and sums near 65535 * 2^16 that must not overflow), or 16-bit full range. */
typedef enum { SCENE_U8, SCENE_U16_TOP, SCENE_U16_FULL } scene_kind;

static uint32_t *make_image(size_t w, size_t h, scene_kind kind)
{
    uint32_t *img = malloc(w * h * sizeof *img);
    size_t i, j;
    assert_non_null(img);
    for (j = 0; j < h; j++)
        for (i = 0; i < w; i++) {
            double v = scene(i, j);
            if (kind == SCENE_U16_TOP)
                v += 65280;
            else if (kind == SCENE_U16_FULL)
                v *= 257;
            img[j * w + i] = (uint32_t)floor(v + 0.5);
        }
    return img;
}

/* Pack values into a strided buffer of the given format; returns its size in bytes. */
static void *pack(const uint32_t *v, size_t w, size_t h, size_t stride, int format, size_t *size)
{
    unsigned char *buf = calloc(h, stride);
    size_t i, j;
    assert_non_null(buf);
    for (j = 0; j < h; j++)
        for (i = 0; i < w; i++) {
            if (format == ZC_PIXEL_U16)
                ((uint16_t *)(buf + j * stride))[i] = (uint16_t)v[j * w + i];
            else
                buf[j * stride + i] = (unsigned char)v[j * w + i];
        }
    *size = h * stride;
    return buf;
}

static uint32_t pixel_at(const void *buf, size_t stride, int format, size_t i, size_t j)
{
    const unsigned char *row = (const unsigned char *)buf + j * stride;
    return format == ZC_PIXEL_U16 ? ((const uint16_t *)row)[i] : row[i];
}

/* Source pixel (column ci, row cj) or the constant outside the image. */
static double tap(const zc_remap_config *c, const uint32_t *img, long ci, long cj)
{
    if (ci < 0 || cj < 0 || ci >= (long)c->src_width || cj >= (long)c->src_height)
        return c->outside;
    return img[(size_t)cj * c->src_width + (size_t)ci];
}

/* Exact reference: bilinear at the exact source position, rounded to nearest. */
static double reference_pixel(const zc_remap_config *c, const uint32_t *img, size_t i, size_t j,
                              int *defined)
{
    double x, y, col, row, fx, fy, top, bot;
    long ci, cj;
    *defined = exact_source(c, i, j, &x, &y);
    if (!*defined)
        return c->outside;
    col = x;
    row = (double)(c->src_height - 1) - y;
    ci = (long)floor(col);
    cj = (long)floor(row);
    fx = col - (double)ci;
    fy = row - (double)cj;
    top = tap(c, img, ci, cj) * (1 - fx) + tap(c, img, ci + 1, cj) * fx;
    bot = tap(c, img, ci, cj + 1) * (1 - fx) + tap(c, img, ci + 1, cj + 1) * fx;
    return floor(top * (1 - fy) + bot * fy + 0.5);
}

typedef struct comparison {
    size_t pixels, within_one, defined;
    double worst;
} comparison;

/*
 * Remap the whole region of interest in bands of `band` rows (the last one shorter) into
 * an output with a padded stride, check the padding untouched, and compare every pixel
 * with the exact reference.
 */
static comparison remap_and_compare(const zc_remap_config *c, const uint32_t *img, size_t band)
{
    const size_t bpp = c->format == ZC_PIXEL_U16 ? 2 : 1;
    const size_t src_stride = c->src_width * bpp + 6, dst_stride = c->roi_width * bpp + 4;
    size_t src_size, dst_size = dst_stride * c->roi_height, r, i, j;
    void *src = pack(img, c->src_width, c->src_height, src_stride, c->format, &src_size);
    unsigned char *dst = malloc(dst_size);
    void *work = malloc(zc_remap_work_size(c->roi_width));
    zc_remap plan;
    comparison cmp = {0, 0, 0, 0};
    assert_non_null(dst);
    assert_non_null(work);
    memset(dst, 0xa5, dst_size);
    assert_int_equal(zc_remap_init(&plan, c, work, zc_remap_work_size(c->roi_width)), ZC_OK);
    for (r = 0; r < c->roi_height; r += band) {
        const size_t n = r + band <= c->roi_height ? band : c->roi_height - r;
        assert_int_equal(zc_remap_rows(&plan, src, src_size, src_stride, r, n, dst + r * dst_stride,
                                       dst_size - r * dst_stride, dst_stride),
                         ZC_OK);
    }
    for (j = 0; j < c->roi_height; j++) {
        for (i = c->roi_width * bpp; i < dst_stride; i++)
            assert_int_equal(dst[j * dst_stride + i], 0xa5); /* padding not written */
        for (i = 0; i < c->roi_width; i++) {
            int defined;
            const double ref = reference_pixel(c, img, c->roi_col + i, c->roi_row + j, &defined);
            const double d = fabs((double)pixel_at(dst, dst_stride, c->format, i, j) - ref);
            cmp.pixels++;
            cmp.defined += (size_t)defined;
            cmp.within_one += d <= 1;
            if (d > cmp.worst)
                cmp.worst = d;
        }
    }
    free(src);
    free(dst);
    free(work);
    return cmp;
}

/*
 * The accuracy target: within 1 grey level of the exact reference on >= 99.9 % of
 * the pixels. With coordinates within 0.02 px and weights rounded to 1/256 px, the raw
 * difference is below gradient * 0.022 < 0.4 levels for this scene (gradient <= 17 levels
 * per pixel), so two roundings differ by at most 1; the worst case bound 2 allows for
 * the odd pixel on the image border where the constant blends in.
 */
static void assert_close_to_reference(comparison c)
{
    print_message("      %zu pixels, %.4f %% within 1 level, worst %.0f\n", c.pixels,
                  100.0 * (double)c.within_one / (double)c.pixels, c.worst);
    assert_true((double)c.within_one >= 0.999 * (double)c.pixels);
    assert_true(c.worst <= 2);
}

/* ------------------------------------------------------------------ coordinates */

/* Does bilinear sampling at o-xy (x, y) read any pixel of the source? */
static int samples_source(const zc_remap_config *c, double x, double y)
{
    return x > -1 && y > -1 && x < (double)c->src_width && y < (double)c->src_height;
}

/*
 * Largest distance between the positions the sampler uses and zc_distort_point's, over
 * every pixel of the region where the model is invertible (with `relevant_only`, only
 * where one of the two positions samples the source: elsewhere the output is the
 * constant either way).
 */
static double worst_coordinate_error_of(const zc_remap_config *c, unsigned *step,
                                        int relevant_only)
{
    zc_real *xy = malloc(2 * c->roi_width * sizeof *xy);
    void *work = malloc(zc_remap_work_size(c->roi_width));
    zc_remap plan;
    double worst = 0;
    size_t i, j;
    assert_non_null(xy);
    assert_non_null(work);
    assert_int_equal(zc_remap_init(&plan, c, work, zc_remap_work_size(c->roi_width)), ZC_OK);
    *step = plan.step;
    for (j = 0; j < c->roi_height; j++) {
        assert_int_equal(zc_remap_source_coords(&plan, j, xy, 2 * c->roi_width), ZC_OK);
        for (i = 0; i < c->roi_width; i++) {
            double x, y;
            if (exact_source(c, c->roi_col + i, c->roi_row + j, &x, &y) &&
                (!relevant_only || samples_source(c, x, y) ||
                 samples_source(c, xy[2 * i], xy[2 * i + 1]))) {
                const double e = hypot(xy[2 * i] - x, xy[2 * i + 1] - y);
                if (e > worst)
                    worst = e;
            }
        }
    }
    free(xy);
    free(work);
    return worst;
}

static double worst_coordinate_error(const zc_remap_config *c, unsigned *step)
{
    return worst_coordinate_error_of(c, step, 0);
}

/* Measure and print the worst coordinate error of a configuration; assert the 0.02 px
   target and that the grid stays coarse (not per-pixel in disguise). */
static void assert_coordinates_within_0_02_px(const zc_remap_config *c, const char *what,
                                              unsigned min_step)
{
    unsigned step;
    const double e = worst_coordinate_error(c, &step);
    print_message("      %s: grid step %u, worst coordinate error %.5f px\n", what, step, e);
    assert_true(e <= 0.02);
    assert_true(step >= min_step);
}

static void coordinates_within_0_02_px_vga(void **state)
{
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
    (void)state;
    assert_coordinates_within_0_02_px(&c, "640x480", 16);
}

static void coordinates_within_0_02_px_hd_strong_barrel(void **state)
{
    zc_remap_config c = config_for(hd_lens(), 1920, 1080, ZC_PIXEL_U8);
    (void)state;
    assert_coordinates_within_0_02_px(&c, "1920x1080", 16);
}

static void coordinates_within_0_02_px_wider_output_camera(void **state)
{
    zc_remap_config c = config_for(hd_lens(), 1920, 1080, ZC_PIXEL_U8);
    (void)state;
    c.dst_cam.fx = c.dst_cam.fy = 1100; /* wider field than the source: corners fall outside */
    c.dst_cam.x0 = 959.5;
    c.dst_cam.y0 = 539.5;
    assert_coordinates_within_0_02_px(&c, "1920x1080, output f 1100", 16);
}

/* The probe tolerance leaves room for the error between probe points: output cameras with
   random focal lengths (0.6 .. 1.6 x the lens's, slightly anisotropic), centres and region
   sizes, for the three lenses, every one within 0.02 px wherever it matters. */
static void coordinates_within_0_02_px_random_output_cameras(void **state)
{
    const zc_intrinsics lenses[3] = {vga_lens(), hd_lens(), pincushion_lens()};
    uint32_t seed = 12345;
    double worst = 0;
    int k;
    (void)state;
    for (k = 0; k < 24; k++) {
        const zc_intrinsics cam = lenses[k % 3];
        const size_t w = k % 3 == 1 ? 1920 : 640, h = k % 3 == 1 ? 1080 : 480;
        zc_remap_config c = config_for(cam, w, h, ZC_PIXEL_U8);
        unsigned step;
        double e;
        c.dst_width = c.roi_width = 40 + (size_t)(uniform(&seed) * (double)(w / 2 - 40));
        c.dst_height = c.roi_height = 30 + (size_t)(uniform(&seed) * (double)(h / 2 - 30));
        c.dst_cam.fx = cam.fx * (0.6 + uniform(&seed));
        c.dst_cam.fy = c.dst_cam.fx * (0.97 + 0.06 * uniform(&seed));
        c.dst_cam.x0 = uniform(&seed) * (double)c.dst_width;
        c.dst_cam.y0 = uniform(&seed) * (double)c.dst_height;
        e = worst_coordinate_error_of(&c, &step, 1);
        if (e > worst)
            worst = e;
        assert_true(e <= 0.02);
    }
    print_message("      24 random output cameras: worst coordinate error %.5f px\n", worst);
}

/* ------------------------------------------------------------------ images */

static void u8_image_matches_exact_reference(void **state)
{
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
    uint32_t *img = make_image(640, 480, SCENE_U8);
    (void)state;
    c.outside = 17;
    assert_close_to_reference(remap_and_compare(&c, img, 7)); /* bands straddle grid cells */
    free(img);
}

static void u16_image_matches_exact_reference(void **state)
{
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U16);
    uint32_t *img = make_image(640, 480, SCENE_U16_TOP);
    (void)state;
    c.outside = 65535;
    assert_close_to_reference(remap_and_compare(&c, img, 64));
    free(img);
}

static void u16_full_range_matches_reference_at_scale(void **state)
{
    /* The scene stretched by 257 to 0..65535: the same accuracy at 257 x the scale. */
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U16);
    uint32_t *img = make_image(640, 480, SCENE_U16_FULL);
    comparison cmp;
    (void)state;
    cmp = remap_and_compare(&c, img, 480);
    print_message("      16-bit full range: worst %.0f levels (scale 257)\n", cmp.worst);
    assert_true(cmp.worst <= 2 * 257);
    free(img);
}

static void u16_flat_bright_image_exact(void **state)
{
    /* A constant 65535 image with 65535 outside must come out 65535 everywhere. */
    zc_remap_config c = config_for(vga_lens(), 160, 120, ZC_PIXEL_U16);
    uint32_t *img = malloc(160 * 120 * sizeof *img);
    size_t i;
    comparison cmp;
    (void)state;
    assert_non_null(img);
    for (i = 0; i < 160 * 120; i++)
        img[i] = 65535;
    c.outside = 65535;
    cmp = remap_and_compare(&c, img, 5);
    assert_true(cmp.worst == 0);
    free(img);
}

static void roi_matches_exact_reference(void **state)
{
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
    uint32_t *img = make_image(640, 480, SCENE_U8);
    (void)state;
    c.roi_col = 101;
    c.roi_row = 37;
    c.roi_width = 203;
    c.roi_height = 150;
    assert_close_to_reference(remap_and_compare(&c, img, 150));
    free(img);
}

static void other_output_camera_and_constant_outside(void **state)
{
    /* Output 800 x 600 with a shorter focal length and shifted centre: the source covers
       only part of it. Pixels whose exact source position is more than 1 px outside the
       image must equal the constant exactly; all must match the reference. */
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
    uint32_t *img = make_image(640, 480, SCENE_U8);
    const size_t stride = 640 + 2;
    size_t src_size, i, j, outside = 0;
    void *src = pack(img, 640, 480, stride, ZC_PIXEL_U8, &src_size);
    unsigned char *dst = malloc(800 * 600);
    void *work = malloc(zc_remap_work_size(800));
    zc_remap plan;
    (void)state;
    assert_non_null(dst);
    assert_non_null(work);
    c.dst_width = c.roi_width = 800;
    c.dst_height = c.roi_height = 600;
    c.dst_cam.fx = c.dst_cam.fy = 600;
    c.dst_cam.x0 = 420;
    c.dst_cam.y0 = 280;
    c.outside = 200;
    assert_close_to_reference(remap_and_compare(&c, img, 33));
    assert_int_equal(zc_remap_init(&plan, &c, work, zc_remap_work_size(800)), ZC_OK);
    assert_int_equal(zc_remap_rows(&plan, src, src_size, stride, 0, 600, dst, 800 * 600, 800), ZC_OK);
    for (j = 0; j < 600; j++)
        for (i = 0; i < 800; i++) {
            double x, y;
            if (exact_source(&c, i, j, &x, &y) && (x < -1 || y < -1 || x > 640 || y > 480)) {
                assert_int_equal(dst[j * 800 + i], 200);
                outside++;
            }
        }
    assert_true(outside > 800 * 600 / 10); /* the case really exercises the outside */
    free(src);
    free(dst);
    free(work);
    free(img);
}

static void fold_in_view_is_constant_beyond_and_accurate_before(void **state)
{
    /* Pincushion lens (a1 > 0) seen through a much wider output camera: beyond an ideal
       radius of about 560 px the lens folds (no observed point maps there), so part of the
       output has no source at all. Those pixels must be the constant, the rest match the
       reference, and positions be within 0.02 px wherever they sample the source (near
       the fold the inverse is steep, so the grid gets finer there: printed). */
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
    uint32_t *img = make_image(640, 480, SCENE_U8);
    uint64_t work[1024];
    zc_remap plan;
    double x, y;
    (void)state;
    assert_true(zc_remap_work_size(640) <= sizeof work);
    c.src_cam.a1 = 0.02;
    c.src_cam.a2 = c.src_cam.a3 = 0;
    c.dst_cam.fx = c.dst_cam.fy = 330;
    c.outside = 99;
    assert_false(exact_source(&c, 0, 0, &x, &y)); /* the corner is beyond the fold */
    assert_true(exact_source(&c, 320, 240, &x, &y));
    assert_close_to_reference(remap_and_compare(&c, img, 16));
    assert_int_equal(zc_remap_init(&plan, &c, work, sizeof work), ZC_OK);
    {
        unsigned step;
        const double e = worst_coordinate_error_of(&c, &step, 1);
        print_message("      fold in view: grid step %u, worst error where it matters %.5f px\n",
                      step, e);
        assert_true(e <= 0.02);
    }
    free(img);
}

static void strong_pincushion_with_fold_in_view_within_0_02_px(void **state)
{
    /* Pincushion lenses (a1 0.015 .. 0.04) through output cameras 1.4 .. 3.2 x wider: the
       fold lies a few cells beyond the source's corners, where every higher term of the
       inverse grows as fast as the third and the third-difference bound alone is not
       enough: before check_cells the fourth case was off by 0.030 px (and a sweep of 104
       such set-ups by up to 0.031 px; now 0.0177 px). Positions within 0.02 px wherever
       they sample the source, at whatever step the probe picks. */
    static const double cases[][2] = {{0.015, 250}, {0.02, 250}, {0.03, 500},
                                      {0.035, 300}, {0.04, 250}, {0.04, 300}};
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
        unsigned step;
        double e;
        c.src_cam.a1 = cases[i][0];
        c.src_cam.a2 = c.src_cam.a3 = 0;
        c.dst_cam = c.src_cam;
        c.dst_cam.fx = cases[i][1];
        c.dst_cam.fy = cases[i][1] * 1.006;
        e = worst_coordinate_error_of(&c, &step, 1);
        print_message("      a1 %.3f, output f %.0f: grid step %u, worst error where it matters "
                      "%.5f px\n",
                      cases[i][0], cases[i][1], step, e);
        assert_true(e <= 0.02);
    }
}

static void small_sources_seen_by_much_wider_cameras_match_reference(void **state)
{
    /* Sources 38 .. 58 px in one dimension through output cameras 3.5 .. 14 x wider than
       the lens (from a random sweep of 2000 set-ups): at steps 32 and 64 such a region is
       one or two cells, all edge cells whose curvature is extrapolated from one side, and
       139 .. 644 pixels were up to 215 levels off before zc_remap_init required 4 cells
       across and down. Now the reference everywhere. */
    static const struct {
        zc_intrinsics cam;
        double x0, y0, fx, fy;
        size_t w, h;
    } cases[] = {
        {{30.6898, 18.4973, 62.8737, 72.3171, 26.0283, -0.0143006, 1e-4, -1e-5, 3.33946e-05,
          -2.22631e-05, 1.23911e-05}, 22.4713, 18.6461, 4.5761, 5.3012, 61, 38},
        {{96.2271, 22.1643, 185.1499, 196.9501, 47.8199, 0.00214442, 0, 0, 1.2262e-05,
          -8.17466e-06, 1.67063e-06}, 31.9807, 21.4435, 42.8727, 46.3934, 190, 47},
        {{28.1887, 110.0592, 227.2895, 231.3609, 57.7682, 0.00192409, 0, 0, 1.04382e-05,
          -6.95882e-06, 1.21063e-06}, 21.2504, 172.4372, 33.9456, 34.8809, 56, 223},
        {{31.2943, 23.6077, 70.4932, 75.7567, 14.8531, -0.00955017, 1e-4, -1e-5, 3.18784e-05,
          -2.12523e-05, 1.12915e-05}, 30.8791, 40.9389, 20.0505, 21.1432, 58, 48},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        zc_remap_config c = config_for(cases[i].cam, cases[i].w, cases[i].h, ZC_PIXEL_U8);
        uint32_t *img = make_image(cases[i].w, cases[i].h, SCENE_U8);
        c.dst_cam.x0 = cases[i].x0;
        c.dst_cam.y0 = cases[i].y0;
        c.dst_cam.fx = cases[i].fx;
        c.dst_cam.fy = cases[i].fy;
        assert_close_to_reference(remap_and_compare(&c, img, 7));
        free(img);
    }
}

static void tiny_images_and_extreme_output_cameras(void **state)
{
    /* 1 x 1 .. 3 x 2 sources and regions (a single grid cell, nodes beyond the image):
       still the reference; an output camera 1600 x wider than the lens: the nodes'
       sources are far outside the image, a few pixels near the centre sample it through
       cells the grid cannot represent (rendered per pixel), the rest is the constant,
       all without reading outside any buffer (ASan run). */
    static const size_t sizes[][2] = {{1, 1}, {2, 1}, {1, 3}, {3, 2}, {17, 1}, {1, 17}};
    size_t i;
    (void)state;
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        zc_intrinsics cam = vga_lens();
        zc_remap_config c;
        uint32_t *img = make_image(sizes[i][0], sizes[i][1], SCENE_U8);
        comparison cmp;
        cam.x0 = (double)(sizes[i][0] - 1) / 2 + 0.3;
        cam.y0 = (double)(sizes[i][1] - 1) / 2 - 0.2;
        c = config_for(cam, sizes[i][0], sizes[i][1], ZC_PIXEL_U8);
        c.outside = 50;
        cmp = remap_and_compare(&c, img, 1);
        assert_true(cmp.worst <= 1);
        free(img);
    }
    {
        zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U16);
        uint32_t *img = make_image(640, 480, SCENE_U16_TOP);
        c.dst_cam.fx = c.dst_cam.fy = 0.5; /* 1600 x wider than the lens */
        c.outside = 4321;
        assert_close_to_reference(remap_and_compare(&c, img, 100));
        free(img);
    }
}

static void steep_cells_exact_at_every_output_scale(void **state)
{
    /* Output cameras 9 to 1600 times wider than the lens, centred off the source's centre
       and off the probed cells: near the output's centre a grid cell spans far more than
       the source, so the grid cannot represent it. Those cells must still match the exact
       reference (rendered per pixel), for a barrel lens (no fold) and a pincushion lens
       whose fold is in view; every case really samples the source somewhere. */
    static const double f_out[] = {0.5, 2.3, 7, 25, 90};
    size_t lens, k;
    (void)state;
    for (lens = 0; lens < 2; lens++)
        for (k = 0; k < sizeof f_out / sizeof f_out[0]; k++) {
            zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U16);
            uint32_t *img = make_image(640, 480, SCENE_U16_TOP);
            size_t i, j, sampling = 0;
            unsigned step;
            double e;
            if (lens == 1) {
                c.src_cam.a1 = 0.02;
                c.src_cam.a2 = c.src_cam.a3 = 0;
            }
            c.dst_width = c.roi_width = 320;
            c.dst_height = c.roi_height = 240;
            c.dst_cam.fx = c.dst_cam.fy = f_out[k];
            c.dst_cam.x0 = 141.1;
            c.dst_cam.y0 = 97.9;
            c.outside = 65300; /* in the scene's range: the border blends at <= 255 levels/px */
            for (j = 0; j < 240; j++)
                for (i = 0; i < 320; i++) {
                    double x, y;
                    sampling += exact_source(&c, i, j, &x, &y) && samples_source(&c, x, y);
                }
            print_message("      %s lens, output f %.1f: %zu pixels sample the source\n",
                          lens ? "pincushion" : "barrel", f_out[k], sampling);
            assert_true(sampling > 0);
            assert_close_to_reference(remap_and_compare(&c, img, 13));
            e = worst_coordinate_error_of(&c, &step, 1);
            print_message("      grid step %u, worst coordinate error where it matters %.5f px\n",
                          step, e);
            assert_true(e <= 0.02);
            free(img);
        }
}

/*
 * Edge cells of a coarse grid, where no third difference bounds the interpolation: output
 * cameras 8 times wider than the lens that see the source only in a corner strip of a
 * 64 px cell (cases found by a random sweep). Before the one-sided second-difference check
 * (curvature in remap.c) and the probe of the region's first row and column, 38 and 182
 * pixels were 3 to 213 levels off. Now the first is rendered right and the second is
 * rendered right or refused (ZC_ERR_NOCONV: the probe measures the grid too coarse even at
 * the smallest step), never wrong.
 */
static void edge_cells_of_a_coarse_grid_match_reference(void **state)
{
    const zc_intrinsics curved = {322.5, 236.0, 800.0, 805.0, 60.0, -0.01, 0, 0, 0, 0, 0};
    const struct {
        zc_intrinsics lens;
        size_t w, h;
        double f, x0, y0;
    } cases[2] = {{vga_lens(), 170, 65, 100, -37, 81.5}, {curved, 81, 96, 111, 89, 134}};
    uint32_t *img = make_image(640, 480, SCENE_U8);
    int k;
    (void)state;
    for (k = 0; k < 2; k++) {
        zc_remap_config c = config_for(cases[k].lens, 640, 480, ZC_PIXEL_U8);
        comparison cmp;
        c.dst_width = c.roi_width = cases[k].w;
        c.dst_height = c.roi_height = cases[k].h;
        c.dst_cam.fx = c.dst_cam.fy = cases[k].f;
        c.dst_cam.x0 = cases[k].x0;
        c.dst_cam.y0 = cases[k].y0;
        if (k == 1) {
            uint64_t work[256];
            zc_remap plan;
            const int st = zc_remap_init(&plan, &c, work, sizeof work);
            assert_true(st == ZC_OK || st == ZC_ERR_NOCONV);
            if (st != ZC_OK)
                continue;
        }
        cmp = remap_and_compare(&c, img, 16);
        assert_true(cmp.defined > 0);
        assert_close_to_reference(cmp);
    }
    free(img);
}

static void last_column_and_row_on_a_node(void **state)
{
    /* 321 x 193: the last column and row fall exactly on grid nodes at every step tried
       (320 and 192 are multiples of 64), so the grid must still cover them (they were
       left unwritten once: remap_and_compare pre-fills the output with 0xa5). */
    zc_remap_config c = config_for(vga_lens(), 640, 480, ZC_PIXEL_U8);
    uint32_t *img = make_image(640, 480, SCENE_U8);
    (void)state;
    c.dst_width = c.roi_width = 321;
    c.dst_height = c.roi_height = 193;
    c.dst_cam.x0 = 160.2;
    c.dst_cam.y0 = 96.3;
    c.outside = 40;
    assert_close_to_reference(remap_and_compare(&c, img, 193));
    c.roi_width = 65; /* a region of one 64-px cell and a column */
    c.roi_height = 129;
    c.roi_col = 17;
    c.roi_row = 5;
    assert_close_to_reference(remap_and_compare(&c, img, 50));
    free(img);
}

static void band_order_does_not_matter(void **state)
{
    /* Bands bottom-up (no node reuse) give the same bytes as one call over the frame. */
    zc_remap_config c = config_for(vga_lens(), 320, 240, ZC_PIXEL_U8);
    uint32_t *img = make_image(320, 240, SCENE_U8);
    size_t src_size, r;
    void *src = pack(img, 320, 240, 320, ZC_PIXEL_U8, &src_size);
    unsigned char *a = malloc(320 * 240), *b = malloc(320 * 240);
    uint64_t work[512];
    zc_remap plan;
    (void)state;
    assert_non_null(a);
    assert_non_null(b);
    assert_true(zc_remap_work_size(320) <= sizeof work);
    assert_int_equal(zc_remap_init(&plan, &c, work, sizeof work), ZC_OK);
    assert_int_equal(zc_remap_rows(&plan, src, src_size, 320, 0, 240, a, 320 * 240, 320), ZC_OK);
    for (r = 240; r > 0; r -= 10)
        assert_int_equal(zc_remap_rows(&plan, src, src_size, 320, r - 10, 10, b + (r - 10) * 320,
                                       10 * 320, 320),
                         ZC_OK);
    assert_memory_equal(a, b, 320 * 240);
    free(a);
    free(b);
    free(src);
    free(img);
}

static void work_size_is_o_width_and_16k_at_1920(void **state)
{
    (void)state;
    assert_true(zc_remap_work_size(1920) <= 16384);
    assert_true(zc_remap_work_size(1920) >= 32 * (1919 / ZC_REMAP_MIN_STEP + 2));
    assert_int_equal(zc_remap_work_size(0), 0);
    assert_int_equal(zc_remap_work_size(ZC_REMAP_MAX_DIM + 1), 0);
}

/* ------------------------------------------------------------------ bad input */

static void init_rejects_bad_config_without_writing(void **state)
{
    const zc_remap_config good = config_for(vga_lens(), 64, 48, ZC_PIXEL_U8);
    zc_remap_config c;
    uint64_t work[256];
    zc_remap plan, before;
    (void)state;
    memset(&plan, 0x5a, sizeof plan);
    before = plan;
#define EXPECT_INIT(status, mutate)                                                  \
    do {                                                                             \
        c = good;                                                                    \
        mutate;                                                                      \
        assert_int_equal(zc_remap_init(&plan, &c, work, sizeof work), status);       \
        assert_memory_equal(&plan, &before, sizeof plan);                            \
    } while (0)
    EXPECT_INIT(ZC_ERR_INVAL, c.src_cam.fx = 0);
    EXPECT_INIT(ZC_ERR_INVAL, c.src_cam.a1 = NAN);
    EXPECT_INIT(ZC_ERR_INVAL, c.src_cam.r0 = -1);
    EXPECT_INIT(ZC_ERR_INVAL, c.dst_cam.fy = -5);
    EXPECT_INIT(ZC_ERR_INVAL, c.dst_cam.x0 = INFINITY);
    EXPECT_INIT(ZC_ERR_INVAL, c.src_width = 0);
    EXPECT_INIT(ZC_ERR_INVAL, c.src_height = ZC_REMAP_MAX_DIM + 1);
    EXPECT_INIT(ZC_ERR_INVAL, c.dst_width = 0);
    EXPECT_INIT(ZC_ERR_INVAL, c.roi_height = 0);
    EXPECT_INIT(ZC_ERR_INVAL, c.roi_col = 1);              /* region sticks out right */
    EXPECT_INIT(ZC_ERR_INVAL, (c.roi_row = 40, c.roi_height = 9));
    EXPECT_INIT(ZC_ERR_INVAL, c.roi_col = (size_t)-1);     /* overflow of col + width */
    EXPECT_INIT(ZC_ERR_INVAL, c.format = 3);
    EXPECT_INIT(ZC_ERR_INVAL, c.outside = 256);
    EXPECT_INIT(ZC_ERR_INVAL, (c.format = ZC_PIXEL_U16, c.outside = 65536));
    EXPECT_INIT(ZC_ERR_NOSPACE, (c.dst_width = c.roi_width = 4000));
    /* invertible (barrel: ideal radius grows with the observed one) but so curved (r0 = 10 px, a1 = -0.03) that even
       the 8 px grid misses by more than ZC_REMAP_PROBE_TOL_PX (a1 = -0.02 is still accepted at step 8): refused */
    EXPECT_INIT(ZC_ERR_NOCONV, (c.src_cam.x0 = 31.5, c.src_cam.y0 = 23.5, c.src_cam.r0 = 10, c.src_cam.a1 = -0.03, c.src_cam.a2 = 0,
                                c.src_cam.a3 = 0, c.src_cam.p1 = 0, c.src_cam.p2 = 0,
                                c.dst_cam = c.src_cam));
#undef EXPECT_INIT
    c = good;
    assert_int_equal(zc_remap_init(NULL, &c, work, sizeof work), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_init(&plan, NULL, work, sizeof work), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_init(&plan, &c, NULL, sizeof work), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_init(&plan, &c, (char *)work + 4, sizeof work - 4), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_init(&plan, &c, work, zc_remap_work_size(64) - 1), ZC_ERR_NOSPACE);
    assert_memory_equal(&plan, &before, sizeof plan);
}

static void rows_reject_bad_buffers_without_writing(void **state)
{
    const zc_remap_config c = config_for(vga_lens(), 64, 48, ZC_PIXEL_U16);
    uint16_t src[64 * 48 + 1], dst[64 * 48 + 1], before[64 * 48 + 1];
    zc_real xy[2 * 64];
    uint64_t work[256];
    const size_t S = 128, N = sizeof src; /* row bytes, buffer bytes */
    zc_remap plan, blank;
    (void)state;
    memset(src, 0, sizeof src);
    memset(dst, 0x33, sizeof dst);
    memcpy(before, dst, sizeof dst);
    memset(&blank, 0, sizeof blank);
    assert_int_equal(zc_remap_init(&plan, &c, work, sizeof work), ZC_OK);
    assert_int_equal(zc_remap_rows(NULL, src, N, S, 0, 48, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&blank, src, N, S, 0, 48, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, NULL, N, S, 0, 48, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 0, 48, NULL, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 0, 0, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 48, 1, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 40, 9, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S - 2, 0, 48, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 0, 48, dst, N, S - 2), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S + 1, 0, 1, dst, N, S), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, (char *)src + 1, N - 1, S, 0, 1, dst, N, S),
                     ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 0, 1, (char *)dst + 1, N - 1, S),
                     ZC_ERR_INVAL);
    assert_int_equal(zc_remap_rows(&plan, src, 47 * S + 127, S, 0, 48, dst, N, S),
                     ZC_ERR_NOSPACE);
    assert_int_equal(zc_remap_rows(&plan, src, N, S, 0, 48, dst, 47 * S + 127, S),
                     ZC_ERR_NOSPACE);
    assert_int_equal(zc_remap_rows(&plan, src, N, ((size_t)-1 / 2) & ~(size_t)1, 0, 48, dst, N, S),
                     ZC_ERR_NOSPACE); /* stride * rows overflows */
    assert_memory_equal(dst, before, sizeof dst);
    assert_int_equal(zc_remap_source_coords(NULL, 0, xy, 128), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_source_coords(&blank, 0, xy, 128), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_source_coords(&plan, 0, NULL, 128), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_source_coords(&plan, 48, xy, 128), ZC_ERR_INVAL);
    assert_int_equal(zc_remap_source_coords(&plan, 0, xy, 127), ZC_ERR_NOSPACE);
    /* the exact-size buffers are accepted */
    assert_int_equal(zc_remap_rows(&plan, src, 47 * S + 128, S, 0, 48, dst, 47 * S + 128, S),
                     ZC_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(work_size_is_o_width_and_16k_at_1920),
        cmocka_unit_test(coordinates_within_0_02_px_vga),
        cmocka_unit_test(coordinates_within_0_02_px_hd_strong_barrel),
        cmocka_unit_test(coordinates_within_0_02_px_wider_output_camera),
        cmocka_unit_test(coordinates_within_0_02_px_random_output_cameras),
        cmocka_unit_test(u8_image_matches_exact_reference),
        cmocka_unit_test(u16_image_matches_exact_reference),
        cmocka_unit_test(u16_full_range_matches_reference_at_scale),
        cmocka_unit_test(u16_flat_bright_image_exact),
        cmocka_unit_test(roi_matches_exact_reference),
        cmocka_unit_test(other_output_camera_and_constant_outside),
        cmocka_unit_test(fold_in_view_is_constant_beyond_and_accurate_before),
        cmocka_unit_test(strong_pincushion_with_fold_in_view_within_0_02_px),
        cmocka_unit_test(small_sources_seen_by_much_wider_cameras_match_reference),
        cmocka_unit_test(tiny_images_and_extreme_output_cameras),
        cmocka_unit_test(steep_cells_exact_at_every_output_scale),
        cmocka_unit_test(edge_cells_of_a_coarse_grid_match_reference),
        cmocka_unit_test(last_column_and_row_on_a_node),
        cmocka_unit_test(band_order_does_not_matter),
        cmocka_unit_test(init_rejects_bad_config_without_writing),
        cmocka_unit_test(rows_reject_bad_buffers_without_writing),
    };
    return cmocka_run_group_tests_name("lib/remap", tests, NULL, NULL);
}
