/* VISCA-over-IP framing and the reply matching of zcfw/visca_link.h, message by message:
 * late replies, barriers answered out of turn, refused barriers, sequence numbers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>
#include "zcfw/visca_link.h"

static void framing_has_the_documented_bytes(void **s)
{
    (void)s;
    static const uint8_t inq[] = {0x81, 0x09, 0x04, 0x47, 0xFF};
    static const uint8_t want[] = {0x01, 0x10, 0x00, 0x05, 0x01, 0x02, 0x03, 0x04,
                                   0x81, 0x09, 0x04, 0x47, 0xFF};
    uint8_t b[32];
    size_t n;
    zcfw_viscaip_msg m;
    assert_int_equal(zcfw_viscaip_encode(ZCFW_VISCAIP_INQUIRY, 0x01020304u, inq, 5, b, sizeof b, &n),
                     ZCFW_OK);
    assert_int_equal(n, 13);
    assert_memory_equal(b, want, 13);
    assert_int_equal(zcfw_viscaip_decode(b, n, &m), ZCFW_OK);
    assert_int_equal(m.type, ZCFW_VISCAIP_INQUIRY);
    assert_int_equal(m.len, 5);
    assert_int_equal(m.seq, 0x01020304u);
    assert_memory_equal(m.payload, inq, 5);
    /* refused: a length that lies, unknown types, empty or oversized payloads */
    b[3] = 6;
    assert_int_equal(zcfw_viscaip_decode(b, n, &m), ZCFW_ERR_PROTOCOL);
    b[3] = 5;
    b[1] = 0x12;
    assert_int_equal(zcfw_viscaip_decode(b, n, &m), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_viscaip_decode(b, 8, &m), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_viscaip_decode(b, 25, &m), ZCFW_ERR_PROTOCOL);
    assert_int_equal(zcfw_viscaip_encode(0x0300, 0, inq, 5, b, sizeof b, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_viscaip_encode(ZCFW_VISCAIP_INQUIRY, 0, inq, 0, b, sizeof b, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_viscaip_encode(ZCFW_VISCAIP_INQUIRY, 0, inq, 17, b, sizeof b, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_viscaip_encode(ZCFW_VISCAIP_INQUIRY, 0, inq, 5, b, 12, &n), ZCFW_ERR_NOSPACE);
}

/* Stream replies from camera 1. */
static zcfw_visca_reply pos4(uint16_t v)
{
    zcfw_visca_reply r;
    uint8_t p[7] = {0x90, 0x50, (uint8_t)(v >> 12), (uint8_t)((v >> 8) & 15),
                    (uint8_t)((v >> 4) & 15), (uint8_t)(v & 15), 0xFF};
    assert_int_equal(zcfw_visca_parse(p, 7, &r), ZCFW_OK);
    return r;
}

static zcfw_visca_reply version(void)
{
    zcfw_visca_reply r;
    static const uint8_t p[10] = {0x90, 0x50, 0, 1, 5, 0x19, 1, 0, 2, 0xFF};
    assert_int_equal(zcfw_visca_parse(p, 10, &r), ZCFW_OK);
    return r;
}

static zcfw_visca_reply error(uint8_t code)
{
    zcfw_visca_reply r;
    uint8_t p[4] = {0x90, 0x60, code, 0xFF};
    assert_int_equal(zcfw_visca_parse(p, 4, &r), ZCFW_OK);
    return r;
}

static int req(zcfw_visca_link *l, zcfw_visca_inq which)
{
    uint8_t b[32];
    size_t n;
    int sent, barrier = l->barrier_inq;
    assert_int_equal(zcfw_visca_link_request(l, which, b, sizeof b, &n, &sent), ZCFW_OK);
    if (sent == ZCFW_LINK_SENT_BARRIER) { /* CAM_VersionInq, or CAM_PowerInq after it */
        static const uint8_t v[] = {0x81, 0x09, 0x00, 0x02, 0xFF}, pw[] = {0x81, 0x09, 0x04, 0x00, 0xFF};
        assert_int_equal(n, 5);
        assert_memory_equal(b, barrier == ZCFW_VISCA_INQ_VERSION ? v : pw, 5);
    }
    return sent;
}

static int rep(zcfw_visca_link *l, zcfw_visca_reply r, zcfw_visca_lens *out)
{
    return zcfw_visca_link_reply(l, &r, out);
}

static void stream_late_replies_are_never_the_next_answer(void **s)
{
    (void)s;
    zcfw_visca_link l;
    zcfw_visca_lens x;
    assert_int_equal(zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0), ZCFW_OK);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_ZOOM), ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_POSITION);
    assert_int_equal(x.zoom, 4660);
    /* zoom times out; its reply comes during the barrier and is dropped */
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_ZOOM), ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(zcfw_visca_link_timeout(&l), 0);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_FOCUS), ZCFW_LINK_SENT_BARRIER);
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_LATE);
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_READY);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_FOCUS), ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(rep(&l, pos4(1383), &x), ZCFW_LINK_POSITION);
    assert_int_equal(x.focus, 1383);
    assert_int_equal(l.late, 1);
}

