/* libgpiod 1.6 edge events into quadrature decoders; see zcfw/gpio_encoders.h. */
#include "zcfw/gpio_encoders.h"

#include <errno.h>
#include <gpiod.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *const role_names[3] = {"A", "B", "index"};

static int fail(zcfw_encoders *enc, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(enc->err, sizeof enc->err, fmt, ap);
    va_end(ap);
    zcfw_encoders_close(enc);
    return code;
}

static int chip_errno_code(int e)
{
    return e == ENOENT || e == ENODEV || e == ENXIO ? ZCFW_ERR_NODEV
           : e == EACCES || e == EPERM              ? ZCFW_ERR_PERM
                                                    : ZCFW_ERR_IO;
}

/* Offset of role r of axis a, or -1 if that line is not used. */
static long line_offset(const zcfw_gpio_axis_cfg *c, int r)
{
    if (!c->enabled)
        return -1;
    return r == ZCFW_EDGE_A ? (long)c->a : r == ZCFW_EDGE_B ? (long)c->b : (long)c->index;
}

static int check_config(zcfw_encoders *enc)
{
    long seen[ZCFW_AXIS_COUNT * 3];
    int n = 0, any = 0;
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        any |= enc->cfg[a].enabled;
        for (int r = 0; r < 3; r++) {
            long off = line_offset(&enc->cfg[a], r);
            if (off < 0)
                continue;
            for (int i = 0; i < n; i++)
                if (seen[i] == off)
                    return fail(enc, ZCFW_ERR_INVAL, "%s: line %ld is given twice (%s %s)",
                                enc->chip_name, off, zcfw_axis_name(a), role_names[r]);
            seen[n++] = off;
        }
    }
    if (!any)
        return fail(enc, ZCFW_ERR_INVAL, "no encoder axis configured (--zoom, --focus, --iris)");
    return ZCFW_OK;
}

static int request_line(zcfw_encoders *enc, int a, int r, const char *consumer)
{
    long off = line_offset(&enc->cfg[a], r);
    struct gpiod_line *l;
    if (off < 0)
        return ZCFW_OK;
    l = gpiod_chip_get_line(enc->chip, (unsigned)off);
    if (l == NULL)
        return fail(enc, errno == EINVAL ? ZCFW_ERR_NODEV : ZCFW_ERR_IO,
                    "%s: no line %ld for %s %s (the chip has lines 0..%u)", enc->chip_name, off,
                    zcfw_axis_name(a), role_names[r], gpiod_chip_num_lines(enc->chip) - 1u);
    if (gpiod_line_request_both_edges_events(l, consumer) != 0) {
        int e = errno;
        const char *holder = gpiod_line_consumer(l);
        if (e == EBUSY)
            return fail(enc, ZCFW_ERR_BUSY, "%s: line %ld (%s %s) is busy, held by \"%s\"",
                        enc->chip_name, off, zcfw_axis_name(a), role_names[r],
                        holder ? holder : "another consumer");
        return fail(enc, chip_errno_code(e) == ZCFW_ERR_PERM ? ZCFW_ERR_PERM : ZCFW_ERR_IO,
                    "%s: cannot request line %ld (%s %s) for edge events: %s", enc->chip_name,
                    off, zcfw_axis_name(a), role_names[r], strerror(e));
    }
    enc->line[a][r] = l;
    return ZCFW_OK;
}

/* Read the A/B levels of every axis into ab[]; 0 on success. */
static int read_levels(zcfw_encoders *enc, unsigned ab[ZCFW_AXIS_COUNT])
{
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        int va, vb;
        if (!enc->cfg[a].enabled)
            continue;
        va = gpiod_line_get_value(enc->line[a][ZCFW_EDGE_A]);
        vb = gpiod_line_get_value(enc->line[a][ZCFW_EDGE_B]);
        if (va < 0 || vb < 0) {
            snprintf(enc->err, sizeof enc->err, "%s: cannot read the %s lines (%s)",
                     enc->chip_name, zcfw_axis_name(a), strerror(errno));
            return -1;
        }
        ab[a] = (unsigned)(va << 1 | vb);
    }
    return 0;
}

