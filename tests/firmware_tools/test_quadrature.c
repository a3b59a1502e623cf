/* Quadrature decoder over synthetic edge sequences: the 16 transitions, bounces, skipped
 * states, saturation, direction changes, homing on the index line, axis normalization. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "zcfw/edges.h"
#include "zcfw/quadrature.h"

/* Ground truth independent of the decoder's table: the Gray phase of a line state
 * (bit 1 = A, bit 0 = B) along the forward sequence 00 -> 10 -> 11 -> 01. */
static int gray_phase(unsigned ab)
{
    static const int phase[4] = {0, 3, 1, 2}; /* 00:0, 01:3, 10:1, 11:2 */
    return phase[ab & 3u];
}

/* Line state at position p (counts): the forward sequence repeated. */
static unsigned state_at(int64_t p)
{
    static const unsigned seq[4] = {0u, 2u, 3u, 1u};
    return seq[((p % 4) + 4) % 4];
}

static void every_transition_decodes_as_the_gray_phase_difference(void **s)
{
    (void)s;
    for (unsigned prev = 0; prev < 4; prev++) {
        for (unsigned next = 0; next < 4; next++) {
            zcfw_quad q;
            int d = (gray_phase(next) - gray_phase(prev) + 4) % 4;
            int expect = d == 0 ? 0 : d == 1 ? 1 : d == 3 ? -1 : ZCFW_QUAD_ILLEGAL;
            zcfw_quad_init(&q, prev);
            assert_int_equal(zcfw_quad_step(&q, next, 77), expect);
            assert_int_equal(q.count, expect == ZCFW_QUAD_ILLEGAL ? 0 : expect);
            assert_int_equal(q.illegal, expect == ZCFW_QUAD_ILLEGAL ? 1 : 0);
            assert_int_equal(q.ab, next);
            assert_int_equal(q.last_ns, expect == 0 ? 0 : 77);
        }
    }
}

static void full_cycles_forward_then_back_return_to_zero(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_quad_init(&q, 0);
    for (int64_t p = 1; p <= 4000; p++)
        assert_int_equal(zcfw_quad_step(&q, state_at(p), (uint64_t)p), 1);
    assert_int_equal(q.count, 4000);
    assert_int_equal(q.dir, 1);
    for (int64_t p = 3999; p >= -8; p--)
        assert_int_equal(zcfw_quad_step(&q, state_at(p), 0), -1);
    assert_int_equal(q.count, -8);
    assert_int_equal(q.min_seen, -8);
    assert_int_equal(q.max_seen, 4000);
    assert_int_equal(q.transitions, 8008);
    assert_int_equal(q.reversals, 1);
    assert_int_equal(q.illegal, 0);
}

static void bounce_on_one_line_nets_a_single_count(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_quad_init(&q, 0);
    /* A chatters up, down, up, down, up while B stays low: three rises, two falls. */
    for (int i = 0; i < 5; i++)
        zcfw_quad_edge(&q, 0, (unsigned)(i % 2 == 0), (uint64_t)i);
    assert_int_equal(q.count, 1);
    assert_int_equal(q.ab, 2);
    assert_int_equal(q.transitions, 5);
    assert_int_equal(q.reversals, 4);
    /* then B rises: the next forward state */
    assert_int_equal(zcfw_quad_edge(&q, 1, 1, 10), 1);
    assert_int_equal(q.count, 2);
}

static void lost_edge_counts_as_repeat_not_motion(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_quad_init(&q, 0);
    assert_int_equal(zcfw_quad_edge(&q, 0, 1, 1), 1);
    /* a second rising edge on A: its falling edge was lost */
    assert_int_equal(zcfw_quad_edge(&q, 0, 1, 2), 0);
    assert_int_equal(q.repeats, 1);
    assert_int_equal(q.count, 1);
    assert_int_equal(q.last_ns, 1);
    assert_int_equal(zcfw_quad_edge(&q, 2, 1, 3), ZCFW_ERR_INVAL);
}

static void skipped_state_is_counted_illegal_and_decoding_resumes(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_quad_init(&q, 0);
    assert_int_equal(zcfw_quad_step(&q, 2, 1), 1);          /* 00 -> 10: +1 */
    assert_int_equal(zcfw_quad_step(&q, 1, 2), ZCFW_QUAD_ILLEGAL); /* 10 -> 01 skips 11 */
    assert_int_equal(q.count, 1); /* not guessed as +2 */
    assert_int_equal(q.illegal, 1);
    assert_int_equal(zcfw_quad_step(&q, 0, 3), 1);          /* 01 -> 00: forward again */
    assert_int_equal(q.count, 2);
    assert_int_equal(zcfw_quad_step(&q, 3, 4), ZCFW_QUAD_ILLEGAL);
    assert_int_equal(zcfw_quad_step(&q, 0, 5), ZCFW_QUAD_ILLEGAL);
    assert_int_equal(q.illegal, 3);
    assert_int_equal(q.count, 2);
}

