/* VISCA inquiries with timeouts, resynchronisation and reconnection; see zcfw/visca_port.h. */
#include "zcfw/visca_port.h"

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

int zcfw_visca_port_open(zcfw_visca_port *p, const char *path, unsigned baud, unsigned address)
{
    int rc;
    memset(p, 0, sizeof *p);
    p->address = address;
    p->timeout_ms = 200;
    p->retries = 1;
    p->reconnect_ms = 100;
    p->reconnect_wait_ms = 2000;
    zcfw_visca_rx_init(&p->rx);
    if (address < 1 || address > 7) {
        p->serial.fd = -1;
        snprintf(p->err, sizeof p->err, "VISCA address %u out of range 1..7", address);
        return ZCFW_ERR_INVAL;
    }
    rc = zcfw_serial_open(&p->serial, path, baud);
    if (rc != ZCFW_OK)
        snprintf(p->err, sizeof p->err, "%s", p->serial.err);
    return rc;
}

void zcfw_visca_port_close(zcfw_visca_port *p)
{
    zcfw_serial_close(&p->serial);
}

/* Reopen after a hang-up, retrying until reconnect_wait_ms has passed. */
static int reconnect(zcfw_visca_port *p)
{
    int64_t deadline = zcfw_monotonic_ms() + p->reconnect_wait_ms;
    for (;;) {
        if (zcfw_serial_reopen(&p->serial) == ZCFW_OK) {
            p->reconnects++;
            zcfw_visca_rx_init(&p->rx);
            return ZCFW_OK;
        }
        if (zcfw_monotonic_ms() + p->reconnect_ms > deadline) {
            snprintf(p->err, sizeof p->err, "%s: hung up and did not come back within %d ms (%s)",
                     p->serial.path, p->reconnect_wait_ms, p->serial.err);
            return ZCFW_ERR_HANGUP;
        }
        sleep_ms(p->reconnect_ms);
    }
}

/* Send one inquiry and wait for its reply: one attempt, no retry. */
static int attempt(zcfw_visca_port *p, zcfw_visca_inq which, zcfw_visca_lens *out)
{
    uint8_t pkt[ZCFW_VISCA_MAX_PACKET], in[64];
    size_t n, got, used;
    int64_t deadline;
    int rc;
    zcfw_visca_inquiry(p->address, which, pkt, sizeof pkt, &n);
    zcfw_visca_rx_init(&p->rx);
    if ((rc = zcfw_serial_flush_input(&p->serial)) != ZCFW_OK ||
        (rc = zcfw_serial_write(&p->serial, pkt, n, p->timeout_ms)) != ZCFW_OK)
        return rc;
    deadline = zcfw_monotonic_ms() + p->timeout_ms;
    for (;;) {
        int64_t left = deadline - zcfw_monotonic_ms();
        const uint8_t *at = in;
        if (left <= 0)
            return ZCFW_ERR_TIMEOUT;
        rc = zcfw_serial_read(&p->serial, in, sizeof in, (int)left, &got);
        if (rc != ZCFW_OK)
            return rc;
        while (got > 0) {
            zcfw_visca_reply r;
            int complete = zcfw_visca_rx_feed(&p->rx, at, got, &used, &r);
            at += used;
            got -= used;
            if (complete != 1 || r.sender != p->address || r.kind == ZCFW_VISCA_ACK ||
                r.kind == ZCFW_VISCA_NET_CHANGE)
                continue;
            rc = zcfw_visca_position(&r, which, out);
            if (rc == ZCFW_ERR_VISCA) {
                p->last_error = r.error;
                snprintf(p->err, sizeof p->err, "%s: camera %u answered the %s inquiry with %s",
                         p->serial.path, p->address, inq_names[which],
                         zcfw_visca_error_str(r.error));
                return rc;
            }
            if (rc == ZCFW_OK)
                return rc;
            /* a completion that is not this inquiry's reply (a late one): keep waiting */
        }
    }
}

int zcfw_visca_port_inquire(zcfw_visca_port *p, zcfw_visca_inq which, zcfw_visca_lens *out)
{
    int tries = 0, reconnected = 0, rc;
    if (p == NULL || out == NULL || (unsigned)which > 3)
        return ZCFW_ERR_INVAL;
    p->err[0] = '\0';
    for (;;) {
        if (p->serial.fd < 0)
            rc = ZCFW_ERR_HANGUP;
        else
            rc = attempt(p, which, out);
        if (rc == ZCFW_ERR_TIMEOUT) {
            p->timeouts++;
            if (tries++ < p->retries)
                continue;
            snprintf(p->err, sizeof p->err,
                     "%s: no reply from camera %u to the %s inquiry within %d ms (%d attempts)",
                     p->serial.path, p->address, inq_names[which], p->timeout_ms, tries);
            return rc;
        }
        if (rc == ZCFW_ERR_HANGUP) {
            p->hangups++;
            if (reconnected++ > 0 || reconnect(p) != ZCFW_OK) {
                if (p->err[0] == '\0')
                    snprintf(p->err, sizeof p->err, "%s: device hung up", p->serial.path);
                return ZCFW_ERR_HANGUP;
            }
            continue;
        }
        if (rc == ZCFW_ERR_IO)
            snprintf(p->err, sizeof p->err, "%s", p->serial.err);
        return rc;
    }
}

int zcfw_visca_port_read_lens(zcfw_visca_port *p, int use_block, int with_iris,
                              zcfw_visca_lens *out)
{
    zcfw_visca_lens a, b;
    int rc;
    if (use_block) {
        if ((rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_LENS_BLOCK, &a)) != ZCFW_OK)
            return rc;
    } else {
        if ((rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_ZOOM, &a)) != ZCFW_OK ||
            (rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_FOCUS, &b)) != ZCFW_OK)
            return rc;
        a.focus = b.focus;
        a.has_focus = 1;
    }
    if (with_iris) {
        if ((rc = zcfw_visca_port_inquire(p, ZCFW_VISCA_INQ_IRIS, &b)) != ZCFW_OK)
            return rc;
        a.iris = b.iris;
        a.has_iris = 1;
    }
    *out = a;
    return ZCFW_OK;
}
