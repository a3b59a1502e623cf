/*
 * GPIO encoders (zcfw/gpio_encoders.h, zcfw/source.h) against a simulated GPIO chip.
 *
 * The machine has no GPIO chips, so this program defines the libgpiod 1.6 functions the
 * encoder code calls (a link seam: definitions in the executable take precedence over
 * libgpiod.so). The simulated chip has 32 lines, queues up to 16 edge events per line
 * as the kernel does (further events are dropped), and reports errors as libgpiod does
 * through errno.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <gpiod.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "zcfw/files.h"
#include "zcfw/gpio_encoders.h"
#include "zcfw/source.h"

#define SIM_LINES 32
#define SIM_QUEUE 16

struct gpiod_line {
    unsigned offset;
    int requested, value;
    const char *holder; /* another consumer holds the line */
    struct gpiod_line_event q[SIM_QUEUE];
    unsigned head, count, dropped;
};

struct gpiod_chip {
    struct gpiod_line lines[SIM_LINES];
    int open;
};

static struct gpiod_chip chip;
static int chip_errno;     /* gpiod_chip_open_lookup fails with this when non-zero */
static int request_errno;  /* the next line request fails with this when non-zero */
static int requested, released;
static uint64_t now_ns;

static void sim_reset(void)
{
    memset(&chip, 0, sizeof chip);
    for (unsigned i = 0; i < SIM_LINES; i++)
        chip.lines[i].offset = i;
    chip_errno = request_errno = 0;
    requested = released = 0;
    now_ns = 1000000000u;
}

struct gpiod_chip *gpiod_chip_open_lookup(const char *descr)
{
    if (chip_errno || strcmp(descr, "gpiochip-sim") != 0) {
        errno = chip_errno ? chip_errno : ENOENT;
        return NULL;
    }
    chip.open = 1;
    return &chip;
}

void gpiod_chip_close(struct gpiod_chip *c)
{
    assert_ptr_equal(c, &chip);
    chip.open = 0;
}

unsigned int gpiod_chip_num_lines(struct gpiod_chip *c)
{
    (void)c;
    return SIM_LINES;
}

struct gpiod_line *gpiod_chip_get_line(struct gpiod_chip *c, unsigned int offset)
{
    if (offset >= SIM_LINES) {
        errno = EINVAL;
        return NULL;
    }
    return &c->lines[offset];
}

int gpiod_line_request_both_edges_events(struct gpiod_line *l, const char *consumer)
{
    assert_string_equal(consumer, "zoomcal");
    if (l->holder != NULL || request_errno) {
        errno = l->holder != NULL ? EBUSY : request_errno;
        return -1;
    }
    l->requested = 1;
    requested++;
    return 0;
}

const char *gpiod_line_consumer(struct gpiod_line *l)
{
    return l->holder;
}

void gpiod_line_release(struct gpiod_line *l)
{
    assert_true(l->requested);
    l->requested = 0;
    released++;
}

int gpiod_line_get_value(struct gpiod_line *l)
{
    assert_true(l->requested);
    return l->value;
}

int gpiod_line_event_wait_bulk(struct gpiod_line_bulk *bulk, const struct timespec *timeout,
                               struct gpiod_line_bulk *ready)
{
    (void)timeout; /* the simulation never waits: events are there or not */
    ready->num_lines = 0;
    for (unsigned i = 0; i < bulk->num_lines; i++)
        if (bulk->lines[i]->count > 0)
            ready->lines[ready->num_lines++] = bulk->lines[i];
    return ready->num_lines > 0;
}

int gpiod_line_event_read_multiple(struct gpiod_line *l, struct gpiod_line_event *ev,
                                   unsigned int num)
{
    unsigned n = 0;
    while (n < num && l->count > 0) {
        ev[n++] = l->q[l->head];
        l->head = (l->head + 1u) % SIM_QUEUE;
        l->count--;
    }
    return (int)n;
}

/* Set a line's level at time now_ns, queueing the edge (dropped when the queue is full). */
static void sim_set_line(unsigned offset, int value)
{
    struct gpiod_line *l = &chip.lines[offset];
    if (l->value == value)
        return;
    l->value = value;
    if (!l->requested)
        return;
    if (l->count == SIM_QUEUE) {
        l->dropped++;
        return;
    }
    struct gpiod_line_event *e = &l->q[(l->head + l->count) % SIM_QUEUE];
    e->ts.tv_sec = (time_t)(now_ns / 1000000000u);
    e->ts.tv_nsec = (long)(now_ns % 1000000000u);
    e->event_type = value ? GPIOD_LINE_EVENT_RISING_EDGE : GPIOD_LINE_EVENT_FALLING_EDGE;
    l->count++;
}

