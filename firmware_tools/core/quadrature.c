/* Quadrature decoding through a (previous, new) transition table; see zcfw/quadrature.h. */
#include "zcfw/quadrature.h"

/*
 * Index (previous << 2) | new, states as bit 1 = A, bit 0 = B. Forward Gray order is
 * 0 -> 2 -> 3 -> 1 -> 0. ZCFW_QUAD_ILLEGAL marks the four pairs where both lines changed.
 */
#define ILL ZCFW_QUAD_ILLEGAL
static const int8_t quad_table[16] = {
    /* prev 00: to 00, 01, 10, 11 */ 0, -1, +1, ILL,
    /* prev 01 */                   +1, 0, ILL, -1,
    /* prev 10 */                   -1, ILL, 0, +1,
    /* prev 11 */                   ILL, +1, -1, 0,
};
#undef ILL

void zcfw_quad_init(zcfw_quad *q, unsigned ab)
{
    zcfw_quad z = {0};
    z.ab = (uint8_t)(ab & 3u);
    *q = z;
}

int zcfw_quad_step(zcfw_quad *q, unsigned ab, uint64_t t_ns)
{
    unsigned next = ab & 3u;
    int delta = quad_table[(q->ab << 2) | next];
    int64_t limit, c;
    q->ab = (uint8_t)next;
    if (delta == 0)
        return 0;
    q->last_ns = t_ns;
    if (delta == ZCFW_QUAD_ILLEGAL) {
        q->illegal++;
        return ZCFW_QUAD_ILLEGAL;
    }
    /* The common path, written to compile to conditional moves: a random walk reverses
     * unpredictably, so branches on direction would mispredict. */
    q->transitions++;
    q->reversals += (uint32_t)(q->dir == -delta);
    q->dir = (int8_t)delta;
    limit = delta > 0 ? INT64_MAX : INT64_MIN;
    if (q->count == limit) {
        q->saturated = 1;
        return delta;
    }
    c = q->count + delta;
    q->count = c;
    q->max_seen = c > q->max_seen ? c : q->max_seen;
    q->min_seen = c < q->min_seen ? c : q->min_seen;
    return delta;
}

int zcfw_quad_edge(zcfw_quad *q, unsigned line, unsigned level, uint64_t t_ns)
{
    unsigned bit, ab;
    if (line > 1)
        return ZCFW_ERR_INVAL;
    bit = line == 0 ? 2u : 1u;
    ab = level ? (q->ab | bit) : (q->ab & ~bit);
    if (ab == q->ab) {
        q->repeats++;
        return 0;
    }
    return zcfw_quad_step(q, ab, t_ns);
}

void zcfw_quad_arm_index(zcfw_quad *q)
{
    q->index_armed = 1;
}

int zcfw_quad_index(zcfw_quad *q)
{
    if (!q->index_armed)
        return 0;
    /* Shift the tracked range with the origin. min_seen <= count <= max_seen, so the
     * unsigned differences are exact; a travel beyond int64_t restarts tracking. */
    uint64_t below = (uint64_t)q->count - (uint64_t)q->min_seen;
    uint64_t above = (uint64_t)q->max_seen - (uint64_t)q->count;
    if (q->saturated || below > (uint64_t)INT64_MAX || above > (uint64_t)INT64_MAX) {
        q->min_seen = q->max_seen = 0;
    } else {
        q->min_seen = -(int64_t)below;
        q->max_seen = (int64_t)above;
    }
    q->count = 0;
    q->homed = 1;
    q->saturated = 0;
    q->index_armed = 0;
    return 1;
}

void zcfw_quad_track_reset(zcfw_quad *q)
{
    q->min_seen = q->max_seen = q->count;
}

void zcfw_axis_init(zcfw_axis *ax)
{
    zcfw_axis z = {0};
    z.counts_per_step = 1;
    *ax = z;
}

static int real_is_positive_finite(zc_real v)
{
    /* v == v rejects NaN; the upper bound rejects +Inf without libm. */
    return v == v && v > 0 && v < (zc_real)1e30;
}

int zcfw_axis_set(zcfw_axis *ax, int64_t lo, int64_t hi, zc_real counts_per_step)
{
    if (ax == 0 || !(lo < hi) || !real_is_positive_finite(counts_per_step))
        return ZCFW_ERR_INVAL;
    ax->lo = lo;
    ax->hi = hi;
    ax->counts_per_step = counts_per_step;
    ax->has_range = 1;
    return ZCFW_OK;
}

int zcfw_axis_from_run(zcfw_axis *ax, const zcfw_quad *q, int64_t min_span)
{
    if (ax == 0 || q == 0 || min_span < 1)
        return ZCFW_ERR_INVAL;
    /* max_seen >= min_seen: their unsigned difference is exact. */
    if (q->saturated || (uint64_t)q->max_seen - (uint64_t)q->min_seen < (uint64_t)min_span)
        return ZCFW_ERR_INVAL;
    return zcfw_axis_set(ax, q->min_seen, q->max_seen, ax->counts_per_step);
}

int zcfw_axis_steps(const zcfw_axis *ax, int64_t count, zc_real *steps)
{
    if (ax == 0 || steps == 0 || !real_is_positive_finite(ax->counts_per_step))
        return ZCFW_ERR_INVAL;
    *steps = (zc_real)count / ax->counts_per_step;
    return ZCFW_OK;
}

int zcfw_axis_normalize(const zcfw_axis *ax, int64_t count, zc_real *norm)
{
    if (ax == 0 || norm == 0 || !ax->has_range || !(ax->lo < ax->hi))
        return ZCFW_ERR_INVAL;
    if (count <= ax->lo) {
        *norm = 0;
        return count < ax->lo ? ZCFW_WARN_CLAMPED : ZCFW_OK;
    }
    if (count >= ax->hi) {
        *norm = 1;
        return count > ax->hi ? ZCFW_WARN_CLAMPED : ZCFW_OK;
    }
    /* lo < count < hi: both differences are positive and fit in uint64_t. */
    *norm = (zc_real)((uint64_t)count - (uint64_t)ax->lo) /
            (zc_real)((uint64_t)ax->hi - (uint64_t)ax->lo);
    return ZCFW_OK;
}
