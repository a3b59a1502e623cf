/* The VISCA serial port against a simulated camera on a pseudo-terminal that answers,
 * stalls, sends garbage, splits replies, returns errors and hangs up. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#include "zcfw/visca_port.h"

enum sim_mode {
    SIM_ANSWER,       /* reply at once */
    SIM_STALL,        /* never reply */
    SIM_STALL_ONCE,   /* ignore one inquiry, then answer */
    SIM_GARBAGE,      /* line noise and a foreign reply before the reply */
    SIM_SPLIT,        /* reply one byte at a time, 3 ms apart */
    SIM_ERROR,        /* reply with error code sim.error */
    SIM_HANGUP,       /* close the line, reappear on a new pty at the same path */
    SIM_HANGUP_GONE   /* close the line and stay away */
};

typedef struct sim {
    int master, slave;
    char dir[64], link[96];
    pthread_t thread;
    pthread_mutex_t lock;
    int mode, error, stop;
    uint16_t zoom, focus, iris;
    int inquiries;
} sim;

static void sleep_ms(int ms)
{
    struct timespec ts = {0, ms * 1000000L};
    nanosleep(&ts, NULL);
}

/* New pty, symlinked at s->link (atomically replacing an old link). */
static void sim_new_line(sim *s)
{
    char name[64], tmp[128];
    struct termios t;
    assert_int_equal(openpty(&s->master, &s->slave, name, NULL, NULL), 0);
    tcgetattr(s->slave, &t);
    cfmakeraw(&t);
    tcsetattr(s->slave, TCSANOW, &t);
    snprintf(tmp, sizeof tmp, "%s/new", s->dir);
    unlink(tmp);
    assert_int_equal(symlink(name, tmp), 0);
    assert_int_equal(rename(tmp, s->link), 0);
}

static void sim_send(sim *s, const uint8_t *b, size_t n, int split)
{
    for (size_t i = 0; i < n; i += split ? 1 : n) {
        ssize_t w = write(s->master, b + i, split ? 1 : n);
        (void)w;
        if (split)
            sleep_ms(3);
    }
}

static void sim_reply(sim *s, const uint8_t *pkt, size_t n, int mode)
{
    uint8_t out[32];
    size_t k = 0;
    uint8_t z = (uint8_t)(((pkt[0] & 7u) + 8u) << 4); /* reply header: address + 8 */
    if (mode == SIM_ERROR) {
        uint8_t e[4] = {z, 0x60, (uint8_t)s->error, 0xFF};
        sim_send(s, e, 4, 0);
        return;
    }
    if (mode == SIM_GARBAGE) {
        /* noise, a stray terminator, an overlong run, a reply from camera 2 */
        static const uint8_t g[] = {0x00, 0x55, 0xFF, 0x90, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10,
                                    11, 12, 13, 14, 15, 16, 0xFF, 0xA0, 0x50, 0x0F, 0x0F,
                                    0x0F, 0x0F, 0xFF};
        sim_send(s, g, sizeof g, 0);
    }
    out[k++] = z;
    out[k++] = 0x50;
    if (n == 6 && pkt[1] == 0x09 && pkt[2] == 0x7E) { /* lens block */
        for (int sh = 12; sh >= 0; sh -= 4)
            out[k++] = (uint8_t)((s->zoom >> sh) & 0xF);
        out[k++] = 0;
        out[k++] = 0;
        for (int sh = 12; sh >= 0; sh -= 4)
            out[k++] = (uint8_t)((s->focus >> sh) & 0xF);
        out[k++] = 0;
        out[k++] = 0x01;
        out[k++] = 0x00;
    } else if (pkt[3] == 0x4B) { /* iris */
        out[k++] = 0;
        out[k++] = 0;
        out[k++] = (uint8_t)((s->iris >> 4) & 0xF);
        out[k++] = (uint8_t)(s->iris & 0xF);
    } else {
        uint16_t v = pkt[3] == 0x47 ? s->zoom : s->focus;
        for (int sh = 12; sh >= 0; sh -= 4)
            out[k++] = (uint8_t)((v >> sh) & 0xF);
    }
    out[k++] = 0xFF;
    sim_send(s, out, k, mode == SIM_SPLIT);
}

static void *sim_main(void *arg)
{
    sim *s = arg;
    uint8_t pkt[32];
    size_t n = 0;
    for (;;) {
        pthread_mutex_lock(&s->lock);
        int stop = s->stop;
        pthread_mutex_unlock(&s->lock);
        if (stop)
            break;
        if (s->master < 0) {
            sleep_ms(5);
            continue;
        }
        struct pollfd p = {s->master, POLLIN, 0};
        if (poll(&p, 1, 20) <= 0 || !(p.revents & POLLIN))
            continue;
        uint8_t c;
        if (read(s->master, &c, 1) != 1)
            continue;
        if (n < sizeof pkt)
            pkt[n++] = c;
        if (c != 0xFF)
            continue;
        pthread_mutex_lock(&s->lock);
        int mode = s->mode;
        s->inquiries++;
        if (mode == SIM_STALL_ONCE)
            s->mode = SIM_ANSWER;
        if (mode == SIM_HANGUP || mode == SIM_HANGUP_GONE) {
            close(s->master);
            close(s->slave);
            s->master = s->slave = -1;
            if (mode == SIM_HANGUP_GONE) {
                unlink(s->link);
            } else {
                sleep_ms(50); /* the adapter re-enumerates */
                sim_new_line(s);
                s->mode = SIM_ANSWER;
            }
        } else if (mode != SIM_STALL && mode != SIM_STALL_ONCE) {
            sim_reply(s, pkt, n, mode);
        }
        pthread_mutex_unlock(&s->lock);
        n = 0;
    }
    return NULL;
}

static int sim_setup(void **state)
{
    sim *s = calloc(1, sizeof *s);
    snprintf(s->dir, sizeof s->dir, "/tmp/zcfw-pty-XXXXXX");
    if (mkdtemp(s->dir) == NULL)
        return -1;
    snprintf(s->link, sizeof s->link, "%s/ttyCAM", s->dir);
    pthread_mutex_init(&s->lock, NULL);
    s->zoom = 0x1A2B;
    s->focus = 0xC0DE;
    s->iris = 0x11;
    sim_new_line(s);
    pthread_create(&s->thread, NULL, sim_main, s);
    *state = s;
    return 0;
}

static int sim_teardown(void **state)
{
    sim *s = *state;
    pthread_mutex_lock(&s->lock);
    s->stop = 1;
    pthread_mutex_unlock(&s->lock);
    pthread_join(s->thread, NULL);
    if (s->master >= 0) {
        close(s->master);
        close(s->slave);
    }
    unlink(s->link);
    rmdir(s->dir);
    pthread_mutex_destroy(&s->lock);
    free(s);
    return 0;
}

static void sim_set(sim *s, int mode, int error)
{
    pthread_mutex_lock(&s->lock);
    s->mode = mode;
    s->error = error;
    pthread_mutex_unlock(&s->lock);
}

static void open_port(sim *s, zcfw_visca_port *p)
{
    assert_int_equal(zcfw_visca_port_open(p, s->link, 9600, 1), ZCFW_OK);
    p->timeout_ms = 150;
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
    assert_int_equal(zcfw_visca_port_read_lens(&p, 1, 0, &l), ZCFW_OK); /* 16 bytes, 48 ms */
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
    assert_int_equal(zcfw_visca_port_open(&p, "/dev/null", 9600, 1), ZCFW_ERR_INVAL);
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
    };
    return cmocka_run_group_tests_name("firmware_tools/serial_pty", tests, NULL, NULL);
}
