/*
 * Axis config file (end stops and step size per motor), CSV, pure C99:
 *
 *   axis,lo,hi,counts_per_step
 *   zoom,-120,40215,4
 *   focus,0,18000,4
 *
 * axis is zoom, focus or iris; lo < hi are the end stops in encoder counts (integers),
 * counts_per_step a decimal > 0. zc-encoder --home-run writes such a file.
 */
#ifndef ZCFW_AXES_CONFIG_H
#define ZCFW_AXES_CONFIG_H

#include <stddef.h>
#include "zcfw/quadrature.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_AXES_HEADER "axis,lo,hi,counts_per_step"

enum zcfw_axis_id { ZCFW_AXIS_ZOOM = 0, ZCFW_AXIS_FOCUS = 1, ZCFW_AXIS_IRIS = 2, ZCFW_AXIS_COUNT = 3 };

/* "zoom", "focus", "iris" (or "?" out of range). */
const char *zcfw_axis_name(int axis);

/*
 * Parse one line (without newline). Returns 0 for the header or an empty line (nothing
 * set), 1 with *axis and *out set for a data row, or ZCFW_ERR_SYNTAX with *what (may be
 * NULL) pointing to a static description of the fault.
 */
int zcfw_axes_parse_line(const char *line, size_t len, int *axis, zcfw_axis *out,
                         const char **what);

/* Format one data row "name,lo,hi,counts_per_step\n" into out[cap] (cap >= 80). */
int zcfw_axes_format_line(int axis, const zcfw_axis *ax, char *out, size_t cap, size_t *len);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_AXES_CONFIG_H */
