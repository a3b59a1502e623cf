/* Position sources for the tools: encoders or VISCA lens; see zcfw/source.h. */
#include "zcfw/source.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "zcfw/cli.h"
#include "zcfw/files.h"

void zcfw_source_opts_init(zcfw_source_opts *o)
{
    memset(o, 0, sizeof *o);
    o->address = 1;
    o->baud = 9600;
    o->timeout_ms = ZCFW_VISCA_TIMEOUT_MS;
    o->units = ZCFW_UNITS_COUNTS;
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        o->axis[a].index = -1;
}

int zcfw_source_is_flag(const char *name)
{
    return strcmp(name, "--lens-iris") == 0 || strcmp(name, "--no-block") == 0 ||
           strcmp(name, "--home") == 0;
}

/* "A,B" or "A,B,INDEX", offsets 0..1023. */
static int parse_lines(const char *v, zcfw_gpio_axis_cfg *c)
{
    unsigned long x[3];
    int n = 0;
    const char *p = v;
    for (;;) {
        char *end;
        if (n == 3 || *p < '0' || *p > '9')
            return 0;
        x[n++] = strtoul(p, &end, 10);
        if (x[n - 1] > 1023 || (*end != '\0' && *end != ','))
            return 0;
        if (*end == '\0')
            break;
        p = end + 1;
    }
    if (n < 2)
        return 0;
    c->enabled = 1;
    c->a = (unsigned)x[0];
    c->b = (unsigned)x[1];
    c->index = n == 3 ? (int)x[2] : -1;
    return 1;
}

int zcfw_source_option(zcfw_source_opts *o, const char *name, const char *value, char *err,
                       size_t cap)
{
    static const char *const axis_opts[ZCFW_AXIS_COUNT] = {"--zoom", "--focus", "--iris"};
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        if (strcmp(name, axis_opts[a]) == 0) {
            if (!parse_lines(value, &o->axis[a])) {
                snprintf(err, cap, "%s %s: expected A,B or A,B,INDEX line offsets (0..1023)",
                         name, value);
                return ZCFW_ERR_INVAL;
            }
            return 1;
        }
    if (strcmp(name, "--chip") == 0) {
        o->chip = value;
    } else if (strcmp(name, "--encoders") == 0) {
        zcfw_cli_deprecated("--encoders", "--chip");
        o->chip = value;
    } else if (strcmp(name, "--port") == 0) {
        o->port = value;
    } else if (strcmp(name, "--lens") == 0) {
        if (strncmp(value, "visca:", 6) != 0 || value[6] == '\0') {
            snprintf(err, cap, "--lens %s: expected visca:SOURCE, SOURCE a tty path, "
                     "udp:HOST[:PORT] or tcp:HOST:PORT", value);
            return ZCFW_ERR_INVAL;
        }
        o->port = value + 6;
    } else if (strcmp(name, "--timeout") == 0) {
        if (!zcfw_cli_unsigned(value, 1, 60000, &o->timeout_ms)) {
            snprintf(err, cap, "--timeout %s: expected milliseconds 1..60000 per lens reply", value);
            return ZCFW_ERR_INVAL;
        }
    } else if (strcmp(name, "--address") == 0) {
        if (!zcfw_cli_unsigned(value, 1, 7, &o->address)) {
            snprintf(err, cap, "--address %s: expected a VISCA address 1..7", value);
            return ZCFW_ERR_INVAL;
        }
    } else if (strcmp(name, "--baud") == 0) {
        if (!zcfw_cli_unsigned(value, 1, 1000000, &o->baud) || !zcfw_serial_baud_ok(o->baud)) {
            snprintf(err, cap, "--baud %s: expected 9600, 19200 or 38400", value);
            return ZCFW_ERR_INVAL;
        }
    } else if (strcmp(name, "--axes") == 0) {
        o->axes_file = value;
    } else if (strcmp(name, "--units") == 0) {
        if (strcmp(value, "counts") == 0)
            o->units = ZCFW_UNITS_COUNTS;
        else if (strcmp(value, "steps") == 0)
            o->units = ZCFW_UNITS_STEPS;
        else if (strcmp(value, "norm") == 0)
            o->units = ZCFW_UNITS_NORM;
        else {
            snprintf(err, cap, "--units %s: expected counts, steps or norm", value);
            return ZCFW_ERR_INVAL;
        }
    } else if (strcmp(name, "--lens-iris") == 0) {
        o->lens_iris = 1;
    } else if (strcmp(name, "--no-block") == 0) {
        o->no_block = 1;
    } else if (strcmp(name, "--home") == 0) {
        o->home = 1;
    } else {
        return 0;
    }
    return 1;
}

