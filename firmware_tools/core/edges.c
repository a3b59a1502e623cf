/* Merging per-line edge events into time order for the decoders; see zcfw/edges.h. */
#include "zcfw/edges.h"

void zcfw_edges_sort(zcfw_edge *e, size_t n)
{
    size_t i, j;
    for (i = 1; i < n; i++) {
        zcfw_edge x = e[i];
        for (j = i; j > 0 && e[j - 1].t_ns > x.t_ns; j--)
            e[j] = e[j - 1];
        e[j] = x;
    }
}

int zcfw_edges_apply(const zcfw_edge *e, size_t n, zcfw_quad *q, size_t naxes)
{
    size_t i;
    int illegal = 0;
    if ((e == 0 && n > 0) || q == 0)
        return ZCFW_ERR_INVAL;
    for (i = 0; i < n; i++)
        if (e[i].axis >= naxes || e[i].line > ZCFW_EDGE_INDEX)
            return ZCFW_ERR_INVAL;
    for (i = 0; i < n; i++) {
        zcfw_quad *d = &q[e[i].axis];
        if (e[i].line == ZCFW_EDGE_INDEX) {
            if (e[i].level)
                zcfw_quad_index(d);
        } else if (zcfw_quad_edge(d, e[i].line, e[i].level, e[i].t_ns) == ZCFW_QUAD_ILLEGAL) {
            illegal++;
        }
    }
    return illegal;
}
