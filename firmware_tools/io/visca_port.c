/* VISCA inquiries over serial, UDP and TCP with reply matching, timeouts, retransmission,
 * reconnection and the lens block fallback; see zcfw/visca_port.h. */
#include "zcfw/visca_port.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static const char *const inq_names[4] = {"zoom position", "focus position", "iris position",
                                         "lens block"};

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

const char *zcfw_visca_port_name(const zcfw_visca_port *p)
{
    return p->kind == ZCFW_PORT_SERIAL ? p->serial.path : p->net.name;
}

static int is_stream(const zcfw_visca_port *p)
{
    return p->kind != ZCFW_PORT_UDP;
}

/* Append one line to the notices. */
static void notice(zcfw_visca_port *p, const char *fmt, ...)
{
    size_t n = strlen(p->notice);
    va_list ap;
    if (n + 2 >= sizeof p->notice)
        return;
    va_start(ap, fmt);
    vsnprintf(p->notice + n, sizeof p->notice - n - 1, fmt, ap);
    va_end(ap);
    n = strlen(p->notice);
    p->notice[n] = '\n';
    p->notice[n + 1] = '\0';
}

/* ------------------------------------------------------------------ transport */

static int t_open(zcfw_visca_port *p)
{
    int rc;
    if (p->kind == ZCFW_PORT_SERIAL) {
        rc = zcfw_serial_reopen(&p->serial);
        if (rc == ZCFW_OK)
            rc = zcfw_serial_flush_input(&p->serial);
        return rc;
    }
    return zcfw_net_reopen(&p->net, p->timeout_ms > 1000 ? p->timeout_ms : 1000);
}

static int t_is_open(const zcfw_visca_port *p)
{
    return p->kind == ZCFW_PORT_SERIAL ? p->serial.fd >= 0 : p->net.fd >= 0;
}

static const char *t_err(const zcfw_visca_port *p)
{
    return p->kind == ZCFW_PORT_SERIAL ? p->serial.err : p->net.err;
}

static int t_write(zcfw_visca_port *p, const uint8_t *b, size_t n)
{
    return p->kind == ZCFW_PORT_SERIAL ? zcfw_serial_write(&p->serial, b, n, p->timeout_ms)
                                       : zcfw_net_send(&p->net, b, n, p->timeout_ms);
}

static int t_read(zcfw_visca_port *p, uint8_t *b, size_t cap, int timeout_ms, size_t *got)
{
    return p->kind == ZCFW_PORT_SERIAL ? zcfw_serial_read(&p->serial, b, cap, timeout_ms, got)
                                       : zcfw_net_recv(&p->net, b, cap, timeout_ms, got);
}

int zcfw_visca_port_open(zcfw_visca_port *p, const char *source, unsigned baud, unsigned address)
{
    int rc;
    memset(p, 0, sizeof *p);
    p->serial.fd = -1;
    p->net.fd = -1;
    p->address = address;
    p->timeout_ms = ZCFW_VISCA_TIMEOUT_MS;
    p->retries = 1;
    p->reconnect_ms = 100;
    p->reconnect_wait_ms = 2000;
    zcfw_visca_rx_init(&p->rx);
    if (source == NULL) {
        snprintf(p->err, sizeof p->err, "no lens source given");
        return ZCFW_ERR_INVAL;
    }
    if (address < 1 || address > 7) {
        snprintf(p->err, sizeof p->err, "VISCA address %u out of range 1..7", address);
        return ZCFW_ERR_INVAL;
    }
    if (zcfw_net_is_spec(source)) {
        rc = zcfw_net_open(&p->net, source, 1000);
        p->kind = p->net.kind == ZCFW_NET_UDP ? ZCFW_PORT_UDP : ZCFW_PORT_TCP;
        if (rc != ZCFW_OK) {
            snprintf(p->err, sizeof p->err, "%s", p->net.err);
            return rc;
        }
    } else {
        p->kind = ZCFW_PORT_SERIAL;
        rc = zcfw_serial_open(&p->serial, source, baud);
        if (rc == ZCFW_OK)
            rc = zcfw_serial_flush_input(&p->serial);
        if (rc != ZCFW_OK) {
            snprintf(p->err, sizeof p->err, "%s", p->serial.err);
            return rc;
        }
    }
    zcfw_visca_link_init(&p->link, address, is_stream(p) ? ZCFW_LINK_STREAM : ZCFW_LINK_IP, 0);
    p->settle = is_stream(p);
    return ZCFW_OK;
}

