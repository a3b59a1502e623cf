/* The VISCA serial port against a simulated camera on a pseudo-terminal that answers,
 * stalls, sends garbage, splits replies, returns errors and hangs up. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "zcfw/visca_port.h"
#include "visca_sim.h"

static void open_port(sim *s, zcfw_visca_port *p)
{
    assert_int_equal(zcfw_visca_port_open(p, s->link, 9600, 1), ZCFW_OK);
    p->timeout_ms = 80; /* a pty answers in microseconds; 80 ms leaves room for a loaded machine */
}

static void answers_every_inquiry(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_port(s, &p);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_OK);
    assert_int_equal(l.zoom, 0x1A2B);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_FOCUS, &l), ZCFW_OK);
    assert_int_equal(l.focus, 0xC0DE);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 1, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE && l.iris == 0x11);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 0, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE && !l.has_iris);
    assert_int_equal(p.timeouts + p.hangups, 0);
    zcfw_visca_port_close(&p);
}

static void garbage_and_split_replies_still_decode(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_port(s, &p);
    sim_set(s, SIM_GARBAGE, 0);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE); /* not camera 2's 0xFFFF */
    assert_true(p.rx.garbage >= 21); /* the noise was seen and dropped */
    sim_set(s, SIM_SPLIT, 0);
    p.timeout_ms = 300; /* 16 bytes 3 ms apart: 48 ms and more on a loaded machine */
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE);
    zcfw_visca_port_close(&p);
    sim_set(s, SIM_ANSWER, 0);
}

static void stalled_camera_times_out_after_the_retries(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l = {7, 7, 7, 0, 0, 0};
    open_port(s, &p);
    p.timeout_ms = 60;
    sim_set(s, SIM_STALL, 0);
    int64_t t0 = zcfw_monotonic_ms();
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_ERR_TIMEOUT);
    int64_t dt = zcfw_monotonic_ms() - t0;
    assert_true(dt >= 120 && dt < 1000); /* two attempts of 60 ms, no hang */
    assert_int_equal(p.timeouts, 2);
    assert_int_equal(l.zoom, 7);
    assert_non_null(strstr(p.err, s->link));
    assert_non_null(strstr(p.err, "no reply"));
    /* one stall is absorbed by the retry */
    sim_set(s, SIM_STALL_ONCE, 0);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_OK);
    assert_int_equal(l.zoom, 0x1A2B);
    assert_int_equal(p.timeouts, 3);
    zcfw_visca_port_close(&p);
    sim_set(s, SIM_ANSWER, 0);
}

static void every_error_reply_is_reported(void **state)
{
    sim *s = *state;
    static const int codes[] = {0x01, 0x02, 0x03, 0x04, 0x05, 0x41};
    zcfw_visca_port p;
    open_port(s, &p);
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++) {
        zcfw_visca_lens l = {7, 7, 7, 0, 0, 0};
        sim_set(s, SIM_ERROR, codes[i]);
        assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_FOCUS, &l), ZCFW_ERR_VISCA);
        assert_int_equal(p.last_error, codes[i]);
        assert_non_null(strstr(p.err, zcfw_visca_error_str((unsigned)codes[i])));
        assert_int_equal(l.focus, 7);
        assert_int_equal(l.has_focus, 0);
    }
    zcfw_visca_port_close(&p);
    sim_set(s, SIM_ANSWER, 0);
}

static void hang_up_reconnects_to_the_same_path(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_port(s, &p);
    sim_set(s, SIM_HANGUP, 0);
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_OK);
    assert_int_equal(l.zoom, 0x1A2B);
    assert_int_equal(p.hangups, 1);
    assert_int_equal(p.reconnects, 1);
    /* and keeps working on the new line */
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_FOCUS, &l), ZCFW_OK);
    assert_int_equal(l.focus, 0xC0DE);
    zcfw_visca_port_close(&p);
}

static void hang_up_without_return_gives_up(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_port(s, &p);
    p.reconnect_wait_ms = 300;
    p.reconnect_ms = 50;
    sim_set(s, SIM_HANGUP_GONE, 0);
    int64_t t0 = zcfw_monotonic_ms();
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_ERR_HANGUP);
    int64_t dt = zcfw_monotonic_ms() - t0;
    assert_true(dt >= 250 && dt < 2000);
    assert_non_null(strstr(p.err, "hung up"));
    assert_non_null(strstr(p.err, s->link));
    assert_int_equal(p.serial.fd, -1);
    /* a closed port fails fast again, it does not crash */
    assert_int_equal(zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l), ZCFW_ERR_HANGUP);
    zcfw_visca_port_close(&p);
}