int zcfw_encoders_open(zcfw_encoders *enc, const char *chip,
                       const zcfw_gpio_axis_cfg *cfg, const char *consumer)
{
    int rc;
    memset(enc, 0, sizeof *enc);
    snprintf(enc->chip_name, sizeof enc->chip_name, "%s", chip ? chip : "");
    memcpy(enc->cfg, cfg, sizeof enc->cfg);
    if ((rc = check_config(enc)) != ZCFW_OK)
        return rc;
    enc->chip = gpiod_chip_open_lookup(chip);
    if (enc->chip == NULL) {
        int e = errno;
        return fail(enc, chip_errno_code(e), "GPIO chip \"%s\": cannot open (%s)",
                    enc->chip_name,
                    chip_errno_code(e) == ZCFW_ERR_NODEV ? "no such chip" : strerror(e));
    }
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        for (int r = 0; r < 3; r++)
            if ((rc = request_line(enc, a, r, consumer)) != ZCFW_OK)
                return rc;
    {
        unsigned ab[ZCFW_AXIS_COUNT] = {0};
        if (read_levels(enc, ab) != 0) {
            zcfw_encoders_close(enc); /* the message is in enc->err */
            return ZCFW_ERR_IO;
        }
        for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
            zcfw_quad_init(&enc->quad[a], ab[a]);
    }
    return ZCFW_OK;
}

/*
 * Nothing is queued: the decoders should agree with the lines. Read the levels, and only
 * if no edge arrived meanwhile (which would make the comparison a race), take the lines'
 * state where it differs.
 */
static int check_levels(zcfw_encoders *enc, struct gpiod_line_bulk *all)
{
    struct gpiod_line_bulk ready;
    struct timespec zero = {0, 0};
    unsigned ab[ZCFW_AXIS_COUNT] = {0};
    if (read_levels(enc, ab) != 0)
        return ZCFW_ERR_IO;
    if (gpiod_line_event_wait_bulk(all, &zero, &ready) != 0)
        return ZCFW_OK; /* an edge came in (or an error, seen at the next poll) */
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        if (enc->cfg[a].enabled && ab[a] != enc->quad[a].ab) {
            enc->quad[a].ab = (uint8_t)ab[a];
            enc->resyncs[a]++;
        }
    return ZCFW_OK;
}

int zcfw_encoders_poll(zcfw_encoders *enc, int timeout_ms)
{
    enum { PER_LINE = 16 };
    struct gpiod_line_bulk all, ready;
    struct gpiod_line_event ev[PER_LINE];
    zcfw_edge edges[ZCFW_AXIS_COUNT * 3 * PER_LINE];
    struct timespec to = {timeout_ms / 1000, (long)(timeout_ms % 1000) * 1000000L};
    size_t n = 0;
    int rc;
    gpiod_line_bulk_init(&all);
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        for (int r = 0; r < 3; r++)
            if (enc->line[a][r] != NULL)
                gpiod_line_bulk_add(&all, enc->line[a][r]);
    if (gpiod_line_bulk_num_lines(&all) == 0)
        return ZCFW_ERR_IO;
    rc = gpiod_line_event_wait_bulk(&all, &to, &ready);
    if (rc < 0) {
        snprintf(enc->err, sizeof enc->err, "%s: waiting for edge events failed (%s)",
                 enc->chip_name, strerror(errno));
        return ZCFW_ERR_IO;
    }
    if (rc == 0)
        return check_levels(enc, &all);
    for (unsigned i = 0; i < gpiod_line_bulk_num_lines(&ready); i++) {
        struct gpiod_line *l = gpiod_line_bulk_get_line(&ready, i);
        int got = gpiod_line_event_read_multiple(l, ev, PER_LINE);
        if (got < 0) {
            snprintf(enc->err, sizeof enc->err, "%s: reading edge events failed (%s)",
                     enc->chip_name, strerror(errno));
            return ZCFW_ERR_IO;
        }
        enc->full_reads += got == PER_LINE;
        for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
            for (int r = 0; r < 3; r++)
                if (enc->line[a][r] == l)
                    for (int k = 0; k < got; k++) {
                        zcfw_edge *e = &edges[n++];
                        e->t_ns = (uint64_t)ev[k].ts.tv_sec * 1000000000u + (uint64_t)ev[k].ts.tv_nsec;
                        e->axis = (uint8_t)a;
                        e->line = (uint8_t)r;
                        e->level = ev[k].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
                    }
    }
    zcfw_edges_sort(edges, n);
    zcfw_edges_apply(edges, n, enc->quad, ZCFW_AXIS_COUNT);
    enc->events += n;
    return (int)n;
}

void zcfw_encoders_close(zcfw_encoders *enc)
{
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        for (int r = 0; r < 3; r++)
            if (enc->line[a][r] != NULL) {
                gpiod_line_release(enc->line[a][r]);
                enc->line[a][r] = NULL;
            }
    if (enc->chip != NULL) {
        gpiod_chip_close(enc->chip);
        enc->chip = NULL;
    }
}