static void random_walk_count_tracks_true_position(void **s)
{
    (void)s;
    zcfw_quad q;
    uint32_t lcg = 12345u;
    int64_t truth = 0;
    uint32_t reversals = 0;
    int last = 0;
    zcfw_quad_init(&q, state_at(0));
    for (int i = 0; i < 100000; i++) {
        lcg = lcg * 1664525u + 1013904223u;
        int d = (lcg >> 16) % 3 == 0 ? -1 : 1; /* drifts forward, reverses often */
        truth += d;
        if (last != 0 && d != last)
            reversals++;
        last = d;
        assert_int_equal(zcfw_quad_step(&q, state_at(truth), (uint64_t)i), d);
    }
    assert_int_equal(q.count, truth);
    assert_int_equal(q.reversals, reversals);
    assert_true(truth > 20000); /* the walk really went somewhere: 100000/3 net drift */
}

static void counter_saturates_at_int64_limits(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_quad_init(&q, 0);
    q.count = INT64_MAX - 1;
    q.min_seen = q.max_seen = q.count;
    assert_int_equal(zcfw_quad_step(&q, 2, 1), 1);
    assert_int_equal(q.count, INT64_MAX);
    assert_int_equal(q.saturated, 0);
    assert_int_equal(zcfw_quad_step(&q, 3, 2), 1);
    assert_int_equal(q.count, INT64_MAX);
    assert_int_equal(q.saturated, 1);
    assert_int_equal(zcfw_quad_step(&q, 2, 3), -1);
    assert_int_equal(q.count, INT64_MAX - 1);

    zcfw_quad_init(&q, 0);
    q.count = INT64_MIN;
    assert_int_equal(zcfw_quad_step(&q, 1, 1), -1);
    assert_int_equal(q.count, INT64_MIN);
    assert_int_equal(q.saturated, 1);
    /* a homing run over a saturated counter is refused, homing clears the flag */
    zcfw_axis ax;
    zcfw_axis_init(&ax);
    assert_int_equal(zcfw_axis_from_run(&ax, &q, 1), ZCFW_ERR_INVAL);
    zcfw_quad_arm_index(&q);
    assert_int_equal(zcfw_quad_index(&q), 1);
    assert_int_equal(q.count, 0);
    assert_int_equal(q.saturated, 0);
}

static void index_edge_homes_only_when_armed(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_quad_init(&q, 0);
    for (int64_t p = -1; p >= -100; p--)
        zcfw_quad_step(&q, state_at(p), 0);
    for (int64_t p = -99; p <= 537; p++)
        zcfw_quad_step(&q, state_at(p), 0);
    assert_int_equal(zcfw_quad_index(&q), 0); /* not armed */
    assert_int_equal(q.count, 537);
    zcfw_quad_arm_index(&q);
    assert_int_equal(zcfw_quad_index(&q), 1);
    assert_int_equal(q.count, 0);
    assert_int_equal(q.homed, 1);
    assert_int_equal(q.min_seen, -637);
    assert_int_equal(q.max_seen, 0);
    assert_int_equal(zcfw_quad_index(&q), 0); /* disarmed after homing */
    zcfw_quad_step(&q, state_at(538), 0);
    assert_int_equal(q.count, 1);
}

static void homing_run_sets_end_stops_and_normalizes(void **s)
{
    (void)s;
    zcfw_quad q;
    zcfw_axis ax;
    zc_real v;
    zcfw_quad_init(&q, 0);
    zcfw_axis_init(&ax);
    assert_int_equal(zcfw_axis_normalize(&ax, 0, &v), ZCFW_ERR_INVAL); /* no range yet */
    zcfw_quad_track_reset(&q);
    for (int64_t p = 1; p <= 400; p++)
        zcfw_quad_step(&q, state_at(p), 0);
    for (int64_t p = 399; p >= -400; p--)
        zcfw_quad_step(&q, state_at(p), 0);
    assert_int_equal(zcfw_axis_from_run(&ax, &q, 1000), ZCFW_ERR_INVAL); /* span 800 */
    assert_int_equal(zcfw_axis_from_run(&ax, &q, 800), ZCFW_OK);
    assert_int_equal(ax.lo, -400);
    assert_int_equal(ax.hi, 400);
    assert_int_equal(zcfw_axis_normalize(&ax, 0, &v), ZCFW_OK);
    assert_true(v == 0.5);
    assert_int_equal(zcfw_axis_normalize(&ax, -200, &v), ZCFW_OK);
    assert_true(v == 0.25);
    assert_int_equal(zcfw_axis_normalize(&ax, 400, &v), ZCFW_OK);
    assert_true(v == 1);
    assert_int_equal(zcfw_axis_normalize(&ax, 401, &v), ZCFW_WARN_CLAMPED);
    assert_true(v == 1);
    assert_int_equal(zcfw_axis_normalize(&ax, INT64_MIN, &v), ZCFW_WARN_CLAMPED);
    assert_true(v == 0);
}

