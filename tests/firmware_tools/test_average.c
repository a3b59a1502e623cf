/* Frame averaging on synthetic frames: exact means, YUYV luma, strides, line jitter,
 * limits and errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include "zcfw/average.h"

#define W 13
#define H 7

/* Synthetic frame k: a ramp plus a per-frame offset pattern. */
static uint8_t grey_at(int x, int y, int k)
{
    return (uint8_t)((x * 17 + y * 29 + k * 5 + (k * x) % 7) % 256);
}

static void grey_average_is_the_rounded_mean_in_256ths(void **s)
{
    (void)s;
    uint32_t sum[W * H];
    uint16_t out[W * H];
    uint8_t frame[H][W + 3]; /* 3 bytes of row padding that must be ignored */
    zcfw_avg avg;
    const int n = 32;
    assert_int_equal(zcfw_avg_init(&avg, sum, W * H, W, H), ZCFW_OK);
    for (int k = 0; k < n; k++) {
        for (int y = 0; y < H; y++) {
            for (int x = 0; x < W; x++)
                frame[y][x] = grey_at(x, y, k);
            frame[y][W] = frame[y][W + 1] = frame[y][W + 2] = 0xEE;
        }
        assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_GREY, &frame[0][0], sizeof frame, W + 3),
                         ZCFW_OK);
    }
    assert_int_equal(zcfw_avg_finish(&avg, out, W * H), ZCFW_OK);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            long total = 0;
            for (int k = 0; k < n; k++)
                total += grey_at(x, y, k);
            /* ground truth: mean * 256 rounded half up, computed in floating point */
            long expect = (long)floor(256.0 * (double)total / n + 0.5);
            assert_int_equal(out[y * W + x], expect);
        }
}

static void yuyv_averages_luma_only(void **s)
{
    (void)s;
    uint32_t sum[4 * 2];
    uint16_t out[4 * 2];
    uint8_t frame[2][8];
    zcfw_avg avg;
    assert_int_equal(zcfw_avg_init(&avg, sum, 8, 4, 2), ZCFW_OK);
    for (int k = 0; k < 3; k++) {
        for (int y = 0; y < 2; y++)
            for (int x = 0; x < 4; x++) {
                frame[y][2 * x] = (uint8_t)(10 * x + 100 * y + k); /* Y */
                frame[y][2 * x + 1] = (uint8_t)(200 + k * 20);     /* U or V: ignored */
            }
        assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_YUYV, &frame[0][0], sizeof frame, 8),
                         ZCFW_OK);
    }
    assert_int_equal(zcfw_avg_finish(&avg, out, 8), ZCFW_OK);
    for (int y = 0; y < 2; y++)
        for (int x = 0; x < 4; x++)
            assert_int_equal(out[y * 4 + x], (10 * x + 100 * y + 1) * 256); /* mean k = 1 */
}

static void averaging_32_frames_suppresses_line_jitter(void **s)
{
    (void)s;
    /* A dark-to-bright step between x = 20 and 21 on every row; each frame shifts each
     * row by -1, 0 or +1 pixel at random (line jitter). The step position measured in the
     * averaged image (the number of dark pixels, 21 unshifted) must equal 21 minus the
     * row's mean shift, to the 1/256 grey rounding of the output, where a single frame is
     * off by up to a whole pixel. */
    enum { FW = 40, FH = 16, N = 32 };
    uint32_t sum[FW * FH];
    uint16_t out[FW * FH];
    uint8_t frame[FH][FW];
    zcfw_avg avg;
    uint32_t lcg = 99u;
    int shift_sum[FH] = {0};
    assert_int_equal(zcfw_avg_init(&avg, sum, FW * FH, FW, FH), ZCFW_OK);
    for (int k = 0; k < N; k++) {
        for (int y = 0; y < FH; y++) {
            lcg = lcg * 1103515245u + 12345u;
            int sh = (int)((lcg >> 16) % 3u) - 1;
            shift_sum[y] += sh;
            for (int x = 0; x < FW; x++)
                frame[y][x] = (uint8_t)(x + sh > 20 ? 200 : 40);
        }
        assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_GREY, &frame[0][0], sizeof frame, FW),
                         ZCFW_OK);
    }
    assert_int_equal(zcfw_avg_finish(&avg, out, FW * FH), ZCFW_OK);
    for (int y = 0; y < FH; y++) {
        /* dark-pixel count: sum over the row of (1 - level normalized to [0, 1]) */
        double pos = 0;
        for (int x = 0; x < FW; x++)
            pos += 1.0 - (out[y * FW + x] / 256.0 - 40.0) / 160.0;
        double truth = 21.0 - (double)shift_sum[y] / N;
        /* each output pixel is rounded by at most 1/512 grey level = 1/81920 of the step,
         * 40 pixels: below 1/2000 pixel in all */
        assert_true(fabs(pos - truth) < 1.0 / 2000);
        /* 32 frames of uniform {-1, 0, 1} shifts: mean-shift std 0.816/sqrt(32) = 0.14 px;
         * 0.5 px is 3.5 sigma, where a single frame is off by 1 px two times in three */
        assert_true(fabs(pos - 21.0) < 0.5);
    }
}

static void limits_and_errors_leave_the_accumulator_unchanged(void **s)
{
    (void)s;
    uint32_t sum[6];
    uint16_t out[6];
    uint8_t f[6] = {1, 2, 3, 4, 5, 6};
    zcfw_avg avg;
    assert_int_equal(zcfw_avg_init(&avg, sum, 5, 3, 2), ZCFW_ERR_NOSPACE);
    assert_int_equal(zcfw_avg_init(&avg, sum, 6, 0, 2), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_avg_init(&avg, sum, 6, 3, 2), ZCFW_OK);
    assert_int_equal(zcfw_avg_finish(&avg, out, 6), ZCFW_ERR_INVAL); /* no frame yet */
    assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_GREY, f, 6, 2), ZCFW_ERR_INVAL); /* stride */
    assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_GREY, f, 5, 3), ZCFW_ERR_INVAL); /* size */
    assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_YUYV, f, 6, 3), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_avg_add(&avg, (zcfw_pixfmt)7, f, 6, 3), ZCFW_ERR_INVAL);
    assert_int_equal(avg.frames, 0);
    for (unsigned k = 0; k < ZCFW_AVG_MAX_FRAMES; k++) {
        uint8_t full[6] = {255, 255, 255, 255, 255, 0};
        assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_GREY, full, 6, 3), ZCFW_OK);
    }
    assert_int_equal(zcfw_avg_add(&avg, ZCFW_PIX_GREY, f, 6, 3), ZCFW_ERR_OVERFLOW);
    assert_int_equal(zcfw_avg_finish(&avg, out, 5), ZCFW_ERR_NOSPACE);
    assert_int_equal(zcfw_avg_finish(&avg, out, 6), ZCFW_OK);
    assert_int_equal(out[0], 65280); /* 255 * 256: no overflow at the frame limit */
    assert_int_equal(out[5], 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grey_average_is_the_rounded_mean_in_256ths),
        cmocka_unit_test(yuyv_averages_luma_only),
        cmocka_unit_test(averaging_32_frames_suppresses_line_jitter),
        cmocka_unit_test(limits_and_errors_leave_the_accumulator_unchanged),
    };
    return cmocka_run_group_tests_name("firmware_tools/average", tests, NULL, NULL);
}
