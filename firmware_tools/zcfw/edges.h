/*
 * Edge events from several lines merged into decoder input: pure, freestanding C99.
 *
 * The kernel queues each GPIO line's events separately (one file descriptor per line),
 * so a batch read line by line is ordered per line but not across lines. Quadrature
 * decoding needs the A/B edges in time order: zcfw_edges_sort restores it from the
 * kernel timestamps, zcfw_edges_apply feeds the decoders.
 */
#ifndef ZCFW_EDGES_H
#define ZCFW_EDGES_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/quadrature.h"

#ifdef __cplusplus
extern "C" {
#endif

enum zcfw_edge_line { ZCFW_EDGE_A = 0, ZCFW_EDGE_B = 1, ZCFW_EDGE_INDEX = 2 };

typedef struct zcfw_edge {
    uint64_t t_ns;  /* kernel timestamp, ns */
    uint8_t axis;   /* index into the decoder array */
    uint8_t line;   /* zcfw_edge_line */
    uint8_t level;  /* 1 rising, 0 falling */
} zcfw_edge;

/* Sort e[n] by t_ns, keeping the order of equal timestamps (stable insertion sort:
 * batches are short and nearly sorted). */
void zcfw_edges_sort(zcfw_edge *e, size_t n);

/*
 * Feed e[n] in order to q[naxes]: A/B edges through zcfw_quad_edge, index rising edges
 * through zcfw_quad_index (falling index edges are ignored). Returns the number of
 * illegal transitions seen, or ZCFW_ERR_INVAL (nothing applied) if an event names an
 * axis >= naxes or an unknown line.
 */
int zcfw_edges_apply(const zcfw_edge *e, size_t n, zcfw_quad *q, size_t naxes);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_EDGES_H */
