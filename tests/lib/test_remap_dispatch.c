/*
 * The 8-bit sampler's two builds agree bit for bit. With GCC on x86-64 lib's remap.c has an
 * AVX2 copy of the sampler (hardware gathers, positions stepped 8 lanes at a time) chosen at
 * run time (ZC_DISPATCH). This translation unit compiles remap.c again with ZC_NO_DISPATCH
 * (the portable C alone, public names prefixed zcb_) and checks that both write identical
 * output bytes, padding included: full frames, random output cameras, regions whose widths
 * leave every remainder modulo 8, bands, strided sources, sources whose first or last byte
 * borders an unmapped page (the gathers must read nothing outside the image), and the
 * gather's boundary cases (runs touching source row 0, runs shorter than 8 pixels).
 */
#include "zoomcal/remap.h" /* the library's names; remap.c below defines the zcb_ ones */
#define ZC_NO_DISPATCH
#define zc_remap_work_size zcb_remap_work_size
#define zc_remap_init zcb_remap_init
#define zc_remap_rows zcb_remap_rows
#define zc_remap_source_coords zcb_remap_source_coords
#include "remap.c"
#undef zc_remap_work_size
#undef zc_remap_init
#undef zc_remap_rows
#undef zc_remap_source_coords
#undef ZC_NO_DISPATCH

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include <cmocka.h>
#include <math.h>

/* The VGA lens of test_remap.c (about 6 px barrel at the corners) and its strong HD lens. */
static const zc_intrinsics vga = {322.5, 236.0, 800.0, 805.0, 200.0, -5e-3, 1e-4, -1e-5,
                                  3e-6, -2e-6, 1e-7};
static const zc_intrinsics hd = {955.3, 545.7, 1500.0, 1500.0, 600.0, -1e-2, 5e-4, -2e-5,
                                 1e-6, -5e-7, 1e-8};

static double uniform(uint32_t *seed)
{
    *seed = *seed * 1664525u + 1013904223u;
    return (double)(*seed >> 8) / 16777216.0;
}

/* Texture with every grey level and fine detail, so a wrong tap or weight shows. */
static void fill(unsigned char *buf, size_t w, size_t h, size_t stride)
{
    size_t i, j;
    for (j = 0; j < h; j++)
        for (i = 0; i < w; i++)
            buf[j * stride + i] =
                (unsigned char)(127.5 + 80 * sin((double)i / 2.3) * cos((double)j / 3.1) +
                                40 * sin((double)(i + 3 * j) / 7.7));
}

static zc_remap_config config_for(zc_intrinsics cam, size_t w, size_t h)
{
    zc_remap_config c;
    memset(&c, 0, sizeof c);
    c.src_cam = c.dst_cam = cam;
    c.src_width = c.dst_width = c.roi_width = w;
    c.src_height = c.dst_height = c.roi_height = h;
    c.format = ZC_PIXEL_U8;
    c.outside = 17;
    return c;
}

/*
 * Render cfg's region from src with both builds, in bands of `band` rows, into outputs of
 * stride roi_width + 5 filled with 0xA5 beforehand; assert identical bytes and status.
 * Returns the status.
 */
static int both_agree(const zc_remap_config *cfg, const unsigned char *src, size_t src_size,
                      size_t src_stride, size_t band)
{
    const size_t bpp = cfg->format == ZC_PIXEL_U16 ? 2 : 1;
    const size_t ws = zc_remap_work_size(cfg->roi_width), stride = (cfg->roi_width + 5) * bpp;
    const size_t out_size = stride * cfg->roi_height;
    void *wa = malloc(ws), *wb = malloc(ws);
    unsigned char *a = malloc(out_size), *b = malloc(out_size);
    zc_remap pa, pb;
    int sa, sb;
    size_t r;
    assert_true(ws > 0);
    assert_non_null(wa);
    assert_non_null(wb);
    assert_non_null(a);
    assert_non_null(b);
    memset(a, 0xA5, out_size);
    memset(b, 0xA5, out_size);
    sa = zc_remap_init(&pa, cfg, wa, ws);
    sb = zcb_remap_init(&pb, cfg, wb, ws);
    assert_int_equal(sa, sb);
    for (r = 0; sa == ZC_OK && r < cfg->roi_height; r += band) {
        const size_t n = cfg->roi_height - r < band ? cfg->roi_height - r : band;
        sa = zc_remap_rows(&pa, src, src_size, src_stride, r, n, a + r * stride, out_size - r * stride,
                           stride);
        sb = zcb_remap_rows(&pb, src, src_size, src_stride, r, n, b + r * stride,
                            out_size - r * stride, stride);
        assert_int_equal(sa, sb);
    }
    assert_memory_equal(a, b, out_size);
    free(wa);
    free(wb);
    free(a);
    free(b);
    return sa;
}

