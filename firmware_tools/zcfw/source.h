/*
 * Motor positions from either source, for the tools: quadrature encoders on GPIO lines
 * (zcfw/gpio_encoders.h) or a VISCA lens/camera (zcfw/visca_port.h) on a serial port,
 * over VISCA over IP (udp:HOST[:PORT]) or a raw VISCA TCP stream (tcp:HOST:PORT).
 *
 * Positions are reported in one of three units (--units):
 *   counts  raw: encoder counts (x4), or the camera's VISCA position value
 *   steps   raw / counts_per_step of the axis config
 *   norm    (raw - lo) / (hi - lo) from the axis config's end stops, clamped to [0, 1];
 *           the axis is then flagged `clamped`
 * The axis config (--axes FILE, zcfw/axes_config.h) applies to either source.
 */
#ifndef ZCFW_SOURCE_H
#define ZCFW_SOURCE_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/gpio_encoders.h"
#include "zcfw/visca_port.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum zcfw_units { ZCFW_UNITS_COUNTS = 0, ZCFW_UNITS_STEPS, ZCFW_UNITS_NORM } zcfw_units;

/* Source options as given on the command line (strings are borrowed from argv). */
typedef struct zcfw_source_opts {
    const char *chip;                         /* --chip CHIP (--encoders: deprecated) */
    zcfw_gpio_axis_cfg axis[ZCFW_AXIS_COUNT]; /* --zoom/--focus/--iris A,B[,INDEX] */
    const char *port;                         /* --port SOURCE / --lens visca:SOURCE */
    unsigned address;                         /* --address 1..7 (1) */
    unsigned baud;                            /* --baud 9600|19200|38400 (9600) */
    unsigned timeout_ms;                      /* --timeout MS per lens reply (200) */
    int lens_iris;                            /* --lens-iris: also ask the iris position */
    int no_block;                             /* --no-block: two inquiries, not the block */
    int home;                                 /* --home: zero each axis at its index */
    const char *axes_file;                    /* --axes FILE */
    zcfw_units units;                         /* --units counts|steps|norm */
} zcfw_source_opts;

/* Defaults: no source, address 1, 9600 baud, 200 ms lens timeout, counts. */
void zcfw_source_opts_init(zcfw_source_opts *o);

/*
 * Take option --name with its value if it is a source option: returns 1 (used), 0 (not
 * a source option), or ZCFW_ERR_INVAL with a message in err[cap] for a bad value.
 * Flags (--lens-iris, --no-block, --home) take value NULL.
 */
int zcfw_source_option(zcfw_source_opts *o, const char *name, const char *value, char *err,
                       size_t cap);

/* 1 if --name is a source flag (takes no value). */
int zcfw_source_is_flag(const char *name);

/* One reading. */
typedef struct zcfw_positions {
    uint8_t has[ZCFW_AXIS_COUNT];     /* axis measured */
    int64_t raw[ZCFW_AXIS_COUNT];     /* counts / VISCA value */
    double value[ZCFW_AXIS_COUNT];    /* in the chosen units */
    uint8_t clamped[ZCFW_AXIS_COUNT]; /* norm only: outside the end stops */
    int64_t t_us;                     /* wall clock when read, us since the epoch (UTC) */
} zcfw_positions;

typedef struct zcfw_source {
    int kind;                         /* 0 none, 1 encoders, 2 lens */
    zcfw_encoders enc;
    zcfw_visca_port lens;
    zcfw_axis axis[ZCFW_AXIS_COUNT];
    uint8_t has_axis[ZCFW_AXIS_COUNT];
    zcfw_units units;
    int lens_iris, use_block;
    char err[1024];
} zcfw_source;

/*
 * Open the source the options name (exactly one of encoders or lens). ZCFW_ERR_INVAL
 * (none or both given, norm/steps without the axis config they need), or the device's
 * error; err says what, naming the device.
 */
int zcfw_source_open(zcfw_source *s, const zcfw_source_opts *o);

/* Read the current positions (encoders: decode every queued edge first). */
int zcfw_source_read(zcfw_source *s, zcfw_positions *p);

/*
 * Wait until the monotonic time deadline_ms (zcfw_monotonic_ms); encoders keep decoding
 * edges meanwhile. Returns ZCFW_OK or the encoder poll error.
 */
int zcfw_source_wait(zcfw_source *s, int64_t deadline_ms);

void zcfw_source_close(zcfw_source *s);

/*
 * Print the lens's once-only notices (first late reply, block-inquiry fallback) to
 * stderr as "PROG: line" and clear them; nothing for encoders.
 */
void zcfw_source_print_notices(zcfw_source *s, const char *prog);

/*
 * Print what the lens source counted, if anything happened ("PROG: SOURCE: N late
 * replies dropped (longest L ms), T timeouts, ..."), to stderr; nothing for encoders.
 */
void zcfw_source_print_summary(const zcfw_source *s, const char *prog);

/* Wall clock (CLOCK_REALTIME), microseconds since 1970-01-01 UTC. */
int64_t zcfw_wall_us(void);

/* Convert a raw value to the source's units (the one rule used for every source). */
int zcfw_source_convert(const zcfw_source *s, int axis, int64_t raw, double *value,
                        uint8_t *clamped);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_SOURCE_H */