/* A motor on lines a/b at position *pos moves by `steps` counts, one every 10 us. */
static void sim_move(unsigned a, unsigned b, int64_t *pos, int steps)
{
    static const unsigned seq[4] = {0u, 2u, 3u, 1u}; /* bit 1 = A, bit 0 = B */
    int dir = steps > 0 ? 1 : -1;
    for (int i = 0; i != steps; i += dir) {
        *pos += dir;
        unsigned st = seq[((*pos % 4) + 4) % 4];
        now_ns += 10000u;
        sim_set_line(a, (int)(st >> 1));
        sim_set_line(b, (int)(st & 1u));
    }
}

static zcfw_gpio_axis_cfg axis(unsigned a, unsigned b, int index)
{
    zcfw_gpio_axis_cfg c = {1, a, b, index};
    return c;
}

static void two_motors_decode_through_per_line_queues(void **s)
{
    (void)s;
    zcfw_encoders enc;
    zcfw_gpio_axis_cfg cfg[ZCFW_AXIS_COUNT] = {axis(17, 18, -1), axis(22, 23, -1), {0, 0, 0, -1}};
    int64_t zoom = 0, focus = 0;
    sim_reset();
    chip.lines[17].value = 1; /* zoom starts at state A=1, B=1: position 2 of the cycle */
    chip.lines[18].value = 1;
    zoom = 2;
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip-sim", cfg, "zoomcal"), ZCFW_OK);
    assert_int_equal(enc.quad[0].ab, 3);
    assert_int_equal(requested, 4);
    /* interleaved motion in chunks that fit the 16-event queues (12 edges per line) */
    for (int k = 0; k < 40; k++) {
        sim_move(17, 18, &zoom, 12);
        sim_move(22, 23, &focus, -7);
        sim_move(17, 18, &zoom, 12);
        assert_true(zcfw_encoders_poll(&enc, 0) > 0);
    }
    assert_int_equal(zcfw_encoders_poll(&enc, 0), 0); /* nothing left */
    assert_int_equal(enc.quad[0].count, zoom - 2);    /* counted from the start state */
    assert_int_equal(enc.quad[1].count, focus);
    assert_int_equal(enc.quad[0].count, 960);
    assert_int_equal(enc.quad[1].count, -280);
    assert_int_equal(enc.quad[0].illegal + enc.quad[1].illegal, 0);
    assert_int_equal(enc.events, 960 + 280);
    assert_int_equal(enc.quad[0].last_ns, now_ns - 0); /* zoom moved last */
    zcfw_encoders_close(&enc);
    assert_int_equal(released, 4);
    assert_int_equal(chip.open, 0);
}

static void queue_overflow_shows_up_as_errors_not_guesses(void **s)
{
    (void)s;
    zcfw_encoders enc;
    zcfw_gpio_axis_cfg cfg[ZCFW_AXIS_COUNT] = {axis(1, 2, -1), {0, 0, 0, -1}, {0, 0, 0, -1}};
    int64_t pos = 0;
    sim_reset();
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip-sim", cfg, "zoomcal"), ZCFW_OK);
    sim_move(1, 2, &pos, 99); /* about 50 edges per line: all but 16 of each dropped */
    assert_int_equal(chip.lines[1].dropped, 50 - 16);
    assert_int_equal(chip.lines[2].dropped, 49 - 16);
    while (zcfw_encoders_poll(&enc, 0) > 0)
        ;
    /* the 32 queued edges decode to 32 counts; the full reads and the state check (the
     * lines stand at 99 = 3 mod 4, the decoder at 32 = 0 mod 4) make the loss visible */
    assert_int_equal(enc.quad[0].count, 32);
    assert_int_equal(enc.full_reads, 2);
    assert_int_equal(enc.resyncs[0], 1);
    assert_int_equal(enc.quad[0].ab, 1); /* state of position 99: A=0, B=1 */
    /* decoding goes on correctly from the lines' state */
    sim_move(1, 2, &pos, 8);
    while (zcfw_encoders_poll(&enc, 0) > 0)
        ;
    assert_int_equal(enc.quad[0].count, 40);
    assert_int_equal(enc.quad[0].illegal, 0);
    assert_int_equal(enc.resyncs[0], 1);
    zcfw_encoders_close(&enc);
}

