/* libFuzzer harness: the stream reply matching of zcfw/visca_link.h behind the VISCA
 * receiver, driven by the input (requests, timeouts, reply bytes). Checks that a position
 * is only returned while synchronised and waiting for a position inquiry, for a reply of
 * that inquiry's shape, and that errors never become positions. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include "zcfw/visca_link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    zcfw_visca_link l;
    zcfw_visca_rx rx;
    size_t i = 0;
    if (zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0) != ZCFW_OK)
        abort();
    zcfw_visca_rx_init(&rx);
    while (i < size) {
        uint8_t c = data[i++];
        if (c % 4 == 0) {
            uint8_t out[ZCFW_VISCAIP_MAX_MESSAGE];
            size_t n = 99;
            int sent = 0;
            if (zcfw_visca_link_request(&l, (zcfw_visca_inq)((c / 4) % 4), out, sizeof out, &n,
                                        &sent) != ZCFW_OK ||
                (sent == ZCFW_LINK_SENT_NOTHING) != (n == 0) || n > ZCFW_VISCA_MAX_PACKET)
                abort();
        } else if (c % 4 == 1) {
            (void)zcfw_visca_link_timeout(&l);
        } else {
            size_t n = (size_t)(c >> 2) % 20u, used = 0;
            if (n > size - i)
                n = size - i;
            while (n > 0) {
                zcfw_visca_reply r;
                zcfw_visca_lens lens, want;
                int got = zcfw_visca_rx_feed(&rx, data + i, n, &used, &r), ev;
                int waiting = l.state == ZCFW_LINK_WAIT_INQUIRY && l.synced;
                zcfw_visca_inq which = (zcfw_visca_inq)l.which;
                if (got < 0 || used > n)
                    abort();
                i += used;
                n -= used;
                if (got != 1)
                    continue;
                ev = zcfw_visca_link_reply(&l, &r, &lens);
                if (ev < ZCFW_LINK_NONE || ev > ZCFW_LINK_LATE_READY)
                    abort();
                if (ev == ZCFW_LINK_POSITION &&
                    (!waiting || r.kind != ZCFW_VISCA_COMPLETION ||
                     zcfw_visca_position(&r, which, &want) != ZCFW_OK ||
                     want.zoom != lens.zoom || want.focus != lens.focus))
                    abort();
                if (ev == ZCFW_LINK_CAMERA_ERROR && r.kind != ZCFW_VISCA_ERROR)
                    abort();
            }
        }
        if (l.state > ZCFW_LINK_WAIT_RESET)
            abort();
    }
    return 0;
}