void zcfw_visca_port_close(zcfw_visca_port *p)
{
    zcfw_serial_close(&p->serial);
    zcfw_net_close(&p->net);
}

/* Reopen after a hang-up, retrying until reconnect_wait_ms has passed. */
static int reconnect(zcfw_visca_port *p)
{
    int64_t deadline = zcfw_monotonic_ms() + p->reconnect_wait_ms;
    for (;;) {
        if (t_open(p) == ZCFW_OK) {
            p->reconnects++;
            zcfw_visca_rx_init(&p->rx);
            zcfw_visca_link_reconnected(&p->link);
            p->settle = is_stream(p);
            if (p->block < 0)
                p->block = 0; /* another camera may be there now: try the block again */
            return ZCFW_OK;
        }
        if (zcfw_monotonic_ms() + p->reconnect_ms > deadline) {
            snprintf(p->err, sizeof p->err, "%s: hung up and did not come back within %d ms (%.300s)",
                     zcfw_visca_port_name(p), p->reconnect_wait_ms, t_err(p));
            return ZCFW_ERR_HANGUP;
        }
        sleep_ms(p->reconnect_ms);
    }
}

/* ------------------------------------------------------------------ one inquiry */

static void note_late(zcfw_visca_port *p, int64_t now)
{
    int64_t dt = now - p->pending_sent_ms;
    p->late++;
    if (p->pending_sent_ms > 0 && dt > p->late_max_ms)
        p->late_max_ms = dt;
    if (!p->late_reported) {
        p->late_reported = 1;
        if (p->pending_sent_ms > 0)
            notice(p, "%s: camera %u answered an inquiry %lld ms after it was sent, later than "
                   "the %d ms timeout: late replies are dropped, never taken for another "
                   "inquiry, and counted (raise --timeout if the camera is just slow)",
                   zcfw_visca_port_name(p), p->address, (long long)dt, p->timeout_ms);
        else
            notice(p, "%s: camera %u sent a reply to an earlier, timed-out message: late "
                   "replies are dropped, never taken for another inquiry, and counted",
                   zcfw_visca_port_name(p), p->address);
    }
}

/*
 * The quiet period that resynchronises a camera without CAM_VersionInq and CAM_PowerInq:
 * four timeouts, and twice the latest late reply seen up to 25 timeouts (a reply later
 * than that would be misread; see zcfw/visca_link.h).
 */
static int64_t quiet_ms(const zcfw_visca_port *p)
{
    int64_t q = 4 * (int64_t)p->timeout_ms, cap = 25 * (int64_t)p->timeout_ms;
    int64_t late2 = 2 * p->late_max_ms < cap ? 2 * p->late_max_ms : cap;
    return late2 > q ? late2 : q;
}

/* Handle one link event; 1 = done with *rc set, 0 = keep waiting, 2 = request again. */
static int on_event(zcfw_visca_port *p, int ev, zcfw_visca_inq which, int64_t now, int *rc)
{
    switch (ev) {
    case ZCFW_LINK_POSITION:
        *rc = ZCFW_OK;
        return 1;
    case ZCFW_LINK_CAMERA_ERROR:
        p->last_error = p->link.error;
        snprintf(p->err, sizeof p->err, "%s: camera %u answered the %s inquiry with %s",
                 zcfw_visca_port_name(p), p->address, inq_names[which],
                 zcfw_visca_error_str(p->link.error));
        *rc = ZCFW_ERR_VISCA;
        return 1;
    case ZCFW_LINK_READY:
    case ZCFW_LINK_REQUEST_AGAIN:
        return 2;
    case ZCFW_LINK_LATE:
        note_late(p, now);
        return 0;
    case ZCFW_LINK_LATE_READY:
        note_late(p, now);
        return 2;
    default:
        return 0;
    }
}

