/*
 * VISCA reply matching: which received reply answers which inquiry, so that no reply is
 * ever taken for the answer to a different inquiry. Pure, freestanding C99 (no heap, no
 * OS, no clock): the caller sends what zcfw_visca_link_request() encodes, feeds every
 * reply in, and says when the timeout of the outstanding message passed.
 *
 * The hazard: zoom and focus replies have the same shape (y0 50 0p 0q 0r 0s FF), so a
 * reply that arrives after its inquiry timed out reads as the answer to the next one.
 *
 * Stream framing (serial line, raw VISCA over TCP): a camera answers its inquiries in
 * order, and at most one position inquiry is ever outstanding. After it timed out the link
 * is unsynchronised: before the next position inquiry it sends a barrier, CAM_VersionInq,
 * whose reply (7 data bytes) has no position's shape. Barriers are numbered as sent and
 * their replies counted as received; since replies come in order, the k-th barrier reply
 * answers the k-th barrier or a later one (a lost barrier or reply only delays the
 * count). The link is synchronised again by the first barrier reply whose count exceeds
 * the number of barriers sent before the timed-out inquiry: that barrier was sent after
 * it, so it has been answered. Position-shaped replies meanwhile are late answers,
 * dropped and counted in `late`. An error reply to a position inquiry while a barrier may
 * still be unanswered is reported, and desynchronises (it may have been the barrier's).
 * A camera that refuses CAM_VersionInq (an error reply to the barrier) gets CAM_PowerInq
 * as its barrier instead (reply: 1 data byte, no position's shape either). Only a camera
 * that refuses both is resynchronised without barriers: state ZCFW_LINK_WAIT_QUIET,
 * nothing sent, ends at the first late reply (the only message outstanding was the
 * timed-out inquiry) or when the line stayed quiet for the caller's quiet period
 * (zcfw_visca_link_timeout); the caller restarts that period at every reply. That last
 * case (the camera lost the inquiry or its reply) is the one the link cannot prove: the
 * caller makes the quiet period several timeouts and longer than any late reply seen.
 *
 * IP framing (VISCA over IP, zcfw/visca_ip.h): every message has its own sequence
 * number, never reused within the link's life (RESET only re-arms the camera's
 * duplicate detection), and a reply counts only if it carries the outstanding message's
 * number. The link starts, and restarts after a timeout or a camera's message error,
 * with a RESET control command; a camera's sequence error for the outstanding message
 * (a retransmission of an inquiry it had already answered, whose reply was lost) asks for
 * the inquiry again under a new number. Replies to earlier numbers are dropped and
 * counted (`late`, or `duplicates` for a second reply to the last answered message),
 * numbers never sent are `stale`. Retransmission of the outstanding message with the same
 * number, within its timeout, is the caller's (resend the bytes of the last request).
 */
#ifndef ZCFW_VISCA_LINK_H
#define ZCFW_VISCA_LINK_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/visca.h"
#include "zcfw/visca_ip.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum zcfw_link_framing { ZCFW_LINK_STREAM = 0, ZCFW_LINK_IP = 1 } zcfw_link_framing;

typedef enum zcfw_link_state {
    ZCFW_LINK_IDLE = 0,          /* nothing outstanding */
    ZCFW_LINK_WAIT_INQUIRY = 1,  /* a position inquiry is outstanding */
    ZCFW_LINK_WAIT_BARRIER = 2,  /* stream: the barrier (CAM_VersionInq) is outstanding */
    ZCFW_LINK_WAIT_QUIET = 3,    /* stream, camera without CAM_VersionInq: nothing sent,
                                    waiting for the late reply or a quiet line */
    ZCFW_LINK_WAIT_RESET = 4     /* IP: RESET is outstanding */
} zcfw_link_state;

/* What zcfw_visca_link_request() encoded. */
typedef enum zcfw_link_sent {
    ZCFW_LINK_SENT_INQUIRY = 1, ZCFW_LINK_SENT_BARRIER = 2, ZCFW_LINK_SENT_RESET = 3,
    ZCFW_LINK_SENT_NOTHING = 4 /* stream, ZCFW_LINK_WAIT_QUIET: *len = 0, just wait */
} zcfw_link_sent;

/* What a received reply meant (zcfw_visca_link_reply / _datagram). */
typedef enum zcfw_link_event {
    ZCFW_LINK_NONE = 0,         /* nothing for us (another camera, ACK, network change,
                                   an unexpected shape): keep waiting */
    ZCFW_LINK_POSITION = 1,     /* the outstanding inquiry's answer: *out is set */
    ZCFW_LINK_CAMERA_ERROR = 2, /* the camera refused the outstanding inquiry: code in `error` */
    ZCFW_LINK_READY = 3,        /* barrier or RESET complete: request the inquiry now */
    ZCFW_LINK_LATE = 4,         /* an answer to an earlier, timed-out message: dropped */
    ZCFW_LINK_STALE = 5,        /* IP: a sequence number never sent, or a malformed message */
    ZCFW_LINK_DUPLICATE = 6,    /* IP: a second answer to the last answered message */
    ZCFW_LINK_REQUEST_AGAIN = 7, /* IP: the camera's sequence/message error for the
                                   outstanding message: request again (new number, or RESET);
                                   stream: the barrier was refused, request the next one */
    ZCFW_LINK_LATE_READY = 8    /* stream, ZCFW_LINK_WAIT_QUIET: the timed-out inquiry's late
                                   answer, dropped; the link is ready again */
} zcfw_link_event;

