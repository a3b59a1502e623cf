/*
 * VISCA position inquiries over a serial port, VISCA over IP (UDP) or a raw VISCA TCP
 * stream: zcfw/visca.h's codec and zcfw/visca_link.h's reply matching on zcfw/serial.h or
 * zcfw/net.h.
 *
 * A source is a tty path, "udp:HOST[:PORT]" or "tcp:HOST:PORT" (zcfw/net.h). One inquiry
 * at a time; a reply counts only when the link matched it to the inquiry outstanding, so
 * a late reply is never read as the answer to a different inquiry (zoom and focus replies
 * have the same shape): on a stream a barrier inquiry follows every timeout, over IP each
 * message has its own sequence number. Replies from other addresses, ACKs and
 * network-change notices are skipped. A timeout is retried `retries` times; over UDP the
 * message is also retransmitted (same sequence number) every timeout/3 within its
 * timeout. After a hang-up (serial line gone, TCP connection closed) the source is
 * reopened (every reconnect_ms for up to reconnect_wait_ms) and the inquiry repeated once.
 * Before the first inquiry on a stream connection (after open and every reconnection) the
 * line is settled: whatever arrives is dropped until it has been quiet for two timeouts,
 * so that replies to a previous session's inquiries still queued in the camera (a tool
 * restarted while the camera was busy) are not read as answers (`settled_bytes` counts
 * them).
 *
 * Things a tool should tell its user once, not per sample, are appended to `notice` (one
 * line each, '\n'-separated): the first late reply, the fallback from the lens block
 * inquiry. The caller prints and clears it.
 */
#ifndef ZCFW_VISCA_PORT_H
#define ZCFW_VISCA_PORT_H

#include "zcfw/net.h"
#include "zcfw/serial.h"
#include "zcfw/visca.h"
#include "zcfw/visca_link.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum zcfw_port_kind {
    ZCFW_PORT_SERIAL = 0, ZCFW_PORT_UDP = 1, ZCFW_PORT_TCP = 2
} zcfw_port_kind;

#define ZCFW_VISCA_TIMEOUT_MS 200 /* default reply timeout: VISCA answers within ~100 ms */

typedef struct zcfw_visca_port {
    int kind;               /* zcfw_port_kind */
    zcfw_serial serial;     /* ZCFW_PORT_SERIAL */
    zcfw_net net;           /* ZCFW_PORT_UDP, ZCFW_PORT_TCP */
    zcfw_visca_rx rx;       /* stream receiver (serial, TCP) */
    zcfw_visca_link link;   /* reply matching */
    unsigned address;       /* camera 1..7 */
    int timeout_ms;         /* per reply; ZCFW_VISCA_TIMEOUT_MS by default */
    int retries;            /* extra attempts after a timeout; 1 by default */
    int reconnect_ms;       /* pause between reopen attempts; 100 by default */
    int reconnect_wait_ms;  /* give up reconnecting after this; 2000 by default */
    int block;              /* lens block inquiry on this connection: 0 untried, 1 answered,
                               -1 refused or unanswered (separate inquiries until reconnect) */
    uint8_t last_error;     /* VISCA error code of the last ZCFW_ERR_VISCA */
    uint8_t late_reported;  /* the first late reply was noticed */
    uint8_t settle;         /* stream: settle the line before the next inquiry */
    uint32_t settled_bytes; /* bytes dropped while settling */
    int64_t barrier_ms[32]; /* send times of the last 32 barriers, by number mod 32 */
    uint32_t barriers_lost; /* barriers declared lost (unanswered for 10 s / 50 timeouts) */
    uint32_t timeouts, hangups, reconnects, retransmits, fallbacks; /* event counters */
    uint32_t late;          /* late replies dropped (also link.late) */
    int64_t pending_sent_ms; /* when the last timed-out inquiry was sent (late latency) */
    int64_t late_max_ms;    /* longest reply latency seen of a late reply */
    char err[700];          /* last error message */
    char notice[1024];      /* once-only messages for the user, '\n'-terminated lines */
} zcfw_visca_port;

/* The source's name as given (tty path or udp:/tcp: spelling), for messages. */
const char *zcfw_visca_port_name(const zcfw_visca_port *p);

/*
 * Open `source` (tty path with `baud`; udp:HOST[:PORT]; tcp:HOST:PORT; baud ignored for
 * the network) for camera `address` (1..7), defaults as above. Errors as
 * zcfw_serial_open / zcfw_net_open (ZCFW_ERR_INVAL for a bad address or spelling), the
 * message in p->err.
 */
int zcfw_visca_port_open(zcfw_visca_port *p, const char *source, unsigned baud,
                         unsigned address);

void zcfw_visca_port_close(zcfw_visca_port *p);

/*
 * One position inquiry (zoom, focus, iris or lens block); on success *out has the fields
 * that inquiry returns, and is the camera's answer to this very inquiry. ZCFW_ERR_VISCA
 * (the camera's code in p->last_error), ZCFW_ERR_TIMEOUT, ZCFW_ERR_HANGUP (could not
 * reconnect), ZCFW_ERR_IO, ZCFW_ERR_INVAL; p->err says what happened. *out is untouched
 * on failure.
 */
int zcfw_visca_port_inquire(zcfw_visca_port *p, zcfw_visca_inq which, zcfw_visca_lens *out);

/*
 * Zoom and focus, plus iris when with_iris. use_block: the lens block inquiry (one reply
 * for both) while the camera answers it on this connection; when it refuses (syntax error,
 * not executable) or does not answer while it does answer the zoom inquiry, the separate
 * zoom and focus inquiries are used until a reconnection, and a notice says so.
 * use_block 0: always the separate inquiries. Errors as zcfw_visca_port_inquire.
 */
int zcfw_visca_port_read_lens(zcfw_visca_port *p, int use_block, int with_iris,
                              zcfw_visca_lens *out);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_VISCA_PORT_H */
