/* libFuzzer harness: VISCA stream receiver, reply decoder and position decoding over
 * arbitrary bytes; checks the invariants the serial port relies on. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include "zcfw/visca.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    zcfw_visca_rx rx;
    size_t off = 0;
    /* first byte picks the read size, so replies split across reads are exercised */
    size_t chunk = size > 0 ? (size_t)(data[0] % 17u) + 1u : 1u;
    zcfw_visca_rx_init(&rx);
    while (off < size) {
        size_t len = size - off < chunk ? size - off : chunk, used = 0;
        zcfw_visca_reply r;
        int got = zcfw_visca_rx_feed(&rx, data + off, len, &used, &r);
        if ((got != 0 && got != 1) || used > len || (got == 0 && used != len))
            abort();
        off += used;
        if (got == 1) {
            for (int inq = 0; inq <= 3; inq++) {
                zcfw_visca_lens lens;
                int rc = zcfw_visca_position(&r, (zcfw_visca_inq)inq, &lens);
                /* an error reply must never decode as a position */
                if (r.kind == ZCFW_VISCA_ERROR && rc != ZCFW_ERR_VISCA)
                    abort();
                if (rc == ZCFW_OK && r.kind != ZCFW_VISCA_COMPLETION)
                    abort();
            }
            if (r.sender < 1 || r.sender > 7 || r.len > sizeof r.data)
                abort();
        }
        if (rx.len > ZCFW_VISCA_MAX_PACKET)
            abort();
    }
    /* the one-shot parser on the whole input too */
    {
        zcfw_visca_reply r;
        (void)zcfw_visca_parse(data, size, &r);
    }
    return 0;
}
