/* Positions to intrinsics JSON through the zoom/focus table; see zcfw/monitor.h. */
#include "zcfw/monitor.h"

#include <stdio.h>

int zcfw_monitor_line(const zc_table *t, const zcfw_positions *p, char *out, size_t cap,
                      char *err, size_t ecap)
{
    const double *focus_axis;
    size_t n_focus;
    double zoom, focus;
    zc_intrinsics in;
    int rc, n, clamped;
    if (!p->has[0]) {
        snprintf(err, ecap, "no zoom position from the source");
        return ZCFW_ERR_INVAL;
    }
    zoom = p->value[0];
    if (p->has[1]) {
        focus = p->value[1];
    } else if (zc_table_axes(t, NULL, NULL, &focus_axis, &n_focus) == ZC_OK && n_focus == 1) {
        focus = focus_axis[0];
    } else {
        snprintf(err, ecap, "the table has a focus axis but the source gives no focus position");
        return ZCFW_ERR_INVAL;
    }
    rc = zc_table_lookup(t, (zc_real)zoom, (zc_real)focus, &in);
    if (rc < 0) {
        snprintf(err, ecap, "table lookup at zoom %.10g, focus %.10g failed: %s", zoom, focus,
                 zc_status_str(rc));
        return ZCFW_ERR_INVAL;
    }
    clamped = rc == ZC_WARN_CLAMPED || p->clamped[0] || (p->has[1] && p->clamped[1]);
    n = snprintf(out, cap,
                 "{\"t\":%lld.%06lld,\"zoom\":%.10g,\"focus\":%.10g,\"clamped\":%s,"
                 "\"x0\":%.10g,\"y0\":%.10g,\"fx\":%.10g,\"fy\":%.10g,\"r0\":%.10g,"
                 "\"a1\":%.10g,\"a2\":%.10g,\"a3\":%.10g,\"p1\":%.10g,\"p2\":%.10g,"
                 "\"p3\":%.10g}\n",
                 (long long)(p->t_us / 1000000), (long long)(p->t_us % 1000000), zoom, focus,
                 clamped ? "true" : "false", (double)in.x0, (double)in.y0, (double)in.fx,
                 (double)in.fy, (double)in.r0, (double)in.a1, (double)in.a2, (double)in.a3,
                 (double)in.p1, (double)in.p2, (double)in.p3);
    if (n < 0 || (size_t)n >= cap) {
        snprintf(err, ecap, "output buffer too small");
        return ZCFW_ERR_NOSPACE;
    }
    return ZCFW_OK;
}
