/* VISCA over IP message framing; see zcfw/visca_ip.h. */
#include "zcfw/visca_ip.h"

static int known_type(unsigned t)
{
    return t == ZCFW_VISCAIP_COMMAND || t == ZCFW_VISCAIP_INQUIRY || t == ZCFW_VISCAIP_REPLY ||
           t == ZCFW_VISCAIP_SETTING || t == ZCFW_VISCAIP_CONTROL ||
           t == ZCFW_VISCAIP_CONTROL_REPLY;
}

int zcfw_viscaip_encode(unsigned type, uint32_t seq, const uint8_t *payload, size_t n,
                        uint8_t *out, size_t cap, size_t *len)
{
    size_t i;
    if (payload == 0 || out == 0 || len == 0 || !known_type(type) || n < 1 ||
        n > ZCFW_VISCAIP_MAX_PAYLOAD)
        return ZCFW_ERR_INVAL;
    if (cap < ZCFW_VISCAIP_HEADER + n)
        return ZCFW_ERR_NOSPACE;
    out[0] = (uint8_t)(type >> 8);
    out[1] = (uint8_t)type;
    out[2] = 0;
    out[3] = (uint8_t)n;
    out[4] = (uint8_t)(seq >> 24);
    out[5] = (uint8_t)(seq >> 16);
    out[6] = (uint8_t)(seq >> 8);
    out[7] = (uint8_t)seq;
    for (i = 0; i < n; i++)
        out[ZCFW_VISCAIP_HEADER + i] = payload[i];
    *len = ZCFW_VISCAIP_HEADER + n;
    return ZCFW_OK;
}

int zcfw_viscaip_decode(const uint8_t *d, size_t n, zcfw_viscaip_msg *msg)
{
    unsigned type, plen, i;
    if (d == 0 || msg == 0 || n <= ZCFW_VISCAIP_HEADER || n > ZCFW_VISCAIP_MAX_MESSAGE)
        return ZCFW_ERR_PROTOCOL;
    type = ((unsigned)d[0] << 8) | d[1];
    plen = ((unsigned)d[2] << 8) | d[3];
    if (!known_type(type) || plen < 1 || plen > ZCFW_VISCAIP_MAX_PAYLOAD ||
        plen != n - ZCFW_VISCAIP_HEADER)
        return ZCFW_ERR_PROTOCOL;
    msg->type = (uint16_t)type;
    msg->len = (uint16_t)plen;
    msg->seq = ((uint32_t)d[4] << 24) | ((uint32_t)d[5] << 16) | ((uint32_t)d[6] << 8) | d[7];
    for (i = 0; i < plen; i++)
        msg->payload[i] = d[ZCFW_VISCAIP_HEADER + i];
    return ZCFW_OK;
}
