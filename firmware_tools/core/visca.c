/* VISCA packet encoding, reply decoding and stream resynchronisation; see zcfw/visca.h. */
#include "zcfw/visca.h"

int zcfw_visca_inquiry(unsigned address, zcfw_visca_inq which, uint8_t *out, size_t cap,
                       size_t *len)
{
    /* Bytes between the header and the terminator, per inquiry. */
    static const uint8_t body[6][4] = {
        {0x09, 0x04, 0x47, 0}, {0x09, 0x04, 0x48, 0}, {0x09, 0x04, 0x4B, 0},
        {0x09, 0x7E, 0x7E, 0x00}, {0x09, 0x00, 0x02, 0}, {0x09, 0x04, 0x00, 0}};
    static const uint8_t body_len[6] = {3, 3, 3, 4, 3, 3};
    size_t n, i;
    if (out == 0 || len == 0 || address < 1 || address > 7 || (unsigned)which > 5)
        return ZCFW_ERR_INVAL;
    n = (size_t)body_len[which] + 2;
    if (cap < n)
        return ZCFW_ERR_NOSPACE;
    out[0] = (uint8_t)(0x80u | address);
    for (i = 0; i < body_len[which]; i++)
        out[1 + i] = body[which][i];
    out[n - 1] = ZCFW_VISCA_TERMINATOR;
    *len = n;
    return ZCFW_OK;
}

static int known_error_code(unsigned code)
{
    return code == ZCFW_VISCA_E_LENGTH || code == ZCFW_VISCA_E_SYNTAX ||
           code == ZCFW_VISCA_E_BUFFER_FULL || code == ZCFW_VISCA_E_CANCELLED ||
           code == ZCFW_VISCA_E_NO_SOCKET || code == ZCFW_VISCA_E_NOT_EXECUTABLE;
}

int zcfw_visca_parse(const uint8_t *pkt, size_t len, zcfw_visca_reply *reply)
{
    zcfw_visca_reply r = {0};
    unsigned type, i;
    if (pkt == 0 || reply == 0 || len < 3 || len > ZCFW_VISCA_MAX_PACKET)
        return ZCFW_ERR_PROTOCOL;
    /* Header z0: z = sender + 8 in 9..15, destination (low nibble) the controller, 0. */
    if ((pkt[0] & 0x0Fu) != 0 || pkt[0] < 0x90u)
        return ZCFW_ERR_PROTOCOL;
    if (pkt[len - 1] != ZCFW_VISCA_TERMINATOR)
        return ZCFW_ERR_PROTOCOL;
    for (i = 1; i + 1 < len; i++)
        if (pkt[i] == ZCFW_VISCA_TERMINATOR)
            return ZCFW_ERR_PROTOCOL;
    r.sender = (uint8_t)((pkt[0] >> 4) - 8u);
    type = pkt[1] >> 4;
    r.socket = (uint8_t)(pkt[1] & 0x0Fu);
    if (pkt[1] == 0x38u) {
        if (len != 3)
            return ZCFW_ERR_PROTOCOL;
        r.kind = ZCFW_VISCA_NET_CHANGE;
        r.socket = 0;
    } else if (type == 4) {
        if (len != 3)
            return ZCFW_ERR_PROTOCOL;
        r.kind = ZCFW_VISCA_ACK;
    } else if (type == 5) {
        r.kind = ZCFW_VISCA_COMPLETION;
        r.len = (uint8_t)(len - 3);
        for (i = 0; i < r.len; i++)
            r.data[i] = pkt[2 + i];
    } else if (type == 6) {
        if (len != 4 || !known_error_code(pkt[2]))
            return ZCFW_ERR_PROTOCOL;
        r.kind = ZCFW_VISCA_ERROR;
        r.error = pkt[2];
    } else {
        return ZCFW_ERR_PROTOCOL;
    }
    *reply = r;
    return ZCFW_OK;
}

const char *zcfw_visca_error_str(unsigned code)
{
    switch (code) {
    case ZCFW_VISCA_E_LENGTH: return "message length error";
    case ZCFW_VISCA_E_SYNTAX: return "syntax error";
    case ZCFW_VISCA_E_BUFFER_FULL: return "command buffer full";
    case ZCFW_VISCA_E_CANCELLED: return "command cancelled";
    case ZCFW_VISCA_E_NO_SOCKET: return "no socket";
    case ZCFW_VISCA_E_NOT_EXECUTABLE: return "command not executable";
    default: return "unknown VISCA error";
    }
}

