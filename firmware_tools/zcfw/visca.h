/*
 * Sony VISCA codec for lens/camera positions: pure, freestanding C99 (no heap, no OS).
 *
 * Packets (RS-232, 8N1): a header byte, 1..14 bytes, the terminator 0xFF.
 *   Command/inquiry to camera a (1..7):  8a QQ RR ... FF        (QQ 09 = inquiry)
 *   Replies from camera a, z = a + 8:
 *     ACK          z0 4y FF            y = socket 1..2
 *     Completion   z0 5y FF            (command), z0 50 <data> FF (inquiry)
 *     Error        z0 6y ee FF         ee: 01 message length, 02 syntax, 03 command buffer
 *                                      full, 04 cancelled, 05 no socket, 41 not executable
 *     Net change   z0 38 FF
 * Inquiries implemented (zcfw_visca_inquiry) and their completion data:
 *   CAM_ZoomPosInq   8a 09 04 47 FF      -> z0 50 0p 0q 0r 0s FF      zoom = pqrs (16 bit)
 *   CAM_FocusPosInq  8a 09 04 48 FF      -> z0 50 0p 0q 0r 0s FF      focus = pqrs
 *   CAM_IrisPosInq   8a 09 04 4B FF      -> z0 50 00 00 0p 0q FF      iris = pq (8 bit)
 *   Lens block inq.  8a 09 7E 7E 00 FF   -> z0 50 0p 0q 0r 0s 0t 0t 0u 0v 0w 0x 00 ss ss FF
 *                                           zoom = pqrs, focus = uvwx (16 bytes in all)
 *   CAM_VersionInq   8a 09 00 02 FF      -> z0 50 gg gg hh hh jj jj kk FF  vendor, model, ROM,
 *                                           sockets (no position: the reply-matching barrier,
 *                                           zcfw/visca_link.h)
 *   CAM_PowerInq     8a 09 04 00 FF      -> z0 50 0p FF   p 2 on, 3 off (the second barrier)
 * An error reply is never decoded as a position: only a z0 50 completion whose data has
 * exactly the length and zero high nibbles of the inquiry asked gives a position.
 */
#ifndef ZCFW_VISCA_H
#define ZCFW_VISCA_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_VISCA_MAX_PACKET 16 /* header + up to 14 bytes + terminator */
#define ZCFW_VISCA_TERMINATOR 0xFFu

typedef enum zcfw_visca_inq {
    ZCFW_VISCA_INQ_ZOOM = 0,   /* CAM_ZoomPosInq */
    ZCFW_VISCA_INQ_FOCUS = 1,  /* CAM_FocusPosInq */
    ZCFW_VISCA_INQ_IRIS = 2,   /* CAM_IrisPosInq */
    ZCFW_VISCA_INQ_LENS_BLOCK = 3, /* lens control block inquiry: zoom and focus at once */
    ZCFW_VISCA_INQ_VERSION = 4, /* CAM_VersionInq: carries no position */
    ZCFW_VISCA_INQ_POWER = 5   /* CAM_PowerInq: carries no position */
} zcfw_visca_inq;


typedef enum zcfw_visca_kind {
    ZCFW_VISCA_ACK = 1,
    ZCFW_VISCA_COMPLETION = 2,
    ZCFW_VISCA_ERROR = 3,
    ZCFW_VISCA_NET_CHANGE = 4
} zcfw_visca_kind;

typedef enum zcfw_visca_error_code {
    ZCFW_VISCA_E_LENGTH = 0x01,
    ZCFW_VISCA_E_SYNTAX = 0x02,
    ZCFW_VISCA_E_BUFFER_FULL = 0x03,
    ZCFW_VISCA_E_CANCELLED = 0x04,
    ZCFW_VISCA_E_NO_SOCKET = 0x05,
    ZCFW_VISCA_E_NOT_EXECUTABLE = 0x41
} zcfw_visca_error_code;