static void open_errors_name_the_chip_and_line(void **s)
{
    (void)s;
    zcfw_encoders enc;
    zcfw_gpio_axis_cfg cfg[ZCFW_AXIS_COUNT] = {axis(17, 18, -1), axis(22, 23, 5), {0, 0, 0, -1}};
    sim_reset();
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip9", cfg, "zoomcal"), ZCFW_ERR_NODEV);
    assert_non_null(strstr(enc.err, "\"gpiochip9\""));
    assert_non_null(strstr(enc.err, "no such chip"));

    chip_errno = EACCES;
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip-sim", cfg, "zoomcal"), ZCFW_ERR_PERM);
    assert_non_null(strstr(enc.err, "Permission denied"));

    sim_reset();
    chip.lines[23].holder = "other-app";
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip-sim", cfg, "zoomcal"), ZCFW_ERR_BUSY);
    assert_non_null(strstr(enc.err, "line 23 (focus B) is busy, held by \"other-app\""));
    assert_int_equal(released, requested); /* what was requested before is given back */
    assert_int_equal(chip.open, 0);

    sim_reset();
    request_errno = EPERM;
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip-sim", cfg, "zoomcal"), ZCFW_ERR_PERM);
    assert_non_null(strstr(enc.err, "line 17 (zoom A)"));

    sim_reset();
    cfg[1] = axis(22, 40, -1);
    assert_int_equal(zcfw_encoders_open(&enc, "gpiochip-sim", cfg, "zoomcal"), ZCFW_ERR_NODEV);
    assert_non_null(strstr(enc.err, "no line 40 for focus B (the chip has lines 0..31)"));
    assert_int_equal(released, requested);
}

static void units_steps_without_an_axis_config_is_refused(void **s)
{
    (void)s;
    char err[256];
    zcfw_source_opts o;
    zcfw_source src;
    sim_reset();
    zcfw_source_opts_init(&o);
    assert_int_equal(zcfw_source_option(&o, "--chip", "gpiochip-sim", err, sizeof err), 1);
    assert_int_equal(zcfw_source_option(&o, "--zoom", "3,4", err, sizeof err), 1);
    assert_int_equal(zcfw_source_option(&o, "--units", "steps", err, sizeof err), 1);
    /* Refused before any device is opened: never an assumed 1 count per step. */
    assert_int_equal(zcfw_source_open(&src, &o), ZCFW_ERR_INVAL);
    assert_non_null(strstr(src.err, "--units steps needs counts per step for zoom"));
}

static void source_homes_on_index_and_normalizes_with_end_stops(void **s)
{
    (void)s;
    char dir[] = "/tmp/zcfw-gpio-XXXXXX", axes[64], err[256];
    zcfw_source_opts o;
    zcfw_source src;
    zcfw_positions p;
    int64_t pos = 0;
    assert_non_null(mkdtemp(dir));
    snprintf(axes, sizeof axes, "%s/axes.csv", dir);
    zcfw_axis ax[ZCFW_AXIS_COUNT];
    uint8_t has[ZCFW_AXIS_COUNT] = {1, 0, 0};
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        zcfw_axis_init(&ax[a]);
    zcfw_axis_set(&ax[0], -400, 400, 4);
    assert_int_equal(zcfw_axes_save(axes, ax, has, err, sizeof err), ZCFW_OK);

    sim_reset();
    zcfw_source_opts_init(&o);
    assert_int_equal(zcfw_source_option(&o, "--chip", "gpiochip-sim", err, sizeof err), 1);
    assert_int_equal(zcfw_source_option(&o, "--zoom", "3,4,5", err, sizeof err), 1);
    assert_int_equal(zcfw_source_option(&o, "--home", NULL, err, sizeof err), 1);
    assert_int_equal(zcfw_source_option(&o, "--axes", axes, err, sizeof err), 1);
    assert_int_equal(zcfw_source_option(&o, "--units", "norm", err, sizeof err), 1);
    assert_int_equal(zcfw_source_open(&src, &o), ZCFW_OK);
    /* 300 counts before the index pulse, 200 after it */
    for (int k = 0; k < 25; k++) {
        sim_move(3, 4, &pos, 12);
        zcfw_source_read(&src, &p);
    }
    now_ns += 5000u;
    sim_set_line(5, 1);
    sim_set_line(5, 0);
    for (int k = 0; k < 10; k++) {
        sim_move(3, 4, &pos, 20);
        zcfw_source_read(&src, &p);
    }
    assert_int_equal(zcfw_source_read(&src, &p), ZCFW_OK);
    assert_true(p.has[0] && !p.has[1]);
    assert_int_equal(p.raw[0], 200);                       /* homed at the index */
    assert_true(fabs(p.value[0] - 0.75) < 1e-12);          /* (200 + 400) / 800 */
    assert_int_equal(p.clamped[0], 0);
    for (int k = 0; k < 20; k++) {                          /* past the upper end stop */
        sim_move(3, 4, &pos, 12);
        zcfw_source_read(&src, &p);
    }
    assert_int_equal(p.raw[0], 440);
    assert_true(p.value[0] == 1 && p.clamped[0] == 1);
    zcfw_source_close(&src);
    unlink(axes);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(two_motors_decode_through_per_line_queues),
        cmocka_unit_test(queue_overflow_shows_up_as_errors_not_guesses),
        cmocka_unit_test(open_errors_name_the_chip_and_line),
        cmocka_unit_test(units_steps_without_an_axis_config_is_refused),
        cmocka_unit_test(source_homes_on_index_and_normalizes_with_end_stops),
    };
    return cmocka_run_group_tests_name("firmware_tools/gpio_sim", tests, NULL, NULL);
}