/* Value of `count` nibbles data[0..count-1] (each byte 0n), or -1 if a high nibble is set. */
static int32_t nibbles(const uint8_t *data, unsigned count)
{
    int32_t v = 0;
    unsigned i;
    for (i = 0; i < count; i++) {
        if (data[i] & 0xF0u)
            return -1;
        v = (v << 4) | data[i];
    }
    return v;
}

int zcfw_visca_position_shaped(const zcfw_visca_reply *reply)
{
    return reply != 0 && reply->kind == ZCFW_VISCA_COMPLETION &&
           (reply->len == 4 || reply->len == 13);
}

int zcfw_visca_position(const zcfw_visca_reply *reply, zcfw_visca_inq which,
                        zcfw_visca_lens *out)
{
    zcfw_visca_lens lens = {0};
    int32_t a, b;
    if (reply == 0 || out == 0 || (unsigned)which > 5)
        return ZCFW_ERR_INVAL;
    if (reply->kind == ZCFW_VISCA_ERROR)
        return ZCFW_ERR_VISCA;
    if (reply->kind != ZCFW_VISCA_COMPLETION || reply->socket != 0)
        return ZCFW_ERR_NOTPOS;
    switch (which) {
    case ZCFW_VISCA_INQ_ZOOM:
    case ZCFW_VISCA_INQ_FOCUS:
        if (reply->len != 4 || (a = nibbles(reply->data, 4)) < 0)
            return ZCFW_ERR_NOTPOS;
        if (which == ZCFW_VISCA_INQ_ZOOM) {
            lens.zoom = (uint16_t)a;
            lens.has_zoom = 1;
        } else {
            lens.focus = (uint16_t)a;
            lens.has_focus = 1;
        }
        break;
    case ZCFW_VISCA_INQ_IRIS:
        if (reply->len != 4 || reply->data[0] != 0 || reply->data[1] != 0 ||
            (a = nibbles(reply->data + 2, 2)) < 0)
            return ZCFW_ERR_NOTPOS;
        lens.iris = (uint16_t)a;
        lens.has_iris = 1;
        break;
    case ZCFW_VISCA_INQ_LENS_BLOCK:
        /* 13 data bytes: zoom pqrs, two bytes (focus near limit), focus uvwx, then a zero
         * byte and two status bytes, which are not positions and are not checked. */
        if (reply->len != 13 || (a = nibbles(reply->data, 4)) < 0 ||
            nibbles(reply->data + 4, 2) < 0 || (b = nibbles(reply->data + 6, 4)) < 0)
            return ZCFW_ERR_NOTPOS;
        lens.zoom = (uint16_t)a;
        lens.focus = (uint16_t)b;
        lens.has_zoom = lens.has_focus = 1;
        break;
    default: /* the version and power inquiries: no position */
        return ZCFW_ERR_NOTPOS;
    }
    *out = lens;
    return ZCFW_OK;
}

void zcfw_visca_rx_init(zcfw_visca_rx *rx)
{
    zcfw_visca_rx z = {{0}, 0, 0, 0, 0};
    *rx = z;
}

int zcfw_visca_rx_feed(zcfw_visca_rx *rx, const uint8_t *data, size_t n, size_t *used,
                       zcfw_visca_reply *reply)
{
    size_t i;
    if (rx == 0 || (data == 0 && n > 0) || used == 0 || reply == 0)
        return ZCFW_ERR_INVAL;
    for (i = 0; i < n; i++) {
        uint8_t c = data[i];
        if (rx->overlong) {
            rx->garbage++;
            if (c == ZCFW_VISCA_TERMINATOR)
                rx->overlong = 0;
            continue;
        }
        if (rx->len == 0) {
            /* Waiting for a header: anything else (a stray terminator too) is garbage. */
            if (c < 0x80u || c == ZCFW_VISCA_TERMINATOR) {
                rx->garbage++;
                continue;
            }
        }
        if (rx->len == ZCFW_VISCA_MAX_PACKET) {
            rx->garbage += (uint32_t)rx->len + 1u;
            rx->len = 0;
            rx->overlong = c != ZCFW_VISCA_TERMINATOR;
            continue;
        }
        rx->buf[rx->len++] = c;
        if (c == ZCFW_VISCA_TERMINATOR) {
            size_t plen = rx->len;
            rx->len = 0;
            if (zcfw_visca_parse(rx->buf, plen, reply) == ZCFW_OK) {
                *used = i + 1;
                return 1;
            }
            rx->bad_packets++;
            rx->garbage += (uint32_t)plen;
        }
    }
    *used = n;
    return 0;
}