/* The case that a quiet line or an uncounted barrier gets wrong: an old barrier's reply
 * arrives after a later inquiry timed out; it must not resynchronise. */
static void stream_old_barrier_reply_does_not_resynchronise(void **s)
{
    (void)s;
    zcfw_visca_link l;
    zcfw_visca_lens x;
    zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0);
    req(&l, ZCFW_VISCA_INQ_ZOOM);                   /* Z1 */
    zcfw_visca_link_timeout(&l);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_ZOOM), ZCFW_LINK_SENT_BARRIER); /* M1 */
    zcfw_visca_link_timeout(&l);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_ZOOM), ZCFW_LINK_SENT_BARRIER); /* M2 */
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_LATE);   /* Z1's */
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_READY);  /* M1's: Z1 answered */
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_ZOOM), ZCFW_LINK_SENT_INQUIRY); /* Z2 */
    zcfw_visca_link_timeout(&l);                      /* Z2 late */
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_FOCUS), ZCFW_LINK_SENT_BARRIER); /* M3 */
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_NONE);   /* M2's: sent before Z2 */
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_LATE);   /* Z2's */
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_READY);  /* M3's */
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_FOCUS), ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(rep(&l, pos4(1383), &x), ZCFW_LINK_POSITION);
    assert_int_equal(x.focus, 1383);
    /* a barrier reply still on the way when synchronised is nobody's answer */
    zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0);
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    zcfw_visca_link_timeout(&l);
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    zcfw_visca_link_timeout(&l);
    req(&l, ZCFW_VISCA_INQ_ZOOM);                          /* M1, M2 out */
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_READY);
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_NONE);
    /* both barrier replies are in: the next position-shaped reply is the inquiry's */
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_POSITION);
}

static void stream_errors_and_foreign_replies(void **s)
{
    (void)s;
    zcfw_visca_link l;
    zcfw_visca_lens x;
    zcfw_visca_reply other;
    static const uint8_t cam2[7] = {0xA0, 0x50, 1, 2, 3, 4, 0xFF};
    zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0);
    assert_int_equal(zcfw_visca_parse(cam2, 7, &other), ZCFW_OK);
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    assert_int_equal(rep(&l, other, &x), ZCFW_LINK_NONE);
    assert_int_equal(l.foreign, 1);
    assert_int_equal(rep(&l, error(0x02), &x), ZCFW_LINK_CAMERA_ERROR);
    assert_int_equal(l.error, 0x02);
    assert_true(l.synced); /* nothing else was out: the error was the inquiry's */
    /* with a barrier unanswered, an error may be the barrier's: reported, desynchronised */
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    zcfw_visca_link_timeout(&l);
    req(&l, ZCFW_VISCA_INQ_ZOOM); /* M1 */
    zcfw_visca_link_timeout(&l);
    req(&l, ZCFW_VISCA_INQ_ZOOM); /* M2 */
    assert_int_equal(rep(&l, version(), &x), ZCFW_LINK_READY);
    req(&l, ZCFW_VISCA_INQ_FOCUS);
    assert_int_equal(rep(&l, error(0x03), &x), ZCFW_LINK_CAMERA_ERROR);
    assert_false(l.synced);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_FOCUS), ZCFW_LINK_SENT_BARRIER);
    assert_int_equal(zcfw_visca_link_init(&l, 0, ZCFW_LINK_STREAM, 0), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_visca_link_init(&l, 1, 7, 0), ZCFW_ERR_INVAL);
}

