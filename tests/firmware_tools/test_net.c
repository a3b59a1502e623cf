/* VISCA over IP (UDP) and raw VISCA over TCP against simulated cameras on 127.0.0.1:
 * lost datagrams, stale sequence numbers, garbage, late and error replies, a camera
 * without the block inquiry, hang-ups. Every scenario asserts that no wrong position is
 * ever returned and that the port recovers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "zcfw/visca_port.h"
#include "visca_sim.h"
#include "visca_net_sim.h"

static int count(const char *hay, const char *needle)
{
    int n = 0;
    for (const char *q = hay; (q = strstr(q, needle)) != NULL; q++)
        n++;
    return n;
}

/* n readings: returns the wrong ones (must be 0), *ok the right ones, *failed the others. */
static int readings(zcfw_visca_port *p, int use_block, int n, int *ok, int *failed)
{
    int wrong = 0;
    *ok = *failed = 0;
    for (int i = 0; i < n; i++) {
        zcfw_visca_lens l;
        memset(&l, 0, sizeof l);
        int rc = zcfw_visca_port_read_lens(p, use_block, 0, &l);
        if (rc == ZCFW_OK) {
            if (l.zoom == 0x1A2B && l.focus == 0xC0DE && l.has_zoom && l.has_focus) {
                (*ok)++;
            } else {
                print_error("wrong reading %d: zoom %04x focus %04x\n", i, l.zoom, l.focus);
                wrong++;
            }
        } else {
            (*failed)++;
            assert_true(rc == ZCFW_ERR_TIMEOUT || rc == ZCFW_ERR_VISCA || rc == ZCFW_ERR_HANGUP);
        }
    }
    return wrong;
}

static void open_net(zcfw_visca_port *p, const netsim *s, int timeout_ms)
{
    assert_int_equal(zcfw_visca_port_open(p, s->spec, 9600, 1), ZCFW_OK);
    p->timeout_ms = timeout_ms;
    assert_string_equal(zcfw_visca_port_name(p), s->spec);
}

static void udp_camera_answers_after_a_sequence_reset(void **state)
{
    (void)state;
    netsim *s = netsim_start(0);
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_net(&p, s, 100);
    assert_int_equal(p.kind, ZCFW_PORT_UDP);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 1, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE && l.iris == 0x11);
    pthread_mutex_lock(&s->lock);
    assert_int_equal(s->resets, 1);    /* RESET first */
    assert_int_equal(s->inquiries, 2); /* block, iris */
    pthread_mutex_unlock(&s->lock);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_FOCUS, &l), ZCFW_OK);
    assert_int_equal(l.focus, 0xC0DE);
    assert_int_equal(p.timeouts + p.retransmits + p.late, 0);
    zcfw_visca_port_close(&p);
    netsim_stop(s);
}

/* The "done when": every 4th datagram lost and one stale reply; every reading
 * right and none missing (retransmission within the timeout). */
static void udp_camera_dropping_every_4th_datagram_is_read_continuously(void **state)
{
    (void)state;
    netsim *s = netsim_start(0);
    zcfw_visca_port p;
    int ok, failed;
    NETSIM_SET(s, drop_every, 4);
    NETSIM_SET(s, stale_once, 1);
    open_net(&p, s, 90); /* retransmission every 30 ms */
    for (int use_block = 1; use_block >= 0; use_block--) {
        assert_int_equal(readings(&p, use_block, 25, &ok, &failed), 0);
        if (failed)
            print_error("use_block %d: %d failed, timeouts %u\n", use_block, failed, p.timeouts);
        assert_int_equal(failed, 0);
        assert_int_equal(ok, 25);
    }
    pthread_mutex_lock(&s->lock);
    print_message("lossy UDP camera: 50 of 50 readings right, 0 wrong; %d datagrams lost, "
                  "%u retransmissions, %d 'already performed' errors, %u late + %u stale "
                  "replies dropped\n", s->dropped, p.retransmits, s->seq_errors, p.link.late,
                  p.link.stale);
    assert_true(s->dropped >= 10);
    assert_true(s->seq_errors >= 1); /* a lost reply: retransmitted, "already performed" */
    pthread_mutex_unlock(&s->lock);
    assert_true(p.retransmits >= 5);
    assert_true(p.link.late + p.link.stale >= 1); /* the stale reply, dropped */
    zcfw_visca_port_close(&p);
    netsim_stop(s);
}

static void udp_late_garbage_and_error_replies_never_give_a_wrong_position(void **state)
{
    (void)state;
    netsim *s = netsim_start(0);
    zcfw_visca_port p;
    zcfw_visca_lens l = {7, 7, 7, 0, 0, 0};
    int ok, failed;
    open_net(&p, s, 40);
    /* every other reply 60 ms late (1.5 timeouts), garbage datagrams before every 3rd */
    NETSIM_SET(s, late_every, 2);
    NETSIM_SET(s, late_ms, 60);
    NETSIM_SET(s, garbage_every, 3);
    assert_int_equal(readings(&p, 0, 12, &ok, &failed), 0);
    assert_true(ok >= 2);
    assert_true(p.late >= 1);
    assert_int_equal(count(p.notice, "later than the 40 ms timeout"), 1);
    assert_true(p.link.stale >= 1); /* the garbage */
    NETSIM_SET(s, late_every, 0);
    assert_int_equal(readings(&p, 0, 5, &ok, &failed), 0);
    assert_true(ok >= 4);
    /* error replies are errors, never positions; the port recovers after them */
    NETSIM_SET(s, error_code, 0x41);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_ERR_VISCA);
    assert_int_equal(p.last_error, 0x41);
    assert_non_null(strstr(p.err, "command not executable"));
    assert_int_equal(l.zoom, 7);
    NETSIM_SET(s, error_code, 0);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_OK);
    assert_int_equal(l.zoom, 0x1A2B);
    zcfw_visca_port_close(&p);
    netsim_stop(s);
}