static int src_fail(zcfw_source *s, int code, const char *msg)
{
    snprintf(s->err, sizeof s->err, "%s", msg);
    return code;
}

int zcfw_source_open(zcfw_source *s, const zcfw_source_opts *o)
{
    int any_axis = 0, rc;
    memset(s, 0, sizeof *s);
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        zcfw_axis_init(&s->axis[a]);
        any_axis |= o->axis[a].enabled;
    }
    s->units = o->units;
    s->lens_iris = o->lens_iris;
    s->use_block = !o->no_block;
    if ((o->chip != NULL || any_axis) && o->port != NULL)
        return src_fail(s, ZCFW_ERR_INVAL, "give either encoders (--chip/--encoders with "
                                           "--zoom/--focus) or a lens (--port/--lens), not both");
    if (o->chip == NULL && !any_axis && o->port == NULL)
        return src_fail(s, ZCFW_ERR_INVAL, "no position source: give --chip CHIP --zoom A,B "
                                           "[--focus A,B] or --port /dev/ttyXXX");
    if (o->chip != NULL && !any_axis)
        return src_fail(s, ZCFW_ERR_INVAL, "encoders need at least one of --zoom, --focus, --iris");
    if (o->chip == NULL && any_axis)
        return src_fail(s, ZCFW_ERR_INVAL, "encoder lines given without --chip/--encoders CHIP");
    if (o->axes_file != NULL &&
        (rc = zcfw_axes_load(o->axes_file, s->axis, s->has_axis, s->err, sizeof s->err)) != ZCFW_OK)
        return rc;
    /* usage checks before any device is touched: norm needs end stops and steps the counts per
     * step of every measured axis (never an assumed 1 count per step), --home an index line */
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        int measured = o->port == NULL ? o->axis[a].enabled : (a < 2 || o->lens_iris);
        if (measured && s->units != ZCFW_UNITS_COUNTS && !s->has_axis[a]) {
            snprintf(s->err, sizeof s->err, "--units %s needs %s for %s: give --axes FILE with a %s row",
                     s->units == ZCFW_UNITS_NORM ? "norm" : "steps",
                     s->units == ZCFW_UNITS_NORM ? "end stops" : "counts per step", zcfw_axis_name(a),
                     zcfw_axis_name(a));
            return ZCFW_ERR_INVAL;
        }
    }
    if (o->home && (o->port != NULL || !((o->axis[0].enabled && o->axis[0].index >= 0) ||
                                         (o->axis[1].enabled && o->axis[1].index >= 0) ||
                                         (o->axis[2].enabled && o->axis[2].index >= 0))))
        return src_fail(s, ZCFW_ERR_INVAL, "--home needs an encoder index line (--zoom A,B,INDEX)");
    if (o->port != NULL) {
        if (zcfw_net_is_spec(o->port)) { /* a spelling error is a usage error */
            int kind;
            char host[256];
            unsigned port;
            if (zcfw_net_parse(o->port, &kind, host, sizeof host, &port, s->err,
                               sizeof s->err) != ZCFW_OK)
                return ZCFW_ERR_INVAL;
        }
        rc = zcfw_visca_port_open(&s->lens, o->port, o->baud, o->address);
        if (rc != ZCFW_OK)
            return src_fail(s, rc == ZCFW_ERR_INVAL ? ZCFW_ERR_IO : rc, s->lens.err);
        s->lens.timeout_ms = (int)o->timeout_ms;
        s->kind = 2;
    } else {
        rc = zcfw_encoders_open(&s->enc, o->chip, o->axis, "zoomcal");
        if (rc != ZCFW_OK)
            return src_fail(s, rc, s->enc.err);
        s->kind = 1;
        for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
            if (o->home && o->axis[a].enabled && o->axis[a].index >= 0)
                zcfw_quad_arm_index(&s->enc.quad[a]);
    }
    return ZCFW_OK;
}

