/*
 * VISCA position inquiries over a serial port: zcfw/visca.h's codec on zcfw/serial.h.
 *
 * One inquiry at a time: stale input is flushed, the inquiry written, and bytes are fed to
 * the resynchronising receiver until a reply from our camera completes or timeout_ms
 * passes. Replies from other addresses, ACKs and network-change notices are skipped. A
 * timeout is retried `retries` times. After a hang-up the port is reopened (same path,
 * every reconnect_ms for up to reconnect_wait_ms) and the inquiry repeated once.
 *
 * Limitation (VISCA itself): zoom and focus replies have the same shape, so a reply to an
 * earlier, timed-out inquiry arriving late could be taken for the current one. The input
 * flush before each inquiry and the lens block inquiry (one reply for both, of its own
 * length) keep this window small; the block inquiry is the default in zc-lens.
 */
#ifndef ZCFW_VISCA_PORT_H
#define ZCFW_VISCA_PORT_H

#include "zcfw/serial.h"
#include "zcfw/visca.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct zcfw_visca_port {
    zcfw_serial serial;
    zcfw_visca_rx rx;
    unsigned address;       /* camera 1..7 */
    int timeout_ms;         /* per reply; 200 by default (VISCA answers within ~100 ms) */
    int retries;            /* extra attempts after a timeout; 1 by default */
    int reconnect_ms;       /* pause between reopen attempts; 100 by default */
    int reconnect_wait_ms;  /* give up reconnecting after this; 2000 by default */
    uint8_t last_error;     /* VISCA error code of the last ZCFW_ERR_VISCA */
    uint32_t timeouts, hangups, reconnects; /* event counters */
    char err[700];          /* last error message */
} zcfw_visca_port;

/* Open the port (errors as zcfw_serial_open, message in p->err), defaults as above. */
int zcfw_visca_port_open(zcfw_visca_port *p, const char *path, unsigned baud, unsigned address);

void zcfw_visca_port_close(zcfw_visca_port *p);

/*
 * One inquiry; on success *out has the fields that inquiry returns. ZCFW_ERR_VISCA (the
 * camera's code in p->last_error), ZCFW_ERR_TIMEOUT, ZCFW_ERR_HANGUP (could not
 * reconnect), ZCFW_ERR_IO; p->err says what happened.
 */
int zcfw_visca_port_inquire(zcfw_visca_port *p, zcfw_visca_inq which, zcfw_visca_lens *out);

/*
 * Zoom and focus (lens block inquiry when use_block, else the two position inquiries),
 * plus iris when with_iris. Errors as zcfw_visca_port_inquire.
 */
int zcfw_visca_port_read_lens(zcfw_visca_port *p, int use_block, int with_iris,
                              zcfw_visca_lens *out);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_VISCA_PORT_H */