/*
 * Drop whatever arrives until the line was quiet for two timeouts (at most 20 timeouts in
 * all: a line that never goes quiet is left to the barrier).
 */
static int settle(zcfw_visca_port *p)
{
    uint8_t in[256];
    size_t got;
    int64_t end = zcfw_monotonic_ms() + 20 * (int64_t)p->timeout_ms;
    for (;;) {
        int rc = t_read(p, in, sizeof in, 2 * p->timeout_ms, &got);
        if (rc == ZCFW_ERR_TIMEOUT)
            break;
        if (rc != ZCFW_OK)
            return rc;
        p->settled_bytes += (uint32_t)got;
        if (zcfw_monotonic_ms() >= end) {
            p->link.synced = 0; /* still talking: resynchronise with a barrier */
            p->link.mark = p->link.barriers_sent;
            break;
        }
    }
    p->settle = 0;
    zcfw_visca_rx_init(&p->rx);
    return ZCFW_OK;
}

/*
 * Stream: feed got bytes of in through the receiver and the link, all of them: after the
 * inquiry's answer (or READY) the rest is still counted (barrier replies) and noted (late
 * replies), never taken. Returns 1 (answered, *rc set), 2 (request again) or 0.
 */
static int feed(zcfw_visca_port *p, const uint8_t *in, size_t got, zcfw_visca_inq which,
                int64_t now, zcfw_visca_lens *out, int *rc)
{
    int result = 0;
    zcfw_visca_lens spare;
    while (got > 0) {
        zcfw_visca_reply r;
        size_t used;
        int ev, done;
        int complete = zcfw_visca_rx_feed(&p->rx, in, got, &used, &r);
        in += used;
        got -= used;
        if (complete != 1)
            continue;
        ev = zcfw_visca_link_reply(&p->link, &r, result ? &spare : out);
        if (result != 0) {
            if (ev == ZCFW_LINK_LATE || ev == ZCFW_LINK_LATE_READY)
                note_late(p, now);
            continue;
        }
        done = on_event(p, ev, which, now, rc);
        if (done != 0)
            result = done;
    }
    return result;
}

/*
 * Stream: barriers unanswered for 10 s and 50 timeouts are lost (the camera never got
 * them); so are those older than the last 32 sent.
 */
static void expire_barriers(zcfw_visca_port *p)
{
    int64_t age = 50 * (int64_t)p->timeout_ms, now = zcfw_monotonic_ms();
    uint32_t n = 0;
    if (age < 10000)
        age = 10000;
    while (p->link.barriers_sent - p->link.barriers_seen > n) {
        uint32_t k = p->link.barriers_seen + n; /* the oldest unanswered, numbered from 0 */
        if (p->link.barriers_sent - k <= 32u && now - p->barrier_ms[k % 32u] < age)
            break;
        n++;
    }
    if (n > 0) {
        p->barriers_lost += n;
        zcfw_visca_link_barriers_lost(&p->link, n);
    }
}

/* Stream: read what is buffered, without waiting, through feed() (state idle). */
static int drain(zcfw_visca_port *p)
{
    uint8_t in[256];
    size_t got;
    for (;;) {
        int rc = t_read(p, in, sizeof in, 0, &got), ignored;
        zcfw_visca_lens spare;
        if (rc == ZCFW_ERR_TIMEOUT)
            break;
        if (rc != ZCFW_OK)
            return rc;
        (void)feed(p, in, got, ZCFW_VISCA_INQ_ZOOM, zcfw_monotonic_ms(), &spare, &ignored);
    }
    zcfw_visca_rx_init(&p->rx);
    return ZCFW_OK;
}

/*
 * Send what the link asks for (barrier/RESET first when unsynchronised, then the
 * inquiry) and wait for the inquiry's answer: one attempt, each message within
 * timeout_ms. Returns ZCFW_OK, ZCFW_ERR_VISCA, ZCFW_ERR_TIMEOUT (*what = the message that
 * timed out), ZCFW_ERR_HANGUP, ZCFW_ERR_IO.
 */