/* One reply, decoded. */
typedef struct zcfw_visca_reply {
    uint8_t kind;     /* zcfw_visca_kind */
    uint8_t sender;   /* camera address 1..7 */
    uint8_t socket;   /* 0..15 (low nibble of byte 1); 0 for inquiry completions */
    uint8_t error;    /* zcfw_visca_error_code when kind == ZCFW_VISCA_ERROR, else 0 */
    uint8_t len;      /* bytes in data[] (completion data only), 0..13 */
    uint8_t data[ZCFW_VISCA_MAX_PACKET - 3];
} zcfw_visca_reply;

/* Positions from one inquiry; `has_*` say which were in the reply. Raw camera units. */
typedef struct zcfw_visca_lens {
    uint16_t zoom, focus, iris;
    uint8_t has_zoom, has_focus, has_iris;
} zcfw_visca_lens;

/*
 * Encode inquiry `which` to camera `address` (1..7) into out[cap]; *len = bytes written.
 * ZCFW_ERR_INVAL for a bad address or inquiry, ZCFW_ERR_NOSPACE if cap is too small
 * (6 bytes always suffice).
 */
int zcfw_visca_inquiry(unsigned address, zcfw_visca_inq which, uint8_t *out, size_t cap,
                       size_t *len);

/*
 * Decode one complete packet pkt[len] (header .. 0xFF). ZCFW_ERR_PROTOCOL (reply left
 * untouched) when it is not a well-formed reply from a camera: wrong header, length, a
 * terminator inside, an unknown message type or error code.
 */
int zcfw_visca_parse(const uint8_t *pkt, size_t len, zcfw_visca_reply *reply);

/*
 * 1 if `reply` is a completion that could be the answer to a position inquiry (zoom,
 * focus and iris: 4 bytes, lens block: 13), else 0. The version reply (7 bytes) is not.
 */
int zcfw_visca_position_shaped(const zcfw_visca_reply *reply);

/* Short English name of an error code ("syntax error", ...); never NULL. */
const char *zcfw_visca_error_str(unsigned code);

/*
 * Positions from a reply to inquiry `which`. ZCFW_ERR_VISCA for an error reply,
 * ZCFW_ERR_NOTPOS for an ACK, a command completion, or completion data of the wrong
 * length or with a non-zero high nibble where a nibble belongs, and for the version
 * inquiry. `out` is written only on success, with just the fields that inquiry returns set.
 */
int zcfw_visca_position(const zcfw_visca_reply *reply, zcfw_visca_inq which,
                        zcfw_visca_lens *out);

/*
 * Stream receiver: bytes in, packets out, resynchronising on the terminator.
 * Bytes before a header byte (0x80..0xFE) are garbage; a packet that grows past
 * ZCFW_VISCA_MAX_PACKET without a terminator is dropped up to the next 0xFF; a terminated
 * packet that zcfw_visca_parse rejects is dropped. Drops are counted, never returned.
 */
typedef struct zcfw_visca_rx {
    uint8_t buf[ZCFW_VISCA_MAX_PACKET];
    uint8_t len;         /* bytes of the packet being assembled */
    uint8_t overlong;    /* 1: dropping bytes up to the next terminator */
    uint32_t garbage;    /* bytes dropped */
    uint32_t bad_packets; /* terminated packets that did not parse */
} zcfw_visca_rx;

void zcfw_visca_rx_init(zcfw_visca_rx *rx);

/*
 * Consume data[n] until one valid reply is complete: returns 1 with *reply filled and
 * *used = bytes consumed (the rest is for the next call), or 0 with *used = n when the
 * bytes ran out first (a partial packet is kept for the next call). ZCFW_ERR_INVAL for NULL.
 */
int zcfw_visca_rx_feed(zcfw_visca_rx *rx, const uint8_t *data, size_t n, size_t *used,
                       zcfw_visca_reply *reply);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_VISCA_H */
