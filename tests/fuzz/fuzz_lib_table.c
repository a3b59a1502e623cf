/*
 * libFuzzer harness for zoom/focus table images: zc_table_open, then every lookup function.
 *
 * Input: one flag byte, then the table image. Flag bit 0 set: the harness rewrites the CRC
 * (the 4 bytes at image size - 8 by the header's total size, when inside the input) before
 * opening, so that mutations reach the checks behind the CRC instead of all failing there.
 * The image is copied to an 8-aligned buffer (the format requires alignment).
 *
 * Invariants checked (abort on violation): open returns OK or a table error code; on an
 * opened table every lookup returns a known status, OK results are finite, log channels are
 * positive, fx and fy positive, sigmas and interpolation errors (v2) finite and >= 0,
 * lookups at nodes return OK or ZC_ERR_VALUE, and clamped lookups warn.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "zoomcal/zoomcal.h"

#define FUZZ_CAP (1u << 16)

static int table_error(int rc)
{
    return rc == ZC_ERR_TRUNCATED || rc == ZC_ERR_MAGIC || rc == ZC_ERR_VERSION ||
           rc == ZC_ERR_BYTEORDER || rc == ZC_ERR_SIZE || rc == ZC_ERR_CRC ||
           rc == ZC_ERR_AXIS || rc == ZC_ERR_VALUE || rc == ZC_ERR_CHANNEL;
}

static void check(int ok)
{
    if (!ok)
        abort();
}

static void exercise(const zc_table *t, zc_real zoom, zc_real focus, int at_node)
{
    zc_real values[ZC_TABLE_MAX_CHANNELS], v;
    zc_intrinsics in;
    uint32_t c;
    const int rc_all = zc_table_eval_all(t, zoom, focus, values, ZC_TABLE_MAX_CHANNELS);
    int rc;
    /* A setting the harness derives from an axis near +-DBL_MAX (zhi * 2 + 1) can be
     * infinite: every lookup refuses it (the 10-minute run found such a table). */
    if (!isfinite(zoom) || !isfinite(focus)) {
        check(rc_all == ZC_ERR_INVAL);
        rc = zc_table_lookup(t, zoom, focus, &in);
        check(rc == ZC_ERR_INVAL || rc == ZC_ERR_CHANNEL); /* a table without fx: either refusal */
        return;
    }
    check(rc_all == ZC_OK || rc_all == ZC_WARN_CLAMPED || rc_all == ZC_ERR_VALUE);
    if (at_node)
        check(rc_all != ZC_WARN_CLAMPED);
    for (c = 0; c < t->n_channels; c++) {
        zc_table_space space;
        const char *name;
        int has_sigma, idx;
        check(zc_table_channel_info(t, (int)c, &name, &space, &has_sigma) == ZC_OK);
        check(zc_table_channel(t, name, &idx) == ZC_OK && idx == (int)c);
        rc = zc_table_eval(t, (int)c, zoom, focus, &v);
        check(rc == ZC_OK || rc == ZC_WARN_CLAMPED || rc == ZC_ERR_VALUE);
        if (rc >= 0) {
            check(isfinite(v));
            if (rc_all >= 0)
                check(v == values[c] && rc == rc_all);
            if (space == ZC_TABLE_SPACE_LOG)
                check(v >= 0);
        }
        rc = zc_table_sigma(t, (int)c, zoom, focus, &v);
        if (has_sigma)
            check(rc == ZC_OK || rc == ZC_WARN_CLAMPED || rc == ZC_ERR_VALUE);
        else
            check(rc == ZC_ERR_NOSIGMA);
        if (rc >= 0)
            check(isfinite(v) && v >= 0);
        rc = zc_table_interp_error(t, (int)c, zoom, focus, &v);
        if (t->n_interp)
            check(rc == ZC_OK || rc == ZC_WARN_CLAMPED || rc == ZC_ERR_VALUE);
        else
            check(rc == ZC_ERR_NOSIGMA);
        if (rc >= 0)
            check(isfinite(v) && v >= 0);
        /* fx and fy (focal lengths) are never returned <= 0. */
        rc = zc_table_eval(t, (int)c, zoom, focus, &v);
        if (rc >= 0 && name[0] == 'f' && (name[1] == 'x' || name[1] == 'y') && name[2] == 0)
            check(v > 0);
    }
    rc = zc_table_lookup(t, zoom, focus, &in);
    check(rc == ZC_OK || rc == ZC_WARN_CLAMPED || rc == ZC_ERR_VALUE || rc == ZC_ERR_CHANNEL);
    if (rc >= 0)
        check(zc_intrinsics_check(&in) == ZC_OK);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static union {
        double align;
        unsigned char bytes[FUZZ_CAP];
    } buf;
    zc_table t;
    size_t n;
    int rc;
    if (size < 1)
        return 0;
    n = size - 1 < FUZZ_CAP ? size - 1 : FUZZ_CAP;
    memcpy(buf.bytes, data + 1, n);
    if ((data[0] & 1) && n >= 16) {
        const uint32_t total = (uint32_t)buf.bytes[12] | (uint32_t)buf.bytes[13] << 8 |
                               (uint32_t)buf.bytes[14] << 16 | (uint32_t)buf.bytes[15] << 24;
        if (total >= 8 && total <= n) {
            const uint32_t crc = zc_crc32(0, buf.bytes, total - 8);
            memcpy(buf.bytes + total - 8, &crc, 4); /* little-endian host */
        }
    }
    rc = zc_table_open(&t, buf.bytes, n);
    check(rc == ZC_OK || table_error(rc));
    if (rc != ZC_OK)
        return 0;
    check(t.size <= n);
    {
        const zc_real zlo = (zc_real)t.zoom[0], zhi = (zc_real)t.zoom[t.n_zoom - 1];
        const zc_real flo = (zc_real)t.focus[0], fhi = (zc_real)t.focus[t.n_focus - 1];
        exercise(&t, zlo, flo, 1);
        exercise(&t, zhi, fhi, 1);
        exercise(&t, zlo + (zhi - zlo) / 3, flo + (fhi - flo) / 7, 0);
        exercise(&t, zlo - 1, fhi + 1, 0);
        exercise(&t, zhi * 2 + 1, flo * 2 - 1, 0);
        check(zc_table_eval(&t, 0, (zc_real)NAN, flo, &(zc_real){0}) == ZC_ERR_INVAL);
    }
    return 0;
}
