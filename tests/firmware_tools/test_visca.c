/* VISCA codec over byte sequences: inquiries, replies, every error reply, garbage,
 * replies split across reads, overlong packets. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>
#include "zcfw/visca.h"

static void inquiries_have_the_documented_bytes(void **s)
{
    (void)s;
    uint8_t b[8];
    size_t n;
    static const uint8_t zoom3[] = {0x83, 0x09, 0x04, 0x47, 0xFF};
    static const uint8_t focus1[] = {0x81, 0x09, 0x04, 0x48, 0xFF};
    static const uint8_t iris7[] = {0x87, 0x09, 0x04, 0x4B, 0xFF};
    static const uint8_t block1[] = {0x81, 0x09, 0x7E, 0x7E, 0x00, 0xFF};
    assert_int_equal(zcfw_visca_inquiry(3, ZCFW_VISCA_INQ_ZOOM, b, sizeof b, &n), ZCFW_OK);
    assert_int_equal(n, 5);
    assert_memory_equal(b, zoom3, 5);
    assert_int_equal(zcfw_visca_inquiry(1, ZCFW_VISCA_INQ_FOCUS, b, sizeof b, &n), ZCFW_OK);
    assert_memory_equal(b, focus1, 5);
    assert_int_equal(zcfw_visca_inquiry(7, ZCFW_VISCA_INQ_IRIS, b, sizeof b, &n), ZCFW_OK);
    assert_memory_equal(b, iris7, 5);
    assert_int_equal(zcfw_visca_inquiry(1, ZCFW_VISCA_INQ_LENS_BLOCK, b, sizeof b, &n), ZCFW_OK);
    assert_int_equal(n, 6);
    assert_memory_equal(b, block1, 6);
    assert_int_equal(zcfw_visca_inquiry(0, ZCFW_VISCA_INQ_ZOOM, b, sizeof b, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_visca_inquiry(8, ZCFW_VISCA_INQ_ZOOM, b, sizeof b, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_visca_inquiry(1, ZCFW_VISCA_INQ_LENS_BLOCK, b, 5, &n), ZCFW_ERR_NOSPACE);
}

static void position_replies_decode_their_nibbles(void **s)
{
    (void)s;
    zcfw_visca_reply r;
    zcfw_visca_lens lens;
    static const uint8_t zoom[] = {0x90, 0x50, 0x01, 0x0A, 0x0F, 0x03, 0xFF};
    static const uint8_t iris[] = {0xA0, 0x50, 0x00, 0x00, 0x01, 0x0C, 0xFF};
    static const uint8_t block[] = {0x90, 0x50, 0x04, 0x00, 0x00, 0x00, 0x0A, 0x0B,
                                    0x0C, 0x01, 0x02, 0x03, 0x00, 0x01, 0x06, 0xFF};
    assert_int_equal(zcfw_visca_parse(zoom, sizeof zoom, &r), ZCFW_OK);
    assert_int_equal(r.kind, ZCFW_VISCA_COMPLETION);
    assert_int_equal(r.sender, 1);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_ZOOM, &lens), ZCFW_OK);
    assert_int_equal(lens.zoom, 0x1AF3);
    assert_true(lens.has_zoom && !lens.has_focus && !lens.has_iris);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_FOCUS, &lens), ZCFW_OK);
    assert_int_equal(lens.focus, 0x1AF3);
    /* the same 4 bytes are not an iris reply (needs 00 00 0p 0q) */
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_IRIS, &lens), ZCFW_ERR_NOTPOS);

    assert_int_equal(zcfw_visca_parse(iris, sizeof iris, &r), ZCFW_OK);
    assert_int_equal(r.sender, 2);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_IRIS, &lens), ZCFW_OK);
    assert_int_equal(lens.iris, 0x1C);

    assert_int_equal(zcfw_visca_parse(block, sizeof block, &r), ZCFW_OK);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_LENS_BLOCK, &lens), ZCFW_OK);
    assert_int_equal(lens.zoom, 0x4000);
    assert_int_equal(lens.focus, 0xC123);
    assert_true(lens.has_zoom && lens.has_focus && !lens.has_iris);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_ZOOM, &lens), ZCFW_ERR_NOTPOS);
}