/* A 16-bit frame (the same texture times 257, strided): the formats share the run logic. */
static void u16_frame_agrees(void **state)
{
    const size_t w = 640, h = 480, stride = 2 * w + 6, size = stride * h;
    unsigned char *src = calloc(1, size), *tmp = calloc(1, w * h);
    zc_remap_config cfg = config_for(vga, w, h);
    size_t i, j;
    (void)state;
    assert_non_null(src);
    assert_non_null(tmp);
    fill(tmp, w, h, w);
    for (j = 0; j < h; j++)
        for (i = 0; i < w; i++)
            ((uint16_t *)(void *)(src + j * stride))[i] = (uint16_t)(tmp[j * w + i] * 257);
    cfg.format = ZC_PIXEL_U16;
    cfg.outside = 4321;
    cfg.dst_cam.fx *= 0.9;
    cfg.dst_cam.fy *= 0.9;
    assert_int_equal(both_agree(&cfg, src, size, stride, 16), ZC_OK);
    free(src);
    free(tmp);
}

/* Full frames, the lens's own camera: nearly every run goes through the fast sampler. */
static void full_frames_agree(void **state)
{
    static const struct {
        const zc_intrinsics *cam;
        size_t w, h, stride;
    } cases[] = {{&vga, 640, 480, 640}, {&vga, 640, 480, 653}, {&hd, 1920, 1080, 1920}};
    size_t k;
    (void)state;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const size_t size = cases[k].stride * cases[k].h;
        unsigned char *src = calloc(1, size);
        zc_remap_config cfg = config_for(*cases[k].cam, cases[k].w, cases[k].h);
        assert_non_null(src);
        fill(src, cases[k].w, cases[k].h, cases[k].stride);
        assert_int_equal(both_agree(&cfg, src, size, cases[k].stride, 16), ZC_OK);
        free(src);
    }
}

/*
 * Random output cameras (0.5 .. 1.8x the focal length, centres off by up to a third of the
 * image), regions of every width modulo 8 (runs of 1..64 pixels, tails of 0..7), random
 * bands, the VGA and HD lenses on a 320 x 240 and a 481 x 333 source.
 */
