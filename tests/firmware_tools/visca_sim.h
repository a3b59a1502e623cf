/*
 * A simulated VISCA camera on a pseudo-terminal, for the serial-port and tool tests.
 * Header-only (static functions, cmocka asserts: include after cmocka.h), for the
 * test programs that need it.
 *
 * The camera (address from each inquiry's header) answers CAM_ZoomPosInq,
 * CAM_FocusPosInq, CAM_IrisPosInq, CAM_VersionInq and the lens block inquiry from `zoom`,
 * `focus`, `iris`, in the behaviour `mode` selects (sim_answer() builds the replies, also
 * for the network cameras of visca_net_sim.h). Every `late_every`-th reply (0: none) is
 * sent `late_ms` after its inquiry; `no_block` makes it a camera without the lens block
 * inquiry (syntax error), `no_version` 1 one without CAM_VersionInq, 2 without
 * CAM_PowerInq either. The line is reached through a symlink
 * (s->link) so that a hang-up can be followed by a new pty at the same path, as a USB
 * serial adapter that re-enumerates.
 */
#ifndef ZCFW_TEST_VISCA_SIM_H
#define ZCFW_TEST_VISCA_SIM_H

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

/*
 * The reply of a camera with these positions to inquiry pkt[n] into out (>= 16 bytes);
 * returns its length. no_block: syntax error for the lens block inquiry; no_version:
 * syntax error for CAM_VersionInq. Anything else unknown: syntax error.
 */
static size_t sim_answer(uint16_t zoom, uint16_t focus, uint16_t iris, int no_block,
                         int no_version, const uint8_t *pkt, size_t n, uint8_t *out)
{
    /* no_version 2: a camera without CAM_PowerInq either */
    int power = n == 5 && pkt[1] == 0x09 && pkt[2] == 0x04 && pkt[3] == 0x00;
    size_t k = 0;
    uint8_t z = (uint8_t)(((pkt[0] & 7u) + 8u) << 4); /* reply header: address + 8 */
    int block = n == 6 && pkt[1] == 0x09 && pkt[2] == 0x7E && pkt[3] == 0x7E;
    int version = n == 5 && pkt[1] == 0x09 && pkt[2] == 0x00 && pkt[3] == 0x02;
    int pos = n == 5 && pkt[1] == 0x09 && pkt[2] == 0x04 &&
              (pkt[3] == 0x47 || pkt[3] == 0x48 || pkt[3] == 0x4B);
    out[k++] = z;
    if ((block && no_block) || (version && no_version) || (power && no_version > 1) ||
        (!block && !version && !pos && !power)) {
        out[k++] = 0x60;
        out[k++] = 0x02;
        out[k++] = 0xFF;
        return k;
    }
    out[k++] = 0x50;
    if (power) {
        out[k++] = 0x02; /* on */
    } else if (block) {
        for (int sh = 12; sh >= 0; sh -= 4)
            out[k++] = (uint8_t)((zoom >> sh) & 0xF);
        out[k++] = 0;
        out[k++] = 0;
        for (int sh = 12; sh >= 0; sh -= 4)
            out[k++] = (uint8_t)((focus >> sh) & 0xF);
        out[k++] = 0;
        out[k++] = 0x01;
        out[k++] = 0x00;
    } else if (version) { /* vendor 0001 (Sony), model 0519, ROM 0100, 2 sockets */
        static const uint8_t v[7] = {0x00, 0x01, 0x05, 0x19, 0x01, 0x00, 0x02};
        for (int i = 0; i < 7; i++)
            out[k++] = v[i];
    } else if (pkt[3] == 0x4B) { /* iris */
        out[k++] = 0;
        out[k++] = 0;
        out[k++] = (uint8_t)((iris >> 4) & 0xF);
        out[k++] = (uint8_t)(iris & 0xF);
    } else {
        uint16_t v = pkt[3] == 0x47 ? zoom : focus;
        for (int sh = 12; sh >= 0; sh -= 4)
            out[k++] = (uint8_t)((v >> sh) & 0xF);
    }
    out[k++] = 0xFF;
    return k;
}

typedef struct sim {
    int master, slave;
    char dir[64], link[96];
    pthread_t thread;
    pthread_mutex_t lock;
    int mode, error, stop;
    uint16_t zoom, focus, iris;
    int inquiries;
    int late_every, late_ms;  /* every late_every-th reply late_ms late (0: none) */
    int no_block, no_version; /* camera without these inquiries (syntax error) */
    int ignore_block;         /* camera that does not answer the lens block inquiry at all */
    int replies;              /* replies built */
} sim;

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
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

/* Build the reply for mode into out (with the garbage prefix of SIM_GARBAGE); length. */
static size_t sim_reply(sim *s, const uint8_t *pkt, size_t n, int mode, uint8_t *out)
{
    size_t k = 0;
    uint8_t z = (uint8_t)(((pkt[0] & 7u) + 8u) << 4); /* reply header: address + 8 */
    if (mode == SIM_ERROR) {
        out[0] = z;
        out[1] = 0x60;
        out[2] = (uint8_t)s->error;
        out[3] = 0xFF;
        return 4;
    }
    if (mode == SIM_GARBAGE) {
        /* noise, a stray terminator, an overlong run, a reply from camera 2 */
        static const uint8_t g[] = {0x00, 0x55, 0xFF, 0x90, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10,
                                    11, 12, 13, 14, 15, 16, 0xFF, 0xA0, 0x50, 0x0F, 0x0F,
                                    0x0F, 0x0F, 0xFF};
        memcpy(out, g, sizeof g);
        k = sizeof g;
    }
    return k + sim_answer(s->zoom, s->focus, s->iris, s->no_block, s->no_version, pkt, n, out + k);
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
            /* The path goes first, as a USB adapter's node does when it is unplugged: while it
             * pointed at the closed pty, another process's openpty() (a test running beside
             * this one) could be given the same /dev/pts number, and a reconnecting port would
             * have opened that other test's camera. */
            unlink(s->link);
            close(s->master);
            close(s->slave);
            s->master = s->slave = -1;
            if (mode == SIM_HANGUP) {
                sleep_ms(50); /* the adapter re-enumerates */
                sim_new_line(s);
                s->mode = SIM_ANSWER;
            }
            pthread_mutex_unlock(&s->lock);
        } else if (s->ignore_block && n == 6 && pkt[2] == 0x7E) {
            pthread_mutex_unlock(&s->lock);
        } else if (mode != SIM_STALL && mode != SIM_STALL_ONCE) {
            uint8_t out[64];
            size_t k = sim_reply(s, pkt, n, mode, out);
            int late = s->late_every > 0 && ++s->replies % s->late_every == 0 ? s->late_ms : 0;
            pthread_mutex_unlock(&s->lock);
            if (late > 0)
                sleep_ms(late); /* a slow camera: busy, it reads nothing meanwhile */
            sim_send(s, out, k, mode == SIM_SPLIT);
        } else {
            pthread_mutex_unlock(&s->lock);
        }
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

static inline void sim_set(sim *s, int mode, int error)
{
    pthread_mutex_lock(&s->lock);
    s->mode = mode;
    s->error = error;
    pthread_mutex_unlock(&s->lock);
}

#endif /* ZCFW_TEST_VISCA_SIM_H */
