/* Axis config rows; see zcfw/axes_config.h. */
#include "zcfw/axes_config.h"
#include "zcfw/text.h"

const char *zcfw_axis_name(int axis)
{
    static const char *const names[ZCFW_AXIS_COUNT] = {"zoom", "focus", "iris"};
    return axis >= 0 && axis < ZCFW_AXIS_COUNT ? names[axis] : "?";
}

static int fault(const char **what, const char *text)
{
    if (what != 0)
        *what = text;
    return ZCFW_ERR_SYNTAX;
}

int zcfw_axes_parse_line(const char *line, size_t len, int *axis, zcfw_axis *out,
                         const char **what)
{
    zcfw_field f[ZCFW_CSV_MAX_FIELDS];
    size_t n;
    int64_t lo, hi;
    double cps;
    int a, rc;
    zcfw_axis ax;
    if (line == 0 || axis == 0 || out == 0)
        return ZCFW_ERR_INVAL;
    if (len > 0 && line[len - 1] == '\r')
        len--;
    if (len == 0)
        return 0;
    rc = zcfw_csv_split(line, len, f, ZCFW_CSV_MAX_FIELDS, &n);
    if (rc != ZCFW_OK || n != 4)
        return fault(what, "expected 4 fields: axis,lo,hi,counts_per_step");
    if (zcfw_field_is(f[0], "axis") && zcfw_field_is(f[1], "lo") && zcfw_field_is(f[2], "hi") &&
        zcfw_field_is(f[3], "counts_per_step"))
        return 0;
    for (a = 0; a < ZCFW_AXIS_COUNT && !zcfw_field_is(f[0], zcfw_axis_name(a)); a++)
        ;
    if (a == ZCFW_AXIS_COUNT)
        return fault(what, "axis must be zoom, focus or iris");
    if (zcfw_parse_int64(f[1], &lo) != ZCFW_OK)
        return fault(what, "lo is not an integer count");
    if (zcfw_parse_int64(f[2], &hi) != ZCFW_OK)
        return fault(what, "hi is not an integer count");
    if (zcfw_parse_decimal(f[3], &cps) != ZCFW_OK)
        return fault(what, "counts_per_step is not a decimal number");
    zcfw_axis_init(&ax);
    if (zcfw_axis_set(&ax, lo, hi, (zc_real)cps) != ZCFW_OK)
        return fault(what, "need lo < hi and counts_per_step > 0");
    *axis = a;
    *out = ax;
    return 1;
}

int zcfw_axes_format_line(int axis, const zcfw_axis *ax, char *out, size_t cap, size_t *len)
{
    char num[24];
    const char *name = zcfw_axis_name(axis);
    size_t n = 0, k, i, part;
    int rc;
    if (ax == 0 || out == 0 || len == 0 || axis < 0 || axis >= ZCFW_AXIS_COUNT ||
        !ax->has_range)
        return ZCFW_ERR_INVAL;
    if (cap < 80)
        return ZCFW_ERR_NOSPACE;
    while (*name != '\0')
        out[n++] = *name++;
    for (part = 0; part < 3; part++) {
        out[n++] = ',';
        if (part == 0)
            rc = zcfw_format_int64(ax->lo, num, sizeof num, &k);
        else if (part == 1)
            rc = zcfw_format_int64(ax->hi, num, sizeof num, &k);
        else
            rc = zcfw_format_decimal((double)ax->counts_per_step, num, sizeof num, &k);
        if (rc != ZCFW_OK)
            return ZCFW_ERR_INVAL;
        for (i = 0; i < k; i++)
            out[n++] = num[i];
    }
    out[n++] = '\n';
    out[n] = '\0';
    *len = n;
    return ZCFW_OK;
}