static void udp_camera_without_the_block_inquiry_is_read_at_once(void **state)
{
    (void)state;
    netsim *s = netsim_start(0);
    zcfw_visca_port p;
    int ok, failed;
    NETSIM_SET(s, no_block, 1);
    open_net(&p, s, 100);
    assert_int_equal(readings(&p, 1, 5, &ok, &failed), 0);
    assert_int_equal(ok, 5);
    assert_int_equal(count(p.notice, "refused the lens block inquiry (syntax error)"), 1);
    zcfw_visca_port_close(&p);
    netsim_stop(s);
}

static void udp_silent_camera_times_out_naming_the_source(void **state)
{
    (void)state;
    netsim *s = netsim_start(0);
    zcfw_visca_port p;
    zcfw_visca_lens l = {7, 7, 7, 0, 0, 0};
    NETSIM_SET(s, silent, 1);
    open_net(&p, s, 30);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_ERR_TIMEOUT);
    assert_non_null(strstr(p.err, s->spec));
    assert_non_null(strstr(p.err, "no reply"));
    assert_int_equal(l.zoom, 7);
    NETSIM_SET(s, silent, 0);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_OK);
    assert_int_equal(l.zoom, 0x1A2B);
    zcfw_visca_port_close(&p);
    netsim_stop(s);
}

static void tcp_stream_reconnects_and_drops_late_replies(void **state)
{
    (void)state;
    netsim *s = netsim_start(1);
    zcfw_visca_port p;
    int ok, failed;
    open_net(&p, s, 60);
    assert_int_equal(p.kind, ZCFW_PORT_TCP);
    p.reconnect_ms = 10;
    /* the bridge hangs up on every 4th inquiry: reconnected, the inquiry repeated */
    NETSIM_SET(s, hangup_after, 4);
    NETSIM_SET(s, garbage_every, 2);
    assert_int_equal(readings(&p, 1, 10, &ok, &failed), 0);
    assert_true(ok >= 8);
    assert_true(p.reconnects >= 2);
    NETSIM_SET(s, hangup_after, 0);
    /* late replies on a stream: the barrier keeps them from being read as the next one's */
    NETSIM_SET(s, late_every, 3);
    NETSIM_SET(s, late_ms, 90);
    assert_int_equal(readings(&p, 0, 12, &ok, &failed), 0);
    assert_true(p.late >= 1);
    /* and once the camera is prompt again, every reading is right */
    NETSIM_SET(s, late_every, 0);
    NETSIM_SET(s, garbage_every, 0);
    assert_int_equal(readings(&p, 0, 1, &ok, &failed), 0); /* the last late one drains */
    assert_int_equal(readings(&p, 1, 5, &ok, &failed), 0);
    assert_int_equal(ok, 5);
    zcfw_visca_port_close(&p);
    netsim_stop(s);
}

static void bad_or_unreachable_network_sources_fail_clearly(void **state)
{
    (void)state;
    zcfw_visca_port p;
    netsim *s = netsim_start(1);
    char spec[64];
    unsigned port = s->port;
    netsim_stop(s); /* nothing listens there now */
    snprintf(spec, sizeof spec, "tcp:127.0.0.1:%u", port);
    assert_int_equal(zcfw_visca_port_open(&p, spec, 9600, 1), ZCFW_ERR_NODEV);
    assert_non_null(strstr(p.err, spec));
    assert_non_null(strstr(p.err, "cannot connect"));
    assert_int_equal(zcfw_visca_port_open(&p, "tcp:127.0.0.1", 9600, 1), ZCFW_ERR_INVAL);
    assert_non_null(strstr(p.err, "needs a port"));
    assert_int_equal(zcfw_visca_port_open(&p, "udp:127.0.0.1:0", 9600, 1), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_visca_port_open(&p, "udp::5", 9600, 1), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_visca_port_open(&p, "udp:no-such-host.invalid", 9600, 1), ZCFW_ERR_NODEV);
    assert_non_null(strstr(p.err, "cannot resolve"));
    /* IPv6 spelling parses (the loopback may be absent: only the parse is checked) */
    {
        int kind;
        char host[64], err[200];
        unsigned port6;
        assert_int_equal(zcfw_net_parse("udp:[::1]:5000", &kind, host, sizeof host, &port6, err,
                                        sizeof err), ZCFW_OK);
        assert_string_equal(host, "::1");
        assert_int_equal(port6, 5000);
        assert_int_equal(zcfw_net_parse("udp:cam.local", &kind, host, sizeof host, &port6, err,
                                        sizeof err), ZCFW_OK);
        assert_int_equal(port6, 52381);
        assert_int_equal(zcfw_net_parse("udp:::1", &kind, host, sizeof host, &port6, err,
                                        sizeof err), ZCFW_ERR_INVAL);
    }
}

int main(void)
{
    (void)sim_setup; /* visca_sim.h's pty camera is not used here, only its replies */
    (void)sim_teardown;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(udp_camera_answers_after_a_sequence_reset),
        cmocka_unit_test(udp_camera_dropping_every_4th_datagram_is_read_continuously),
        cmocka_unit_test(udp_late_garbage_and_error_replies_never_give_a_wrong_position),
        cmocka_unit_test(udp_camera_without_the_block_inquiry_is_read_at_once),
        cmocka_unit_test(udp_silent_camera_times_out_naming_the_source),
        cmocka_unit_test(tcp_stream_reconnects_and_drops_late_replies),
        cmocka_unit_test(bad_or_unreachable_network_sources_fail_clearly),
    };
    return cmocka_run_group_tests_name("firmware_tools/net", tests, NULL, NULL);
}
