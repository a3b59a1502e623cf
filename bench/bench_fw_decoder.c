/*
 * Quadrature decoder throughput (target >= 10 million transitions per second on the host),
 * side by side with a conventional branching decoder (the if/else form common in
 * encoder libraries), over the same synthetic line-state sequence; and the GPIO event
 * path (per-line batches merged by timestamp, then decoded).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "zcfw/edges.h"
#include "zcfw/quadrature.h"

#define N_STATES (4u * 1000u * 1000u)

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Peer: decide by comparing which line changed and the other line's level. */
typedef struct branchy { int64_t count; unsigned a, b; uint32_t illegal; } branchy;

static void branchy_step(branchy *d, unsigned ab)
{
    unsigned a = (ab >> 1) & 1u, b = ab & 1u;
    if (a != d->a && b != d->b) {
        d->illegal++;
    } else if (a != d->a) {
        if (a == b)
            d->count--;
        else
            d->count++;
    } else if (b != d->b) {
        if (a == b)
            d->count++;
        else
            d->count--;
    }
    d->a = a;
    d->b = b;
}

int main(void)
{
    static const unsigned seq[4] = {0u, 2u, 3u, 1u};
    uint8_t *states = malloc(N_STATES);
    uint32_t lcg = 2024u;
    int64_t pos = 0;
    size_t i;
    int rep;
    if (states == NULL)
        return 1;
    /* a walk that drifts forward with frequent reversals and 1 in 4096 skipped states */
    for (i = 0; i < N_STATES; i++) {
        lcg = lcg * 1664525u + 1013904223u;
        if ((lcg >> 20) % 4096u == 0)
            pos += 2;
        else
            pos += (lcg >> 16) % 3u == 0 ? -1 : 1;
        states[i] = (uint8_t)seq[((pos % 4) + 4) % 4];
    }

    double best_table = 1e9, best_branchy = 1e9;
    zcfw_quad q;
    branchy d;
    for (rep = 0; rep < 5; rep++) {
        double t0 = now_s();
        zcfw_quad_init(&q, 0);
        for (i = 0; i < N_STATES; i++)
            zcfw_quad_step(&q, states[i], i);
        double t1 = now_s();
        d.count = 0;
        d.a = d.b = 0;
        d.illegal = 0;
        for (i = 0; i < N_STATES; i++)
            branchy_step(&d, states[i]);
        double t2 = now_s();
        if (t1 - t0 < best_table)
            best_table = t1 - t0;
        if (t2 - t1 < best_branchy)
            best_branchy = t2 - t1;
    }
    if (q.count != d.count || q.illegal != d.illegal) {
        fprintf(stderr, "bench_fw_decoder: decoders disagree: %lld/%u vs %lld/%u\n",
                (long long)q.count, q.illegal, (long long)d.count, d.illegal);
        return 1;
    }
    printf("quadrature decoder, %u line states (count %lld, illegal %u), best of 5:\n",
           N_STATES, (long long)q.count, q.illegal);
    printf("  zcfw_quad_step (table)   %6.2f ns/transition  %7.1f M transitions/s  (target >= 10)\n",
           best_table * 1e9 / N_STATES, N_STATES / best_table * 1e-6);
    printf("  branching decoder (peer) %6.2f ns/transition  %7.1f M transitions/s\n",
           best_branchy * 1e9 / N_STATES, N_STATES / best_branchy * 1e-6);
    printf("  ratio table/peer time    %6.2f\n", best_table / best_branchy);

    /* GPIO path: batches of 16 A edges and 16 B edges (one kernel read per line), sorted
     * by timestamp, decoded. */
    enum { BATCH = 32 };
    zcfw_edge batch[BATCH], work[BATCH];
    size_t na = 0, nb = 0;
    unsigned prev = 0;
    for (i = 1; na + nb < BATCH; i++) {
        unsigned now = seq[i % 4], diff = prev ^ now;
        zcfw_edge e = {i * 1000u, 0, (uint8_t)(diff & 2u ? ZCFW_EDGE_A : ZCFW_EDGE_B),
                       (uint8_t)((diff & 2u ? now >> 1 : now) & 1u)};
        if (diff & 2u)
            batch[na++] = e;
        else
            work[nb++] = e;
        prev = now;
    }
    for (i = 0; i < nb; i++)
        batch[na + i] = work[i];
    double best_events = 1e9;
    const unsigned rounds = 50000;
    for (rep = 0; rep < 5; rep++) {
        zcfw_quad_init(&q, 0);
        double t0 = now_s();
        for (unsigned r = 0; r < rounds; r++) {
            for (i = 0; i < BATCH; i++) {
                work[i] = batch[i];
                work[i].t_ns += (uint64_t)r * BATCH * 1000u;
            }
            zcfw_edges_sort(work, BATCH);
            zcfw_edges_apply(work, BATCH, &q, 1);
        }
        double t = now_s() - t0;
        if (t < best_events)
            best_events = t;
    }
    if (q.count != (int64_t)rounds * BATCH || q.illegal != 0) {
        fprintf(stderr, "bench_fw_decoder: event path decoded %lld, expected %lld\n",
                (long long)q.count, (long long)rounds * BATCH);
        return 1;
    }
    printf("  GPIO event path (merge 16+16 per-line events, decode) %6.2f ns/edge  %7.1f M edges/s\n",
           best_events * 1e9 / ((double)rounds * BATCH), (double)rounds * BATCH / best_events * 1e-6);
    free(states);
    return 0;
}