static void every_error_reply_is_an_error_never_a_position(void **s)
{
    (void)s;
    static const uint8_t codes[] = {0x01, 0x02, 0x03, 0x04, 0x05, 0x41};
    static const char *const names[] = {"message length error", "syntax error",
                                        "command buffer full", "command cancelled",
                                        "no socket", "command not executable"};
    for (unsigned addr = 1; addr <= 7; addr++)
        for (unsigned sock = 0; sock <= 2; sock++)
            for (size_t i = 0; i < sizeof codes; i++) {
                uint8_t pkt[4] = {(uint8_t)((addr + 8) << 4), (uint8_t)(0x60 | sock), codes[i],
                                  0xFF};
                zcfw_visca_reply r;
                zcfw_visca_lens lens = {0x1111, 0x2222, 0x3333, 9, 9, 9};
                assert_int_equal(zcfw_visca_parse(pkt, 4, &r), ZCFW_OK);
                assert_int_equal(r.kind, ZCFW_VISCA_ERROR);
                assert_int_equal(r.sender, addr);
                assert_int_equal(r.socket, sock);
                assert_int_equal(r.error, codes[i]);
                assert_string_equal(zcfw_visca_error_str(r.error), names[i]);
                for (int inq = 0; inq <= 3; inq++)
                    assert_int_equal(zcfw_visca_position(&r, (zcfw_visca_inq)inq, &lens),
                                     ZCFW_ERR_VISCA);
                assert_int_equal(lens.zoom, 0x1111); /* untouched */
                assert_int_equal(lens.has_zoom, 9);
            }
    /* an unknown code, or an error reply of the wrong length, is not an error reply */
    static const uint8_t unknown[] = {0x90, 0x60, 0x07, 0xFF};
    static const uint8_t shortr[] = {0x90, 0x61, 0xFF};
    zcfw_visca_reply r;
    assert_int_equal(zcfw_visca_parse(unknown, 4, &r), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_visca_parse(shortr, 3, &r), ZCFW_ERR_PROTOCOL);
}

static void ack_and_command_completion_carry_no_position(void **s)
{
    (void)s;
    static const uint8_t ack[] = {0x90, 0x41, 0xFF};
    static const uint8_t done[] = {0x90, 0x52, 0xFF};
    static const uint8_t net[] = {0xB0, 0x38, 0xFF};
    zcfw_visca_reply r;
    zcfw_visca_lens lens;
    assert_int_equal(zcfw_visca_parse(ack, 3, &r), ZCFW_OK);
    assert_int_equal(r.kind, ZCFW_VISCA_ACK);
    assert_int_equal(r.socket, 1);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_ZOOM, &lens), ZCFW_ERR_NOTPOS);
    assert_int_equal(zcfw_visca_parse(done, 3, &r), ZCFW_OK);
    assert_int_equal(r.kind, ZCFW_VISCA_COMPLETION);
    assert_int_equal(r.socket, 2);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_ZOOM, &lens), ZCFW_ERR_NOTPOS);
    assert_int_equal(zcfw_visca_parse(net, 3, &r), ZCFW_OK);
    assert_int_equal(r.kind, ZCFW_VISCA_NET_CHANGE);
    assert_int_equal(r.sender, 3);
}

static void malformed_packets_are_rejected(void **s)
{
    (void)s;
    zcfw_visca_reply r;
    zcfw_visca_lens lens;
    static const uint8_t from_controller[] = {0x81, 0x09, 0x04, 0x47, 0xFF}; /* an echo */
    static const uint8_t to_camera[] = {0x91, 0x50, 0x01, 0xFF};
    static const uint8_t no_term[] = {0x90, 0x50, 0x01, 0x02};
    static const uint8_t inner_ff[] = {0x90, 0x50, 0xFF, 0x02, 0xFF};
    static const uint8_t bad_type[] = {0x90, 0x70, 0xFF};
    static const uint8_t high_nibble[] = {0x90, 0x50, 0x01, 0x1A, 0x0F, 0x03, 0xFF};
    assert_int_equal(zcfw_visca_parse(from_controller, 5, &r), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_visca_parse(to_camera, 4, &r), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_visca_parse(no_term, 4, &r), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_visca_parse(inner_ff, 5, &r), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_visca_parse(bad_type, 3, &r), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_visca_parse(high_nibble, 7, &r), ZCFW_OK);
    assert_int_equal(zcfw_visca_position(&r, ZCFW_VISCA_INQ_ZOOM, &lens), ZCFW_ERR_NOTPOS);
}