static void random_cameras_agree(void **state)
{
    uint32_t seed = 20261213u;
    unsigned char *src;
    int k, rendered = 0;
    (void)state;
    for (k = 0; k < 160; k++) {
        const int big = k & 1;
        const size_t w = big ? 481 : 320, h = big ? 333 : 240, stride = w + (size_t)(k % 3) * 7;
        const size_t size = stride * h;
        const zc_intrinsics *base = k % 4 < 2 ? &vga : &hd;
        const double sf = (double)w / (base == &vga ? 640.0 : 1920.0);
        const double scale = 0.5 + 1.3 * uniform(&seed);
        zc_remap_config cfg = config_for(*base, w, h);
        cfg.src_cam.x0 = (double)w / 2 + 3;
        cfg.src_cam.y0 = (double)h / 2 - 2;
        cfg.src_cam.fx *= sf;
        cfg.src_cam.fy *= sf;
        cfg.src_cam.r0 *= sf;
        cfg.dst_cam = cfg.src_cam;
        cfg.dst_cam.fx *= scale;
        cfg.dst_cam.fy *= scale * (0.97 + 0.06 * uniform(&seed));
        cfg.dst_cam.x0 += (uniform(&seed) - 0.5) * (double)w / 1.5;
        cfg.dst_cam.y0 += (uniform(&seed) - 0.5) * (double)h / 1.5;
        cfg.dst_width = w + 40;
        cfg.dst_height = h + 30;
        cfg.roi_width = 1 + (size_t)k % 8 + (size_t)(uniform(&seed) * (double)(w - 8));
        cfg.roi_height = 1 + (size_t)(uniform(&seed) * (double)(h - 1));
        cfg.roi_col = (size_t)(uniform(&seed) * (double)(cfg.dst_width - cfg.roi_width));
        cfg.roi_row = (size_t)(uniform(&seed) * (double)(cfg.dst_height - cfg.roi_height));
        src = calloc(1, size);
        assert_non_null(src);
        fill(src, w, h, stride);
        if (both_agree(&cfg, src, size, stride, 1 + (size_t)(uniform(&seed) * 40)) == ZC_OK)
            rendered++;
        free(src);
    }
    /* a refusal (ZC_ERR_NOCONV for extreme set-ups) must agree too, but most must render */
    assert_true(rendered >= 150);
}

/*
 * The source flush against unmapped pages: its first byte right after one, its last byte
 * right before one. A read outside the image by either sampler faults. The output camera
 * is 1.6x wider than the lens, so the image's first and last rows and columns are sampled,
 * with runs touching source row 0 and the last row and column.
 */
static void source_between_unmapped_pages(void **state)
{
    const size_t w = 301, h = 203, size = w * h;
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    const size_t span = (size + page - 1) / page * page;
    unsigned char *map = mmap(NULL, span + 2 * page, PROT_READ | PROT_WRITE,
                              MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    unsigned char *first, *last;
    zc_remap_config cfg = config_for(vga, w, h);
    (void)state;
    assert_true(map != MAP_FAILED);
    assert_int_equal(mprotect(map, page, PROT_NONE), 0);
    assert_int_equal(mprotect(map + page + span, page, PROT_NONE), 0);
    cfg.src_cam.x0 = 150.5;
    cfg.src_cam.y0 = 101.0;
    cfg.src_cam.fx = 376.0;
    cfg.src_cam.fy = 378.0;
    cfg.src_cam.r0 = 94.0;
    cfg.dst_cam = cfg.src_cam;
    cfg.dst_cam.fx /= 1.6;
    cfg.dst_cam.fy /= 1.6;
    first = map + page;              /* first byte after the lower guard page */
    last = map + page + span - size; /* last byte before the upper guard page */
    fill(first, w, h, w);
    assert_int_equal(both_agree(&cfg, first, size, w, 7), ZC_OK);
    memmove(last, first, size);
    assert_int_equal(both_agree(&cfg, last, size, w, 64), ZC_OK);
    /* the lens's own camera: the rows next to row 0 and the last row sampled from inside */
    cfg.dst_cam = cfg.src_cam;
    assert_int_equal(both_agree(&cfg, last, size, w, 203), ZC_OK);
    memmove(first, last, size);
    assert_int_equal(both_agree(&cfg, first, size, w, 203), ZC_OK);
    assert_int_equal(munmap(map, span + 2 * page), 0);
}

/* Which pair of builds this run compares (a message, not a test). */
static void report_builds(void)
{
#ifdef ZC_ONE_SAMPLER
    print_message("against remap.c built with ZC_ONE_SAMPLER (32-bit ARM's sampler)\n");
#endif
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) /* remap.c's ZC_DISPATCH */
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("avx2"))
        print_message("no AVX2 on this CPU: the library runs the portable sampler too\n");
#else
    print_message("no ZC_DISPATCH on this compiler/target: one sampler only\n");
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(full_frames_agree),
        cmocka_unit_test(u16_frame_agrees),
        cmocka_unit_test(random_cameras_agree),
        cmocka_unit_test(source_between_unmapped_pages),
    };
    report_builds();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
