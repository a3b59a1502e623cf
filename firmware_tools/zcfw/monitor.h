/*
 * zc-monitor's per-sample step: motor positions -> zc_table_lookup -> one JSON line.
 * Kept apart from the tool so the benchmark times exactly what the tool runs.
 */
#ifndef ZCFW_MONITOR_H
#define ZCFW_MONITOR_H

#include <stddef.h>
#include "zcfw/source.h"
#include "zoomcal/zoomcal.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Look the intrinsics up at p's zoom and focus (in the units the table was built in;
 * a 1-D table over zoom needs no focus axis: its single focus node is used) and write
 *   {"t":S,"zoom":Z,"focus":F,"clamped":B,"x0":..,"y0":..,"fx":..,"fy":..,"r0":..,
 *    "a1":..,"a2":..,"a3":..,"p1":..,"p2":..,"p3":..}\n
 * into out[cap]. "clamped" is true when a motor was outside its end stops (norm units)
 * or the setting outside the table's calibrated range (ZC_WARN_CLAMPED). Returns
 * ZCFW_OK, or ZCFW_ERR_INVAL with a message in err[ecap] (no zoom position, no focus for
 * a 2-D table, lookup error), ZCFW_ERR_NOSPACE if out is too small (512 bytes suffice).
 */
int zcfw_monitor_line(const zc_table *t, const zcfw_positions *p, char *out, size_t cap,
                      char *err, size_t ecap);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_MONITOR_H */