static int attempt(zcfw_visca_port *p, zcfw_visca_inq which, zcfw_visca_lens *out, int *what)
{
    uint8_t msg[ZCFW_VISCAIP_MAX_MESSAGE], in[256];
    size_t mlen, got;
    int rc, sent, requests = 0;
    const int resend_ms = p->timeout_ms / 3 > 0 ? p->timeout_ms / 3 : 1;
    if (p->settle && (rc = settle(p)) != ZCFW_OK)
        return rc;
next_request:
    if (++requests > 6) { /* the camera keeps asking for a new request: give up this attempt */
        *what = ZCFW_LINK_SENT_INQUIRY;
        zcfw_visca_link_timeout(&p->link);
        return ZCFW_ERR_TIMEOUT;
    }
    /* stream: what is buffered goes through the link before anything is sent (barrier
     * replies are counted, late replies noted; nothing of it can answer what we send next),
     * then a partial packet is dropped */
    if (is_stream(p) && (rc = drain(p)) != ZCFW_OK)
        return rc;
    if (is_stream(p))
        expire_barriers(p);
    if ((rc = zcfw_visca_link_request(&p->link, which, msg, sizeof msg, &mlen, &sent)) != ZCFW_OK)
        return rc;
    *what = sent;
    if (sent == ZCFW_LINK_SENT_BARRIER)
        p->barrier_ms[(p->link.barriers_sent - 1u) % 32u] = zcfw_monotonic_ms();
    if (mlen > 0 && (rc = t_write(p, msg, mlen)) != ZCFW_OK)
        return rc;
    {
        int64_t sent_ms = zcfw_monotonic_ms(), deadline = sent_ms + p->timeout_ms;
        if (sent == ZCFW_LINK_SENT_NOTHING)
            deadline = sent_ms + quiet_ms(p);
        int64_t resend_at = is_stream(p) ? deadline : sent_ms + resend_ms;
        for (;;) {
            int64_t now = zcfw_monotonic_ms(), until;
            if (now >= deadline) {
                if (zcfw_visca_link_timeout(&p->link))
                    goto next_request; /* a quiet line ended the barrier */
                if (sent == ZCFW_LINK_SENT_INQUIRY)
                    p->pending_sent_ms = sent_ms;
                return ZCFW_ERR_TIMEOUT;
            }
            if (now >= resend_at) { /* UDP: the datagram or its reply may be lost */
                if ((rc = t_write(p, msg, mlen)) != ZCFW_OK)
                    return rc;
                p->retransmits++;
                resend_at = now + resend_ms;
            }
            until = resend_at < deadline ? resend_at : deadline;
            rc = t_read(p, in, sizeof in, (int)(until - now), &got);
            if (rc == ZCFW_ERR_TIMEOUT)
                continue;
            if (rc != ZCFW_OK)
                return rc;
            now = zcfw_monotonic_ms();
            if (!is_stream(p)) {
                int ev = zcfw_visca_link_datagram(&p->link, in, got, out), done;
                if ((done = on_event(p, ev, which, now, &rc)) == 1)
                    return rc;
                if (done == 2)
                    goto next_request;
                continue;
            }
            {
                int done = feed(p, in, got, which, now, out, &rc);
                if (done == 1)
                    return rc;
                if (done == 2)
                    goto next_request;
                if (p->link.state == ZCFW_LINK_WAIT_QUIET)
                    deadline = now + quiet_ms(p); /* quiet: silence since the last reply */
            }
        }
    }
}