typedef struct zcfw_visca_link {
    uint8_t address;   /* camera 1..7 (1 over IP) */
    uint8_t framing;   /* zcfw_link_framing */
    uint8_t state;     /* zcfw_link_state */
    uint8_t synced;    /* stream: no earlier inquiry can still be answered; IP: RESET acknowledged */
    uint8_t which;     /* zcfw_visca_inq of the outstanding (or last) position inquiry */
    uint8_t error;     /* camera error code of the last ZCFW_LINK_CAMERA_ERROR */
    uint8_t answered_valid; /* IP: answered_seq holds a number */
    uint8_t sent_any;  /* IP: a message was numbered */
    uint8_t barrier_inq; /* stream: zcfw_visca_inq of the barrier (version, then power) */
    uint8_t no_version; /* stream: the camera refused both barriers (quiet-line resync) */
    uint8_t pad[2];
    uint32_t barriers_sent, barriers_seen; /* stream: barrier messages sent, replies seen */
    uint32_t power_from;   /* stream: barriers after this count are CAM_PowerInq */
    uint32_t mark;         /* stream: barriers_sent when the timed-out inquiry was sent */
    uint32_t seq;          /* IP: number of the outstanding (or last sent) message */
    uint32_t first_seq;    /* IP: first number sent (late vs stale) */
    uint32_t answered_seq; /* IP: last number answered */
    uint32_t late, stale, duplicates, foreign, barriers, resets, seq_errors;
} zcfw_visca_link;

/*
 * A new link to camera `address` (1..7) over `framing`; first_seq is the IP sequence
 * number to start from (any value; the caller may randomise it per process). Stream links
 * start synchronised (the caller flushed the line it just opened), IP links with a RESET.
 * ZCFW_ERR_INVAL for NULL, a bad address or framing.
 */
int zcfw_visca_link_init(zcfw_visca_link *l, unsigned address, int framing, uint32_t first_seq);

/*
 * The connection was reopened: stream links start synchronised again (a fresh line), IP
 * links owe a RESET. Counters are kept.
 */
void zcfw_visca_link_reconnected(zcfw_visca_link *l);

/*
 * Encode the next message to send in pursuit of position inquiry `which` (zoom, focus,
 * iris or lens block) into out[cap] (ZCFW_VISCAIP_MAX_MESSAGE bytes always suffice):
 * the inquiry when synchronised, else the barrier (stream) or RESET (IP). *sent says
 * which. The previous outstanding message, if any, is abandoned (treated as timed out).
 * ZCFW_ERR_INVAL (NULL, `which` not a position inquiry), ZCFW_ERR_NOSPACE.
 */
int zcfw_visca_link_request(zcfw_visca_link *l, zcfw_visca_inq which, uint8_t *out,
                            size_t cap, size_t *len, int *sent);

/*
 * Stream: one decoded reply (zcfw_visca_rx_feed). Returns a zcfw_link_event; *out is
 * written only for ZCFW_LINK_POSITION. ZCFW_ERR_INVAL for NULL or an IP link.
 */
int zcfw_visca_link_reply(zcfw_visca_link *l, const zcfw_visca_reply *r, zcfw_visca_lens *out);

/*
 * IP: one received datagram d[n] (anything: it is decoded and checked here). Returns a
 * zcfw_link_event; *out is written only for ZCFW_LINK_POSITION. ZCFW_ERR_INVAL for NULL
 * or a stream link.
 */
int zcfw_visca_link_datagram(zcfw_visca_link *l, const uint8_t *d, size_t n,
                             zcfw_visca_lens *out);

/*
 * Stream: the caller declares the oldest `n` unanswered barriers lost (sent so long ago
 * that no camera would still answer them: the port uses 10 s and 50 timeouts), so that
 * barriers a camera never received do not delay every later resynchronisation.
 */
void zcfw_visca_link_barriers_lost(zcfw_visca_link *l, uint32_t n);

/*
 * The outstanding message's timeout passed without its answer (ZCFW_LINK_WAIT_QUIET: the
 * quiet period passed without a reply). Returns 1 when this made the link ready (a quiet
 * line: request the inquiry), else 0 (the inquiry, barrier or RESET failed; the link is
 * unsynchronised).
 */
int zcfw_visca_link_timeout(zcfw_visca_link *l);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_VISCA_LINK_H */