/* A camera without CAM_VersionInq: CAM_PowerInq (reply z0 50 02 FF) is as good a barrier. */
static void stream_power_inquiry_is_the_second_barrier(void **s)
{
    (void)s;
    zcfw_visca_link l;
    zcfw_visca_lens x;
    zcfw_visca_reply on;
    static const uint8_t pon[4] = {0x90, 0x50, 0x02, 0xFF};
    assert_int_equal(zcfw_visca_parse(pon, 4, &on), ZCFW_OK);
    zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0);
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    zcfw_visca_link_timeout(&l);
    req(&l, ZCFW_VISCA_INQ_FOCUS);
    assert_int_equal(rep(&l, error(0x02), &x), ZCFW_LINK_REQUEST_AGAIN);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_FOCUS), ZCFW_LINK_SENT_BARRIER);
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_LATE);
    assert_int_equal(rep(&l, on, &x), ZCFW_LINK_READY);
    req(&l, ZCFW_VISCA_INQ_FOCUS);
    assert_int_equal(rep(&l, pos4(1383), &x), ZCFW_LINK_POSITION);
    assert_int_equal(x.focus, 1383);
    assert_int_equal(l.no_version, 0);
}

static void stream_camera_without_version_inquiry_uses_the_quiet_line(void **s)
{
    (void)s;
    zcfw_visca_link l;
    zcfw_visca_lens x;
    uint8_t b[32];
    size_t n = 99;
    int sent;
    zcfw_visca_link_init(&l, 1, ZCFW_LINK_STREAM, 0);
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    zcfw_visca_link_timeout(&l);
    req(&l, ZCFW_VISCA_INQ_ZOOM); /* barrier: CAM_VersionInq */
    assert_int_equal(rep(&l, error(0x02), &x), ZCFW_LINK_REQUEST_AGAIN); /* refused */
    {
        static const uint8_t power[] = {0x81, 0x09, 0x04, 0x00, 0xFF};
        assert_int_equal(zcfw_visca_link_request(&l, ZCFW_VISCA_INQ_ZOOM, b, sizeof b, &n, &sent), ZCFW_OK);
        assert_int_equal(sent, ZCFW_LINK_SENT_BARRIER);
        assert_memory_equal(b, power, 5); /* the second barrier: CAM_PowerInq */
    }
    assert_int_equal(rep(&l, error(0x02), &x), ZCFW_LINK_NONE); /* refused too */
    assert_int_equal(l.state, ZCFW_LINK_WAIT_QUIET);
    assert_int_equal(zcfw_visca_link_timeout(&l), 1); /* quiet: ready */
    req(&l, ZCFW_VISCA_INQ_ZOOM);
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_POSITION);
    /* the next timeout sends nothing; the late reply itself ends the wait */
    req(&l, ZCFW_VISCA_INQ_FOCUS);
    zcfw_visca_link_timeout(&l);
    assert_int_equal(zcfw_visca_link_request(&l, ZCFW_VISCA_INQ_ZOOM, b, sizeof b, &n, &sent), ZCFW_OK);
    assert_int_equal(sent, ZCFW_LINK_SENT_NOTHING);
    assert_int_equal(n, 0);
    assert_int_equal(rep(&l, pos4(1383), &x), ZCFW_LINK_LATE_READY);
    assert_int_equal(req(&l, ZCFW_VISCA_INQ_ZOOM), ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(rep(&l, pos4(4660), &x), ZCFW_LINK_POSITION);
    assert_int_equal(x.zoom, 4660);
}

/* IP: a reply datagram with number seq and VISCA payload pkt[n]. */
static int dgram(zcfw_visca_link *l, unsigned type, uint32_t seq, const uint8_t *pkt, size_t n,
                 zcfw_visca_lens *out)
{
    uint8_t d[32];
    size_t dn;
    assert_int_equal(zcfw_viscaip_encode(type, seq, pkt, n, d, sizeof d, &dn), ZCFW_OK);
    return zcfw_visca_link_datagram(l, d, dn, out);
}

