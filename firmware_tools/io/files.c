/* PGM images, manifest appends and axis config files; see zcfw/files.h. */
#include "zcfw/files.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

int zcfw_write_pgm16(const char *path, uint32_t width, uint32_t height, const uint16_t *px,
                     char *err, size_t cap)
{
    FILE *f = fopen(path, "wb");
    uint8_t row[2 * 4096];
    int ok;
    if (f == NULL) {
        snprintf(err, cap, "%s: cannot create (%s)", path, strerror(errno));
        return ZCFW_ERR_IO;
    }
    ok = fprintf(f, "P5\n%u %u\n65535\n", width, height) > 0;
    for (uint32_t y = 0; ok && y < height; y++) {
        for (uint32_t x0 = 0; ok && x0 < width; x0 += 4096) {
            uint32_t n = width - x0 < 4096 ? width - x0 : 4096;
            for (uint32_t i = 0; i < n; i++) {
                uint16_t v = px[(size_t)y * width + x0 + i];
                row[2 * i] = (uint8_t)(v >> 8);
                row[2 * i + 1] = (uint8_t)(v & 0xFF);
            }
            ok = fwrite(row, 2, n, f) == n;
        }
    }
    if (fclose(f) != 0)
        ok = 0;
    if (!ok) {
        snprintf(err, cap, "%s: write failed (%s)", path, strerror(errno));
        remove(path);
        return ZCFW_ERR_IO;
    }
    return ZCFW_OK;
}

int zcfw_manifest_append(const char *dir, const zcfw_manifest_row *row, char *err, size_t cap)
{
    char path[4096], line[ZCFW_MANIFEST_LINE_MAX], first[ZCFW_MANIFEST_LINE_MAX];
    zcfw_manifest_error me = {-1, ""};
    size_t n;
    long size;
    FILE *f;
    if (snprintf(path, sizeof path, "%s/captures.csv", dir) >= (int)sizeof path) {
        snprintf(err, cap, "%s: directory name too long", dir);
        return ZCFW_ERR_INVAL;
    }
    if (zcfw_manifest_format(row, line, sizeof line, &n, &me) != ZCFW_OK) {
        snprintf(err, cap, "%s: cannot record %s: field %s: %s", path, row->file,
                 zcfw_manifest_field_name(me.field), me.what);
        return ZCFW_ERR_INVAL;
    }
    f = fopen(path, "a+");
    if (f == NULL) {
        snprintf(err, cap, "%s: cannot open for appending (%s)", path, strerror(errno));
        return ZCFW_ERR_IO;
    }
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    if (size > 0) {
        rewind(f);
        if (fgets(first, sizeof first, f) == NULL ||
            !zcfw_manifest_is_header(first, strcspn(first, "\n"))) {
            fclose(f);
            snprintf(err, cap, "%s: first line is not the manifest header \"%s\"", path,
                     ZCFW_MANIFEST_HEADER);
            return ZCFW_ERR_SYNTAX;
        }
    }
    /* "a+" writes always go to the end, whatever was read */
    if ((size <= 0 && fputs(ZCFW_MANIFEST_HEADER "\n", f) < 0) || fputs(line, f) < 0 ||
        fclose(f) != 0) {
        snprintf(err, cap, "%s: write failed (%s)", path, strerror(errno));
        return ZCFW_ERR_IO;
    }
    return ZCFW_OK;
}

int zcfw_axes_load(const char *path, zcfw_axis axes[ZCFW_AXIS_COUNT],
                   uint8_t has[ZCFW_AXIS_COUNT], char *err, size_t cap)
{
    char line[512];
    unsigned lineno = 0;
    uint8_t seen[ZCFW_AXIS_COUNT] = {0};
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        snprintf(err, cap, "%s: cannot open axis config (%s)", path, strerror(errno));
        return ZCFW_ERR_IO;
    }
    while (fgets(line, sizeof line, f) != NULL) {
        size_t len = strcspn(line, "\n");
        const char *what = "";
        zcfw_axis ax;
        int axis, rc;
        lineno++;
        if (line[len] != '\n' && !feof(f)) {
            fclose(f);
            snprintf(err, cap, "%s:%u: line longer than %zu characters", path, lineno,
                     sizeof line - 2);
            return ZCFW_ERR_SYNTAX;
        }
        rc = zcfw_axes_parse_line(line, len, &axis, &ax, &what);
        if (rc < 0) {
            fclose(f);
            snprintf(err, cap, "%s:%u: %s", path, lineno, what);
            return ZCFW_ERR_SYNTAX;
        }
        if (rc == 1) {
            if (seen[axis]) { /* one row per axis: a second one would silently win */
                fclose(f);
                snprintf(err, cap, "%s:%u: a second %s row (one row per axis)", path, lineno,
                         zcfw_axis_name(axis));
                return ZCFW_ERR_SYNTAX;
            }
            axes[axis] = ax;
            has[axis] = 1;
            seen[axis] = 1;
        }
    }
    fclose(f);
    return ZCFW_OK;
}

int zcfw_axes_save(const char *path, const zcfw_axis axes[ZCFW_AXIS_COUNT],
                   const uint8_t has[ZCFW_AXIS_COUNT], char *err, size_t cap)
{
    char line[96];
    size_t n;
    int ok;
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        snprintf(err, cap, "%s: cannot create (%s)", path, strerror(errno));
        return ZCFW_ERR_IO;
    }
    ok = fputs(ZCFW_AXES_HEADER "\n", f) >= 0;
    for (int a = 0; ok && a < ZCFW_AXIS_COUNT; a++)
        if (has[a] && zcfw_axes_format_line(a, &axes[a], line, sizeof line, &n) == ZCFW_OK)
            ok = fputs(line, f) >= 0;
    if (fclose(f) != 0 || !ok) {
        snprintf(err, cap, "%s: write failed (%s)", path, strerror(errno));
        return ZCFW_ERR_IO;
    }
    return ZCFW_OK;
}
