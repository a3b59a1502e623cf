/*
 * Quadrature encoder decoding: pure, freestanding C99 (no heap, no OS, no globals).
 *
 * Line state `ab` packs the two encoder lines as bit 1 = A, bit 0 = B. Forward (+1 count
 * per transition, "A leads B") is the Gray sequence 00 -> 10 -> 11 -> 01 -> 00; backward
 * is its reverse. Each of the 16 (previous, new) pairs is looked up in one transition
 * table: no change -> 0, one line changed -> +1 or -1, both lines changed -> illegal.
 * An illegal transition is counted and never guessed (the true move is +2 or -2, which
 * cannot be told apart); the decoder takes the new state so later edges decode again.
 *
 * Counts are 4 per encoder line period (x4 decoding). The count saturates at the int64_t
 * limits and sets `saturated` instead of wrapping (signed overflow would be undefined).
 *
 * Homing: zcfw_quad_arm_index() arms the index line; the next index rising edge sets the
 * count to 0 there (the home), shifting the tracked minimum/maximum with it.
 * End stops for normalization come from a homing run (the min/max counts seen while the
 * motor is driven across its travel, zcfw_axis_from_run) or from a config (zcfw_axis_set).
 */
#ifndef ZCFW_QUADRATURE_H
#define ZCFW_QUADRATURE_H

#include <stdint.h>
#include "zoomcal/model.h"
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Returned by zcfw_quad_step/zcfw_quad_edge for a transition where both lines changed. */
#define ZCFW_QUAD_ILLEGAL 2

typedef struct zcfw_quad {
    int64_t count;        /* position in counts (x4), + = A leads B; 0 = home once homed */
    int64_t min_seen;     /* smallest count since init/zcfw_quad_track_reset */
    int64_t max_seen;     /* largest count since init/zcfw_quad_track_reset */
    uint64_t last_ns;     /* timestamp of the last accepted transition, ns (caller's clock) */
    uint32_t transitions; /* legal transitions decoded (wraps modulo 2^32) */
    uint32_t illegal;     /* transitions with both lines changed (counts lost) */
    uint32_t repeats;     /* edge events that left the state unchanged (an edge was missed) */
    uint32_t reversals;   /* direction changes between consecutive legal transitions */
    uint8_t ab;           /* current line state, bit 1 = A, bit 0 = B */
    int8_t dir;           /* direction of the last legal transition: +1, -1, 0 = none yet */
    uint8_t index_armed;  /* 1: the next index rising edge homes */
    uint8_t homed;        /* 1: count is relative to an index edge */
    uint8_t saturated;    /* 1: count hit an int64_t limit and stopped there */
} zcfw_quad;

/* Start decoding from line state `ab` (bits above bit 1 ignored) with count 0. */
void zcfw_quad_init(zcfw_quad *q, unsigned ab);

/*
 * Feed a new line state sampled (or reconstructed) at t_ns. Returns +1 or -1 for a legal
 * transition (count updated), 0 for no change, ZCFW_QUAD_ILLEGAL when both lines changed
 * (count kept, `illegal` incremented, state taken over). Bits above bit 1 are ignored.
 */
int zcfw_quad_step(zcfw_quad *q, unsigned ab, uint64_t t_ns);

/*
 * Feed one edge event: `line` 0 = A, 1 = B, `level` the line's new level (0/1, e.g. from
 * a rising/falling edge event). An edge to the level the line already has (the opposite
 * edge was lost, e.g. to contact bounce faster than the event queue) counts in `repeats`
 * and returns 0. Otherwise as zcfw_quad_step. ZCFW_ERR_INVAL for line > 1.
 */
int zcfw_quad_edge(zcfw_quad *q, unsigned line, unsigned level, uint64_t t_ns);

/* Arm homing: the next zcfw_quad_index() call sets the count to 0. */
void zcfw_quad_arm_index(zcfw_quad *q);

/*
 * An index rising edge. When armed: count := 0, min/max seen shifted by the same amount,
 * homed := 1, disarmed; returns 1. Not armed: returns 0 and changes nothing.
 */
int zcfw_quad_index(zcfw_quad *q);

/* Restart min/max tracking at the current count (begin of a homing run). */
void zcfw_quad_track_reset(zcfw_quad *q);

/* Counts to steps and [0, 1] through an axis calibration. */
typedef struct zcfw_axis {
    int64_t lo, hi;          /* end stops in counts, lo < hi (valid when has_range) */
    zc_real counts_per_step; /* counts per motor step, > 0 (1 = report counts) */
    uint8_t has_range;       /* 1: lo/hi are set */
} zcfw_axis;

/* No end stops, counts_per_step = 1. */
void zcfw_axis_init(zcfw_axis *ax);

/*
 * End stops and step size from a config. ZCFW_ERR_INVAL (axis untouched) unless lo < hi
 * and counts_per_step is finite and > 0.
 */
int zcfw_axis_set(zcfw_axis *ax, int64_t lo, int64_t hi, zc_real counts_per_step);

/*
 * End stops from a homing run: the min/max counts the decoder saw since
 * zcfw_quad_track_reset. ZCFW_ERR_INVAL (axis untouched) if the travel is shorter than
 * min_span counts (the motor did not reach both stops).
 */
int zcfw_axis_from_run(zcfw_axis *ax, const zcfw_quad *q, int64_t min_span);

/* Position in motor steps: count / counts_per_step. ZCFW_ERR_INVAL for NULL. */
int zcfw_axis_steps(const zcfw_axis *ax, int64_t count, zc_real *steps);

/*
 * Normalized position (count - lo) / (hi - lo). Inside the end stops ZCFW_OK; outside,
 * *norm is clamped to 0 or 1 and ZCFW_WARN_CLAMPED is returned. ZCFW_ERR_INVAL when the
 * axis has no range (nothing written).
 */
int zcfw_axis_normalize(const zcfw_axis *ax, int64_t count, zc_real *norm);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_QUADRATURE_H */