static uint32_t ip_req(zcfw_visca_link *l, zcfw_visca_inq which, int want)
{
    uint8_t b[32];
    size_t n;
    int sent;
    zcfw_viscaip_msg m;
    assert_int_equal(zcfw_visca_link_request(l, which, b, sizeof b, &n, &sent), ZCFW_OK);
    assert_int_equal(sent, want);
    assert_int_equal(zcfw_viscaip_decode(b, n, &m), ZCFW_OK);
    assert_int_equal(m.type, want == ZCFW_LINK_SENT_RESET ? ZCFW_VISCAIP_CONTROL : ZCFW_VISCAIP_INQUIRY);
    return m.seq;
}

static void ip_replies_count_only_with_the_outstanding_number(void **s)
{
    (void)s;
    static const uint8_t zoom[7] = {0x90, 0x50, 1, 2, 3, 4, 0xFF}, ack = 0x01;
    static const uint8_t seqerr[2] = {0x0F, 0x01}, msgerr[2] = {0x0F, 0x02};
    zcfw_visca_link l;
    zcfw_visca_lens x;
    uint32_t r0, a, b, c;
    assert_int_equal(zcfw_visca_link_init(&l, 1, ZCFW_LINK_IP, 100), ZCFW_OK);
    r0 = ip_req(&l, ZCFW_VISCA_INQ_ZOOM, ZCFW_LINK_SENT_RESET);
    assert_int_equal(r0, 100);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_CONTROL_REPLY, r0, &ack, 1, &x), ZCFW_LINK_READY);
    a = ip_req(&l, ZCFW_VISCA_INQ_ZOOM, ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(a, 101);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_REPLY, a + 5, zoom, 7, &x), ZCFW_LINK_STALE);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_REPLY, 12345, zoom, 7, &x), ZCFW_LINK_STALE);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_REPLY, a, zoom, 7, &x), ZCFW_LINK_POSITION);
    assert_int_equal(x.zoom, 0x1234);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_REPLY, a, zoom, 7, &x), ZCFW_LINK_DUPLICATE);
    /* the next inquiry: an answer to the earlier number is late, not this one's */
    b = ip_req(&l, ZCFW_VISCA_INQ_FOCUS, ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_REPLY, r0, zoom, 7, &x), ZCFW_LINK_LATE);
    /* "already performed" for the outstanding number: ask again under a new one */
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_CONTROL, b, seqerr, 2, &x), ZCFW_LINK_REQUEST_AGAIN);
    c = ip_req(&l, ZCFW_VISCA_INQ_FOCUS, ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(c, b + 1);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_REPLY, b, zoom, 7, &x), ZCFW_LINK_LATE);
    /* a message error: RESET next, numbers never reused */
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_CONTROL, c, msgerr, 2, &x), ZCFW_LINK_REQUEST_AGAIN);
    assert_int_equal(ip_req(&l, ZCFW_VISCA_INQ_FOCUS, ZCFW_LINK_SENT_RESET), c + 1);
    assert_int_equal(dgram(&l, ZCFW_VISCAIP_CONTROL_REPLY, 0, &ack, 1, &x), ZCFW_LINK_READY);
    /* a timeout: RESET again */
    ip_req(&l, ZCFW_VISCA_INQ_FOCUS, ZCFW_LINK_SENT_INQUIRY);
    assert_int_equal(zcfw_visca_link_timeout(&l), 0);
    ip_req(&l, ZCFW_VISCA_INQ_FOCUS, ZCFW_LINK_SENT_RESET);
    assert_int_equal(l.late, 2);
    assert_true(l.stale >= 2);
    /* garbage datagrams are stale, never positions */
    assert_int_equal(zcfw_visca_link_datagram(&l, zoom, 7, &x), ZCFW_LINK_STALE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(framing_has_the_documented_bytes),
        cmocka_unit_test(stream_late_replies_are_never_the_next_answer),
        cmocka_unit_test(stream_old_barrier_reply_does_not_resynchronise),
        cmocka_unit_test(stream_errors_and_foreign_replies),
        cmocka_unit_test(stream_power_inquiry_is_the_second_barrier),
        cmocka_unit_test(stream_camera_without_version_inquiry_uses_the_quiet_line),
        cmocka_unit_test(ip_replies_count_only_with_the_outstanding_number),
    };
    return cmocka_run_group_tests_name("firmware_tools/visca_link", tests, NULL, NULL);
}
