/*
 * Frame averaging: N consecutive 8-bit frames summed into a caller-owned uint32_t
 * accumulator, then written as one 16-bit image. Pure, freestanding C99.
 *
 * The paper averages 32 frames to suppress line jitter. Output pixel =
 * round(256 * sum / N): the mean grey level in units of 1/256 (so 8 fractional bits;
 * 255 -> 65280), which keeps the sub-grey-level precision averaging buys.
 * Images are row-major, top row first, as V4L2 delivers them; `stride` is bytes per row.
 * Sources: GREY (1 byte per pixel) or YUYV (luma of Y0 U Y1 V, 2 bytes per pixel).
 */
#ifndef ZCFW_AVERAGE_H
#define ZCFW_AVERAGE_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_AVG_MAX_FRAMES 4096u /* 4096 * 255 * 256 < 2^32: sums and rounding fit */

typedef enum zcfw_pixfmt {
    ZCFW_PIX_GREY = 1, /* 8-bit luma */
    ZCFW_PIX_YUYV = 2  /* 4:2:2 Y0 U Y1 V; only luma is averaged */
} zcfw_pixfmt;

typedef struct zcfw_avg {
    uint32_t *sum;     /* caller-owned, width * height entries */
    uint32_t width, height;
    uint32_t frames;   /* frames added so far */
} zcfw_avg;

/*
 * Point the accumulator at sum[cap] and zero width*height entries of it.
 * ZCFW_ERR_INVAL for NULL or a zero size, ZCFW_ERR_NOSPACE if cap < width*height.
 */
int zcfw_avg_init(zcfw_avg *avg, uint32_t *sum, size_t cap, uint32_t width, uint32_t height);

/*
 * Add one frame of format fmt; bytes per row `stride` must be at least width (GREY) or
 * 2*width (YUYV), and `size` (bytes available at frame) at least stride*(height-1) plus
 * one row. ZCFW_ERR_INVAL for a bad format, stride or size; ZCFW_ERR_OVERFLOW once
 * ZCFW_AVG_MAX_FRAMES frames are in. The accumulator is unchanged on error.
 */
int zcfw_avg_add(zcfw_avg *avg, zcfw_pixfmt fmt, const uint8_t *frame, size_t size,
                 size_t stride);

/*
 * Write the average as round(256 * sum / frames) into out[cap] (width*height, row-major).
 * ZCFW_ERR_INVAL if no frame was added, ZCFW_ERR_NOSPACE if cap < width*height.
 */
int zcfw_avg_finish(const zcfw_avg *avg, uint16_t *out, size_t cap);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_AVERAGE_H */
