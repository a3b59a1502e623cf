/* libFuzzer harness: manifest rows and axis config rows over arbitrary bytes; a row that
 * parses must format and parse back to the same values. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "zcfw/axes_config.h"
#include "zcfw/manifest.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_manifest_line(const char *line, size_t len)
{
    zcfw_manifest_row row, back;
    zcfw_manifest_error err;
    char out[ZCFW_MANIFEST_LINE_MAX];
    size_t n;
    (void)zcfw_manifest_is_header(line, len);
    if (zcfw_manifest_parse(line, len, &row, &err) != ZCFW_OK) {
        if (err.what == NULL || zcfw_manifest_field_name(err.field) == NULL)
            abort();
        return;
    }
    if (zcfw_manifest_format(&row, out, sizeof out, &n, &err) != ZCFW_OK || n < 1 ||
        out[n - 1] != '\n' || zcfw_manifest_parse(out, n - 1, &back, &err) != ZCFW_OK)
        abort();
    if (strcmp(row.file, back.file) != 0 || row.frames != back.frames ||
        row.t_sec != back.t_sec || row.t_usec != back.t_usec)
        abort();
    for (int i = 0; i < 3; i++) {
        double d = row.pos[i] - back.pos[i];
        /* the writer rounds to 6 decimals */
        if (row.has_pos[i] != back.has_pos[i] || d > 5.1e-7 || d < -5.1e-7)
            abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *text = (const char *)data;
    size_t start = 0, i;
    for (i = 0; i <= size; i++) {
        if (i == size || text[i] == '\n') {
            zcfw_axis ax;
            int axis;
            const char *what;
            check_manifest_line(text + start, i - start);
            if (zcfw_axes_parse_line(text + start, i - start, &axis, &ax, &what) == 1 &&
                (axis < 0 || axis >= ZCFW_AXIS_COUNT || !(ax.lo < ax.hi)))
                abort();
            start = i + 1;
        }
    }
    return 0;
}