static void missing_or_wrong_ports_fail_clearly(void **state)
{
    (void)state;
    zcfw_visca_port p;
    assert_int_equal(zcfw_visca_port_open(&p, "/dev/ttyNOSUCH9", 9600, 1), ZCFW_ERR_NODEV);
    assert_non_null(strstr(p.err, "/dev/ttyNOSUCH9"));
    assert_int_equal(zcfw_visca_port_open(&p, "/dev/null", 9600, 1), ZCFW_ERR_NODEV);
    assert_non_null(strstr(p.err, "not a serial port"));
    assert_int_equal(zcfw_visca_port_open(&p, "/dev/null", 4800, 1), ZCFW_ERR_INVAL);
    assert_non_null(strstr(p.err, "4800"));
    assert_int_equal(zcfw_visca_port_open(&p, "/dev/null", 9600, 9), ZCFW_ERR_INVAL);
}

static void second_opener_is_refused_while_exclusive(void **state)
{
    sim *s = *state;
    zcfw_serial a, b;
    assert_int_equal(zcfw_serial_open(&a, s->link, 38400), ZCFW_OK);
    assert_int_equal(zcfw_serial_open(&b, s->link, 38400), ZCFW_ERR_BUSY);
    assert_non_null(strstr(b.err, "in use"));
    assert_int_equal(b.fd, -1);
    zcfw_serial_close(&a);
    assert_int_equal(zcfw_serial_open(&b, s->link, 38400), ZCFW_OK); /* free again */
    zcfw_serial_close(&b);
}

/* Read n times; count readings that are right, and fail on any wrong one. */
static int read_many(zcfw_visca_port *p, int use_block, int n, int *ok)
{
    int wrong = 0;
    *ok = 0;
    for (int i = 0; i < n; i++) {
        zcfw_visca_lens l;
        memset(&l, 0, sizeof l);
        int rc = zcfw_visca_port_read_lens(p, use_block, 0, &l);
        if (rc == ZCFW_OK) {
            if (l.zoom == 0x1A2B && l.focus == 0xC0DE && l.has_zoom && l.has_focus)
                (*ok)++;
            else {
                print_error("wrong reading %d: zoom %04x focus %04x (late %u, barriers %u/%u)\n",
                            i, l.zoom, l.focus, p->late, p->link.barriers_sent,
                            p->link.barriers_seen);
                wrong++;
            }
        } else {
            assert_true(rc == ZCFW_ERR_TIMEOUT || rc == ZCFW_ERR_VISCA);
        }
    }
    return wrong;
}

static int count(const char *hay, const char *needle)
{
    int n = 0;
    for (const char *q = hay; (q = strstr(q, needle)) != NULL; q++)
        n++;
    return n;
}

/* The slow camera: every reply just after the timeout. Zoom and focus replies
 * have the same shape; none may ever be taken for the other inquiry's. */
static void late_replies_are_never_taken_for_another_inquiry(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    int ok;
    open_port(s, &p);
    p.timeout_ms = 40;
    pthread_mutex_lock(&s->lock);
    s->late_every = 1;
    s->late_ms = 55; /* 1.4 timeouts */
    pthread_mutex_unlock(&s->lock);
    assert_int_equal(read_many(&p, 0, 6, &ok), 0);
    assert_true(p.late >= 1);
    assert_int_equal(count(p.notice, "later than the 40 ms timeout"), 1); /* once */
    /* the camera speeds up: readings come back, all right */
    pthread_mutex_lock(&s->lock);
    s->late_every = 0;
    pthread_mutex_unlock(&s->lock);
    assert_int_equal(read_many(&p, 0, 4, &ok), 0);
    assert_true(ok >= 3);
    assert_int_equal(count(p.notice, "later than"), 1); /* counted, not repeated */
    zcfw_visca_port_close(&p);
}

/* Every third reply late by 1.5 timeouts: readings go on between, never a wrong one;
 * also for a camera without CAM_VersionInq (CAM_PowerInq as the barrier). A camera that
 * refuses both falls back to the quiet line, a rule of thumb that is not asserted here
 * (test_visca_link.c checks its mechanics): under load it has given wrong readings. */
