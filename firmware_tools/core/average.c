/* Averaging of 8-bit frames into 16-bit images; see zcfw/average.h. */
#include "zcfw/average.h"

int zcfw_avg_init(zcfw_avg *avg, uint32_t *sum, size_t cap, uint32_t width, uint32_t height)
{
    size_t n, i;
    if (avg == 0 || sum == 0 || width == 0 || height == 0)
        return ZCFW_ERR_INVAL;
    if ((size_t)width > (size_t)-1 / height)
        return ZCFW_ERR_NOSPACE;
    n = (size_t)width * height;
    if (cap < n)
        return ZCFW_ERR_NOSPACE;
    for (i = 0; i < n; i++)
        sum[i] = 0;
    avg->sum = sum;
    avg->width = width;
    avg->height = height;
    avg->frames = 0;
    return ZCFW_OK;
}

int zcfw_avg_add(zcfw_avg *avg, zcfw_pixfmt fmt, const uint8_t *frame, size_t size,
                 size_t stride)
{
    size_t step, row_bytes, x, y;
    if (avg == 0 || avg->sum == 0 || frame == 0)
        return ZCFW_ERR_INVAL;
    if (fmt == ZCFW_PIX_GREY)
        step = 1;
    else if (fmt == ZCFW_PIX_YUYV)
        step = 2; /* Y0 U Y1 V: luma at every even byte */
    else
        return ZCFW_ERR_INVAL;
    row_bytes = step * avg->width;
    if (stride < row_bytes || stride > ((size_t)-1 - row_bytes) / avg->height ||
        size < stride * (avg->height - 1u) + row_bytes)
        return ZCFW_ERR_INVAL;
    if (avg->frames >= ZCFW_AVG_MAX_FRAMES)
        return ZCFW_ERR_OVERFLOW;
    for (y = 0; y < avg->height; y++) {
        const uint8_t *row = frame + y * stride;
        uint32_t *acc = avg->sum + y * avg->width;
        for (x = 0; x < avg->width; x++)
            acc[x] += row[x * step];
    }
    avg->frames++;
    return ZCFW_OK;
}

int zcfw_avg_finish(const zcfw_avg *avg, uint16_t *out, size_t cap)
{
    size_t n, i;
    uint32_t half;
    if (avg == 0 || avg->sum == 0 || out == 0 || avg->frames == 0)
        return ZCFW_ERR_INVAL;
    n = (size_t)avg->width * avg->height;
    if (cap < n)
        return ZCFW_ERR_NOSPACE;
    half = avg->frames / 2u;
    for (i = 0; i < n; i++)
        out[i] = (uint16_t)((avg->sum[i] * 256u + half) / avg->frames);
    return ZCFW_OK;
}
