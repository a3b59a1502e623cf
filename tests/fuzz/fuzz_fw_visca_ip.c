/* libFuzzer harness: VISCA-over-IP datagram decoding and the IP reply matching of
 * zcfw/visca_link.h, driven by the input (requests, timeouts, datagrams). Checks that a
 * position is only ever returned for a VISCA reply carrying the outstanding inquiry's
 * sequence number. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include "zcfw/visca_link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    zcfw_visca_link l;
    size_t i = 0;
    zcfw_viscaip_msg m;
    (void)zcfw_viscaip_decode(data, size, &m); /* the whole input as one datagram */
    if (zcfw_visca_link_init(&l, 1, ZCFW_LINK_IP, size > 0 ? (uint32_t)data[0] << 24 : 0) != ZCFW_OK)
        abort();
    while (i < size) {
        uint8_t c = data[i++];
        if (c % 4 == 0) {
            uint8_t out[ZCFW_VISCAIP_MAX_MESSAGE];
            size_t n = 0;
            int sent = 0;
            if (zcfw_visca_link_request(&l, (zcfw_visca_inq)((c / 4) % 4), out, sizeof out, &n,
                                        &sent) != ZCFW_OK ||
                n < 9 || n > sizeof out || zcfw_viscaip_decode(out, n, &m) != ZCFW_OK ||
                m.seq != l.seq)
                abort();
        } else if (c % 4 == 1) {
            (void)zcfw_visca_link_timeout(&l);
        } else {
            size_t n = (size_t)(c >> 2) % 26u;
            zcfw_visca_lens lens;
            zcfw_viscaip_msg d;
            int waiting = l.state == ZCFW_LINK_WAIT_INQUIRY, ev;
            uint32_t outstanding = l.seq;
            if (n > size - i)
                n = size - i;
            ev = zcfw_visca_link_datagram(&l, data + i, n, &lens);
            if (ev < ZCFW_LINK_NONE || ev > ZCFW_LINK_LATE_READY)
                abort();
            if (ev == ZCFW_LINK_POSITION) {
                zcfw_visca_reply r;
                if (!waiting || zcfw_viscaip_decode(data + i, n, &d) != ZCFW_OK ||
                    d.type != ZCFW_VISCAIP_REPLY || d.seq != outstanding ||
                    zcfw_visca_parse(d.payload, d.len, &r) != ZCFW_OK ||
                    r.kind != ZCFW_VISCA_COMPLETION || !zcfw_visca_position_shaped(&r))
                    abort();
            }
            i += n;
        }
        if (l.state > ZCFW_LINK_WAIT_RESET)
            abort();
    }
    return 0;
}