int zcfw_visca_port_inquire(zcfw_visca_port *p, zcfw_visca_inq which, zcfw_visca_lens *out)
{
    int tries = 0, reconnected = 0, rc, what = ZCFW_LINK_SENT_INQUIRY;
    zcfw_visca_lens got;
    if (p == NULL || out == NULL || (unsigned)which > ZCFW_VISCA_INQ_LENS_BLOCK)
        return ZCFW_ERR_INVAL;
    p->err[0] = '\0';
    for (;;) {
        if (!t_is_open(p))
            rc = ZCFW_ERR_HANGUP;
        else
            rc = attempt(p, which, &got, &what);
        if (rc == ZCFW_OK) {
            *out = got;
            return rc;
        }
        if (rc == ZCFW_ERR_TIMEOUT) {
            p->timeouts++;
            if (tries++ < p->retries)
                continue;
            snprintf(p->err, sizeof p->err,
                     "%s: no reply from camera %u to the %s%s within %d ms (%d attempts)",
                     zcfw_visca_port_name(p), p->address,
                     what == ZCFW_LINK_SENT_INQUIRY ? inq_names[which]
                     : what == ZCFW_LINK_SENT_BARRIER ? "inquiry that resynchronises the line (CAM_VersionInq/CAM_PowerInq)"
                     : what == ZCFW_LINK_SENT_NOTHING ? "timed-out inquiry, nor a quiet line,"
                                                      : "sequence number RESET",
                     what == ZCFW_LINK_SENT_INQUIRY ? " inquiry" : "", p->timeout_ms, tries);
            return rc;
        }
        if (rc == ZCFW_ERR_HANGUP) {
            p->hangups++;
            if (reconnected++ > 0 || reconnect(p) != ZCFW_OK) {
                if (p->err[0] == '\0')
                    snprintf(p->err, sizeof p->err, "%s: device hung up", zcfw_visca_port_name(p));
                return ZCFW_ERR_HANGUP;
            }
            continue;
        }
        if (rc == ZCFW_ERR_IO)
            snprintf(p->err, sizeof p->err, "%s", t_err(p));
        return rc;
    }
}

static void fall_back(zcfw_visca_port *p, const char *why)
{
    p->block = -1;
    p->fallbacks++;
    notice(p, "%s: camera %u %s: reading zoom and focus with separate inquiries on this "
           "connection (the block inquiry is tried again after a reconnection)",
           zcfw_visca_port_name(p), p->address, why);
}

int zcfw_visca_port_read_lens(zcfw_visca_port *p, int use_block, int with_iris,
                              zcfw_visca_lens *out)
{
    zcfw_visca_lens a, b;
    int rc, have_zoom = 0;
    if (p == NULL || out == NULL)
        return ZCFW_ERR_INVAL;
    if (use_block && p->block >= 0) {
        rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_LENS_BLOCK, &a);
        if (rc == ZCFW_OK) {
            p->block = 1;
            goto iris;
        }
        if (rc == ZCFW_ERR_VISCA && (p->last_error == ZCFW_VISCA_E_SYNTAX ||
                                     p->last_error == ZCFW_VISCA_E_NOT_EXECUTABLE)) {
            char why[80];
            snprintf(why, sizeof why, "refused the lens block inquiry (%s)",
                     zcfw_visca_error_str(p->last_error));
            fall_back(p, why);
        } else if (rc == ZCFW_ERR_TIMEOUT && p->block == 0) {
            char err[sizeof p->err];
            /* unanswered: if the zoom inquiry is answered, the camera ignores the block */
            snprintf(err, sizeof err, "%s", p->err);
            if (zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_ZOOM, &a) != ZCFW_OK) {
                snprintf(p->err, sizeof p->err, "%s", err);
                return rc;
            }
            have_zoom = 1;
            fall_back(p, "did not answer the lens block inquiry but answers the zoom inquiry");
        } else {
            return rc;
        }
    }
    if (!have_zoom && (rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_ZOOM, &a)) != ZCFW_OK)
        return rc;
    if ((rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_FOCUS, &b)) != ZCFW_OK)
        return rc;
    a.focus = b.focus;
    a.has_focus = 1;
iris:
    if (with_iris) {
        if ((rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_IRIS, &b)) != ZCFW_OK)
            return rc;
        a.iris = b.iris;
        a.has_iris = 1;
    }
    *out = a;
    return ZCFW_OK;
}