int zcfw_source_convert(const zcfw_source *s, int axis, int64_t raw, double *value,
                        uint8_t *clamped)
{
    zc_real v = 0;
    int rc = ZCFW_OK;
    *clamped = 0;
    if (s->units == ZCFW_UNITS_COUNTS) {
        *value = (double)raw;
        return ZCFW_OK;
    }
    if (s->units == ZCFW_UNITS_STEPS)
        rc = zcfw_axis_steps(&s->axis[axis], raw, &v);
    else
        rc = zcfw_axis_normalize(&s->axis[axis], raw, &v);
    if (rc < 0)
        return rc;
    *clamped = rc == ZCFW_WARN_CLAMPED;
    *value = (double)v;
    return ZCFW_OK;
}

int64_t zcfw_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int zcfw_source_read(zcfw_source *s, zcfw_positions *p)
{
    int rc;
    memset(p, 0, sizeof *p);
    if (s->kind == 1) {
        while ((rc = zcfw_encoders_poll(&s->enc, 0)) > 0)
            ;
        if (rc < 0)
            return src_fail(s, rc, s->enc.err);
        for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
            if (s->enc.cfg[a].enabled) {
                p->has[a] = 1;
                p->raw[a] = s->enc.quad[a].count;
            }
    } else if (s->kind == 2) {
        zcfw_visca_lens l;
        rc = zcfw_visca_port_read_lens(&s->lens, s->use_block, s->lens_iris, &l);
        if (rc != ZCFW_OK)
            return src_fail(s, rc, s->lens.err);
        p->has[0] = l.has_zoom;
        p->raw[0] = l.zoom;
        p->has[1] = l.has_focus;
        p->raw[1] = l.focus;
        p->has[2] = l.has_iris;
        p->raw[2] = l.iris;
    } else {
        return src_fail(s, ZCFW_ERR_INVAL, "position source not open");
    }
    p->t_us = zcfw_wall_us();
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        if (p->has[a] && (rc = zcfw_source_convert(s, a, p->raw[a], &p->value[a],
                                                   &p->clamped[a])) != ZCFW_OK) {
            snprintf(s->err, sizeof s->err, "%s: cannot convert to the chosen units (%s)",
                     zcfw_axis_name(a), zcfw_status_str(rc));
            return rc;
        }
    return ZCFW_OK;
}

int zcfw_source_wait(zcfw_source *s, int64_t deadline_ms)
{
    for (;;) {
        int64_t left = deadline_ms - zcfw_monotonic_ms();
        if (left <= 0)
            return ZCFW_OK;
        if (s->kind == 1) {
            int rc = zcfw_encoders_poll(&s->enc, (int)left);
            if (rc < 0)
                return src_fail(s, rc, s->enc.err);
        } else {
            struct timespec ts = {(time_t)(left / 1000), (long)(left % 1000) * 1000000L};
            nanosleep(&ts, NULL);
        }
    }
}

void zcfw_source_print_notices(zcfw_source *s, const char *prog)
{
    char *line, *nl;
    if (s->kind != 2 || s->lens.notice[0] == '\0')
        return;
    for (line = s->lens.notice; (nl = strchr(line, '\n')) != NULL; line = nl + 1)
        fprintf(stderr, "%s: %.*s\n", prog, (int)(nl - line), line);
    s->lens.notice[0] = '\0';
}

void zcfw_source_print_summary(const zcfw_source *s, const char *prog)
{
    const zcfw_visca_port *p = &s->lens;
    if (s->kind != 2 || (p->late == 0 && p->timeouts == 0 && p->hangups == 0 &&
                         p->retransmits == 0 && p->link.stale == 0 && p->link.duplicates == 0))
        return;
    fprintf(stderr, "%s: %s: %u late replies dropped", prog, zcfw_visca_port_name(p), p->late);
    if (p->late_max_ms > 0)
        fprintf(stderr, " (latest %lld ms after its inquiry)", (long long)p->late_max_ms);
    fprintf(stderr, ", %u timeouts, %u hang-ups, %u reconnections", p->timeouts, p->hangups,
            p->reconnects);
    if (p->kind == ZCFW_PORT_UDP)
        fprintf(stderr, ", %u retransmissions, %u stale and %u duplicate replies dropped, "
                "%u sequence resets", p->retransmits, p->link.stale, p->link.duplicates,
                p->link.resets);
    fprintf(stderr, "\n");
}

void zcfw_source_close(zcfw_source *s)
{
    if (s->kind == 1)
        zcfw_encoders_close(&s->enc);
    else if (s->kind == 2)
        zcfw_visca_port_close(&s->lens);
    s->kind = 0;
}