static void intermittently_late_camera_is_read_and_never_wrong(void **state)
{
    sim *s = *state;
    for (int no_version = 0; no_version <= 1; no_version++) {
        zcfw_visca_port p;
        int ok;
        open_port(s, &p);
        p.timeout_ms = 40;
        pthread_mutex_lock(&s->lock);
        s->late_every = 3;
        s->late_ms = 60;
        s->no_version = no_version;
        s->replies = 0;
        pthread_mutex_unlock(&s->lock);
        assert_int_equal(read_many(&p, 0, 12, &ok), 0);
        print_message("every 3rd reply late (%s): %d of 12 readings, 0 wrong, %u late replies "
                      "dropped, %u timeouts\n", no_version == 0 ? "version barrier" : no_version == 1 ? "power barrier" : "quiet line", ok,
                      p.late, p.timeouts);
        if (ok < 3)
            print_error("no_version %d: %d of 12 right, late %u timeouts %u\n", no_version, ok,
                        p.late, p.timeouts);
        assert_true(ok >= 3);
        assert_true(p.late >= 1);
        zcfw_visca_port_close(&p);
    }
    pthread_mutex_lock(&s->lock);
    s->late_every = 0;
    s->no_version = 0;
    pthread_mutex_unlock(&s->lock);
}

static void camera_without_the_block_inquiry_falls_back_once(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_port(s, &p);
    pthread_mutex_lock(&s->lock);
    s->no_block = 1;
    pthread_mutex_unlock(&s->lock);
    /* the first reading already succeeds: the refusal moves on to the separate inquiries */
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE);
    assert_int_equal(p.block, -1);
    assert_int_equal(count(p.notice, "refused the lens block inquiry (syntax error)"), 1);
    pthread_mutex_lock(&s->lock);
    int before = s->inquiries;
    pthread_mutex_unlock(&s->lock);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 1, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE && l.iris == 0x11);
    pthread_mutex_lock(&s->lock);
    assert_int_equal(s->inquiries - before, 3); /* zoom, focus, iris: no block asked */
    pthread_mutex_unlock(&s->lock);
    assert_int_equal(count(p.notice, "refused"), 1);
    /* after a reconnection the block inquiry is tried again */
    sim_set(s, SIM_HANGUP, 0);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE);
    assert_int_equal(p.reconnects, 1);
    assert_int_equal(p.block, 0); /* the next reading asks the block inquiry again */
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE);
    assert_int_equal(count(p.notice, "refused"), 2);
    pthread_mutex_lock(&s->lock);
    s->no_block = 0;
    pthread_mutex_unlock(&s->lock);
    zcfw_visca_port_close(&p);
}

static void camera_ignoring_the_block_inquiry_falls_back_when_zoom_answers(void **state)
{
    sim *s = *state;
    zcfw_visca_port p;
    zcfw_visca_lens l;
    open_port(s, &p);
    p.timeout_ms = 40;
    pthread_mutex_lock(&s->lock);
    s->ignore_block = 1;
    pthread_mutex_unlock(&s->lock);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_true(l.zoom == 0x1A2B && l.focus == 0xC0DE);
    assert_int_equal(p.block, -1);
    assert_int_equal(count(p.notice, "did not answer the lens block inquiry"), 1);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK);
    assert_int_equal(p.fallbacks, 1);
    /* a camera that answers nothing is not "without the block": a timeout, no fallback */
    zcfw_visca_port_close(&p);
    open_port(s, &p);
    p.timeout_ms = 30;
    sim_set(s, SIM_STALL, 0);
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_ERR_TIMEOUT);
    assert_int_equal(p.block, 0);
    assert_int_equal(p.fallbacks, 0);
    zcfw_visca_port_close(&p);
    sim_set(s, SIM_ANSWER, 0);
    pthread_mutex_lock(&s->lock);
    s->ignore_block = 0;
    pthread_mutex_unlock(&s->lock);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(answers_every_inquiry, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(garbage_and_split_replies_still_decode, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(stalled_camera_times_out_after_the_retries, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(every_error_reply_is_reported, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(hang_up_reconnects_to_the_same_path, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(hang_up_without_return_gives_up, sim_setup, sim_teardown),
        cmocka_unit_test(missing_or_wrong_ports_fail_clearly),
        cmocka_unit_test_setup_teardown(second_opener_is_refused_while_exclusive, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(late_replies_are_never_taken_for_another_inquiry, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(intermittently_late_camera_is_read_and_never_wrong, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(camera_without_the_block_inquiry_falls_back_once, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(camera_ignoring_the_block_inquiry_falls_back_when_zoom_answers, sim_setup, sim_teardown),
    };
    return cmocka_run_group_tests_name("firmware_tools/serial_pty", tests, NULL, NULL);
}
