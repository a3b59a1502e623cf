/*
 * Sony VISCA over IP message framing: pure, freestanding C99 (no heap, no OS).
 *
 * One UDP datagram (camera port 52381) carries one message: an 8-byte header, then the
 * payload of 1..16 bytes. All header fields are big-endian:
 *   bytes 0-1  payload type   0x0100 VISCA command        0x0110 VISCA inquiry
 *                             0x0111 VISCA reply          0x0120 VISCA device setting command
 *                             0x0200 control command      0x0201 control reply
 *   bytes 2-3  payload length 1..16 (bytes after the header)
 *   bytes 4-7  sequence number, incremented by the controller per message (wraps to 0);
 *              the camera returns the number of the message it answers
 * Control payloads: RESET 0x01 (controller -> camera: reset the sequence number), ERROR
 * 0x0F 0x01 (camera -> controller: abnormal sequence number, e.g. a retransmission of a
 * message already performed) and 0x0F 0x02 (abnormal message type). Control reply
 * payload: 0x01, the acknowledge of RESET. A VISCA payload is one whole VISCA packet
 * (header byte .. 0xFF), as on a serial line.
 */
#ifndef ZCFW_VISCA_IP_H
#define ZCFW_VISCA_IP_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_VISCAIP_PORT 52381u
#define ZCFW_VISCAIP_HEADER 8u
#define ZCFW_VISCAIP_MAX_PAYLOAD 16u
#define ZCFW_VISCAIP_MAX_MESSAGE (ZCFW_VISCAIP_HEADER + ZCFW_VISCAIP_MAX_PAYLOAD)

typedef enum zcfw_viscaip_type {
    ZCFW_VISCAIP_COMMAND = 0x0100,
    ZCFW_VISCAIP_INQUIRY = 0x0110,
    ZCFW_VISCAIP_REPLY = 0x0111,
    ZCFW_VISCAIP_SETTING = 0x0120,
    ZCFW_VISCAIP_CONTROL = 0x0200,
    ZCFW_VISCAIP_CONTROL_REPLY = 0x0201
} zcfw_viscaip_type;

/* One decoded message; payload[0..len-1] valid. */
typedef struct zcfw_viscaip_msg {
    uint16_t type;  /* zcfw_viscaip_type */
    uint16_t len;   /* payload bytes, 1..16 */
    uint32_t seq;   /* sequence number */
    uint8_t payload[ZCFW_VISCAIP_MAX_PAYLOAD];
} zcfw_viscaip_msg;

/*
 * Frame payload[n] (1..16 bytes) as a message of `type` (one of zcfw_viscaip_type) with
 * sequence number `seq` into out[cap]; *len = 8 + n. ZCFW_ERR_INVAL for NULL, an unknown
 * type or n outside 1..16, ZCFW_ERR_NOSPACE when cap < 8 + n.
 */
int zcfw_viscaip_encode(unsigned type, uint32_t seq, const uint8_t *payload, size_t n,
                        uint8_t *out, size_t cap, size_t *len);

/*
 * Decode one datagram d[n]. ZCFW_ERR_PROTOCOL (msg untouched) unless it is exactly one
 * message: n >= 9, a known payload type, a payload length of 1..16 equal to n - 8.
 */
int zcfw_viscaip_decode(const uint8_t *d, size_t n, zcfw_viscaip_msg *msg);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_VISCA_IP_H */