/* Feed `data` to rx in pieces of `chunk` bytes; collect the zoom positions decoded. */
static size_t feed_in_chunks(zcfw_visca_rx *rx, const uint8_t *data, size_t n, size_t chunk,
                             uint16_t *zooms, size_t max)
{
    size_t found = 0, off = 0;
    while (off < n) {
        size_t len = n - off < chunk ? n - off : chunk, used = 0;
        const uint8_t *p = data + off;
        off += len;
        while (len > 0) {
            zcfw_visca_reply r;
            zcfw_visca_lens lens;
            int got = zcfw_visca_rx_feed(rx, p, len, &used, &r);
            assert_true(got == 0 || got == 1);
            assert_true(used <= len);
            p += used;
            len -= used;
            if (got == 1 && found < max &&
                zcfw_visca_position(&r, ZCFW_VISCA_INQ_ZOOM, &lens) == ZCFW_OK)
                zooms[found++] = lens.zoom;
        }
    }
    return found;
}

static void receiver_resyncs_after_garbage_and_splits(void **s)
{
    (void)s;
    /* garbage, a reply, a stray terminator, an echo of our inquiry, an error reply,
     * an overlong run, then two replies */
    static const uint8_t stream[] = {
        0x00, 0x13, 0x7F, 0x90, 0x50, 0x01, 0x02, 0x03, 0x04, 0xFF,
        0xFF, 0x81, 0x09, 0x04, 0x47, 0xFF,
        0x90, 0x60, 0x02, 0xFF,
        0x90, 0x50, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 0xFF,
        0x90, 0x50, 0x00, 0x00, 0x00, 0x07, 0xFF, 0x90, 0x50, 0x04, 0x00, 0x00, 0x00, 0xFF};
    for (size_t chunk = 1; chunk <= sizeof stream; chunk++) {
        zcfw_visca_rx rx;
        uint16_t z[8];
        zcfw_visca_rx_init(&rx);
        size_t found = feed_in_chunks(&rx, stream, sizeof stream, chunk, z, 8);
        assert_int_equal(found, 3);
        assert_int_equal(z[0], 0x1234);
        assert_int_equal(z[1], 0x0007);
        assert_int_equal(z[2], 0x4000);
        /* dropped: 3 leading bytes, the stray FF, the 5-byte echo, the 18-byte run */
        assert_int_equal(rx.garbage, 3 + 1 + 5 + 18);
        assert_int_equal(rx.bad_packets, 1);
        assert_int_equal(rx.len, 0);
    }
}

static void partial_packet_waits_for_the_rest(void **s)
{
    (void)s;
    zcfw_visca_rx rx;
    zcfw_visca_reply r;
    size_t used;
    static const uint8_t a[] = {0x90, 0x50, 0x01};
    static const uint8_t b[] = {0x02, 0x03, 0x04, 0xFF, 0x90};
    zcfw_visca_rx_init(&rx);
    assert_int_equal(zcfw_visca_rx_feed(&rx, a, sizeof a, &used, &r), 0);
    assert_int_equal(used, 3);
    assert_int_equal(zcfw_visca_rx_feed(&rx, b, sizeof b, &used, &r), 1);
    assert_int_equal(used, 4); /* the next header stays for the next call */
    assert_int_equal(zcfw_visca_rx_feed(&rx, b + 4, 1, &used, &r), 0);
    assert_int_equal(rx.len, 1);
    assert_int_equal(zcfw_visca_rx_feed(NULL, b, 1, &used, &r), ZCFW_ERR_INVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(inquiries_have_the_documented_bytes),
        cmocka_unit_test(position_replies_decode_their_nibbles),
        cmocka_unit_test(every_error_reply_is_an_error_never_a_position),
        cmocka_unit_test(ack_and_command_completion_carry_no_position),
        cmocka_unit_test(malformed_packets_are_rejected),
        cmocka_unit_test(receiver_resyncs_after_garbage_and_splits),
        cmocka_unit_test(partial_packet_waits_for_the_rest),
    };
    return cmocka_run_group_tests_name("firmware_tools/visca", tests, NULL, NULL);
}