static void axis_config_is_validated_and_steps_scale(void **s)
{
    (void)s;
    zcfw_axis ax;
    zc_real st, v;
    zcfw_axis_init(&ax);
    assert_int_equal(zcfw_axis_set(&ax, 10, 10, 4), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_axis_set(&ax, 0, 10, 0), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_axis_set(&ax, 0, 10, (zc_real)0 / (zc_real)0), ZCFW_ERR_INVAL);
    assert_int_equal(ax.has_range, 0);
    assert_int_equal(zcfw_axis_set(&ax, INT64_MIN, INT64_MAX, 4), ZCFW_OK);
    assert_int_equal(zcfw_axis_normalize(&ax, 0, &v), ZCFW_OK);
    assert_true(v > 0.4999999 && v < 0.5000001); /* full int64 span: no overflow */
    assert_int_equal(zcfw_axis_steps(&ax, -18, &st), ZCFW_OK);
    assert_true(st == -4.5);
}

static void per_line_batches_merge_into_time_order(void **s)
{
    (void)s;
    /* Axis 0 moves forward 40 counts, axis 1 backward 12, edges 1 us apart; the events
     * arrive grouped by line (all of axis 0's A, then its B, ...) as a batch read of the
     * separate kernel queues delivers them. An index pulse on axis 1 at count -6. */
    zcfw_edge e[64];
    size_t n = 0;
    zcfw_quad q[2];
    zcfw_quad_init(&q[0], 0);
    zcfw_quad_init(&q[1], 0);
    zcfw_quad_arm_index(&q[1]);
    for (unsigned line = 0; line < 2; line++)
        for (int axis = 0; axis < 2; axis++) {
            int steps = axis == 0 ? 40 : 12;
            for (int p = 1; p <= steps; p++) {
                int64_t pos = axis == 0 ? p : -p;
                unsigned prev = state_at(axis == 0 ? p - 1 : -(p - 1)), now = state_at(pos);
                unsigned bit = line == 0 ? 2u : 1u;
                if ((prev ^ now) & bit) {
                    zcfw_edge x = {(uint64_t)p * 1000u + (unsigned)axis, (uint8_t)axis,
                                   (uint8_t)line, (uint8_t)((now & bit) != 0)};
                    e[n++] = x;
                }
            }
        }
    zcfw_edge idx = {6000u + 1u + 500u, 1, ZCFW_EDGE_INDEX, 1}; /* after axis 1's 6th edge */
    e[n++] = idx;
    assert_int_equal(n, 40 + 12 + 1);
    /* applied unsorted, the decoder sees A's edges without B's: everything is wrong */
    zcfw_quad bad[2];
    zcfw_quad_init(&bad[0], 0);
    zcfw_quad_init(&bad[1], 0);
    zcfw_edges_apply(e, n, bad, 2);
    assert_true(bad[0].count != 40);
    zcfw_edges_sort(e, n);
    for (size_t i = 1; i < n; i++)
        assert_true(e[i - 1].t_ns <= e[i].t_ns);
    assert_int_equal(zcfw_edges_apply(e, n, q, 2), 0);
    assert_int_equal(q[0].count, 40);
    assert_int_equal(q[1].count, -6); /* homed at -6, then 6 more backward */
    assert_int_equal(q[1].homed, 1);
    zcfw_edge wrong = {0, 2, ZCFW_EDGE_A, 1};
    assert_int_equal(zcfw_edges_apply(&wrong, 1, q, 2), ZCFW_ERR_INVAL);
    assert_int_equal(q[0].count, 40);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_transition_decodes_as_the_gray_phase_difference),
        cmocka_unit_test(full_cycles_forward_then_back_return_to_zero),
        cmocka_unit_test(bounce_on_one_line_nets_a_single_count),
        cmocka_unit_test(lost_edge_counts_as_repeat_not_motion),
        cmocka_unit_test(skipped_state_is_counted_illegal_and_decoding_resumes),
        cmocka_unit_test(random_walk_count_tracks_true_position),
        cmocka_unit_test(counter_saturates_at_int64_limits),
        cmocka_unit_test(index_edge_homes_only_when_armed),
        cmocka_unit_test(homing_run_sets_end_stops_and_normalizes),
        cmocka_unit_test(axis_config_is_validated_and_steps_scale),
        cmocka_unit_test(per_line_batches_merge_into_time_order),
    };
    return cmocka_run_group_tests_name("firmware_tools/quadrature", tests, NULL, NULL);
}
