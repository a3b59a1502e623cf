/*
 * Quadrature encoders on GPIO lines through libgpiod 1.6 (host or embedded Linux).
 *
 * Each axis (zoom, focus, iris) uses two lines A and B and optionally an index line,
 * all on one chip, all requested for both-edge events. The kernel timestamps each edge
 * (CLOCK_MONOTONIC by default); zcfw_encoders_poll reads what is queued on every line,
 * merges the events into time order (zcfw/edges.h) and feeds the decoders. The kernel
 * queue holds 16 events per line and drops further ones silently (the v1 uAPI has no
 * sequence numbers): poll often enough that a full-speed burst fits. Losses are made
 * visible, never guessed over: a read that returns a full queue counts in `full_reads`,
 * and whenever no event is pending the decoder state is compared with the line levels;
 * a difference (events were lost) counts in `resyncs` and the state is taken from the
 * lines. Losses of a multiple of 4 counts leave the state unchanged and only show as
 * full reads.
 */
#ifndef ZCFW_GPIO_ENCODERS_H
#define ZCFW_GPIO_ENCODERS_H

#include "zcfw/axes_config.h"
#include "zcfw/edges.h"

#ifdef __cplusplus
extern "C" {
#endif

struct gpiod_chip;
struct gpiod_line;

typedef struct zcfw_gpio_axis_cfg {
    int enabled;         /* 0: axis not wired */
    unsigned a, b;       /* line offsets of A and B */
    int index;           /* line offset of the index pulse, -1 for none */
} zcfw_gpio_axis_cfg;

typedef struct zcfw_encoders {
    struct gpiod_chip *chip;
    struct gpiod_line *line[ZCFW_AXIS_COUNT][3]; /* [axis][zcfw_edge_line], NULL if unused */
    zcfw_gpio_axis_cfg cfg[ZCFW_AXIS_COUNT];
    zcfw_quad quad[ZCFW_AXIS_COUNT];
    uint64_t events;     /* edge events read */
    uint32_t full_reads; /* line reads that returned a full kernel queue: events may be lost */
    uint32_t resyncs[ZCFW_AXIS_COUNT]; /* decoder state corrected from the line levels */
    char chip_name[64];
    char err[400];       /* last error, naming chip and line */
} zcfw_encoders;

/*
 * Open `chip` (name "gpiochip0", path "/dev/gpiochip0", label or number, as
 * gpiod_chip_open_lookup takes), request the configured lines for both-edge events under
 * `consumer` (cfg: ZCFW_AXIS_COUNT entries, zoom, focus, iris), and start each decoder from the lines' current levels. Errors (enc->err
 * says which chip/line and why; everything requested so far is released):
 * ZCFW_ERR_NODEV (no chip, or no such line on it), ZCFW_ERR_PERM, ZCFW_ERR_BUSY (a line is
 * held by another consumer), ZCFW_ERR_INVAL (no axis enabled, the same line twice),
 * ZCFW_ERR_IO.
 */
int zcfw_encoders_open(zcfw_encoders *enc, const char *chip,
                       const zcfw_gpio_axis_cfg *cfg, const char *consumer);

/*
 * Wait up to timeout_ms (0: do not wait) for edges, then read and decode all queued ones.
 * With nothing pending, checks the decoder states against the line levels (see above).
 * Returns the number of events decoded (0 on timeout) or ZCFW_ERR_IO.
 */
int zcfw_encoders_poll(zcfw_encoders *enc, int timeout_ms);

/* Release the lines and close the chip; safe to call twice. */
void zcfw_encoders_close(zcfw_encoders *enc);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_GPIO_ENCODERS_H */
