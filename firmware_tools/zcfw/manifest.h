/*
 * The capture manifest DIR/captures.csv that zc-capture appends to and zoomcal reads:
 * pure, freestanding C99 (rows formatted into and parsed from caller buffers).
 *
 *   file,zoom,focus,iris,frames,timestamp
 *   capture_0001.pgm,1234,567.5,,32,1765597513.123456
 *
 * file       image file name relative to DIR: 1..255 characters from [A-Za-z0-9._+/-],
 *            not starting with '/', no ".." component
 * zoom/focus/iris  motor position at capture time (units as chosen by the capture's
 *            --units: counts, steps or normalized [0, 1]); empty = not measured
 * frames     number of frames averaged, 1..4096
 * timestamp  capture time, seconds since 1970-01-01 UTC with up to 6 decimals,
 *            at most ZCFW_MANIFEST_T_MAX
 * Numbers use the forms of zcfw/text.h (no exponent). Lines end in "\n" ("\r\n" read too).
 */
#ifndef ZCFW_MANIFEST_H
#define ZCFW_MANIFEST_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_MANIFEST_HEADER "file,zoom,focus,iris,frames,timestamp"
#define ZCFW_MANIFEST_FILE_MAX 256 /* file name bytes including the NUL */
#define ZCFW_MANIFEST_LINE_MAX 400 /* longest formatted row, newline and NUL included */
#define ZCFW_MANIFEST_T_MAX 999999999999LL /* largest timestamp, whole seconds */

enum zcfw_manifest_field {
    ZCFW_MF_FILE = 0, ZCFW_MF_ZOOM, ZCFW_MF_FOCUS, ZCFW_MF_IRIS, ZCFW_MF_FRAMES,
    ZCFW_MF_TIMESTAMP, ZCFW_MF_COUNT
};

typedef struct zcfw_manifest_row {
    char file[ZCFW_MANIFEST_FILE_MAX];
    double pos[3];        /* zoom, focus, iris */
    uint8_t has_pos[3];   /* 0: field empty (not measured) */
    uint32_t frames;
    int64_t t_sec;        /* timestamp: whole seconds since the epoch, >= 0 */
    uint32_t t_usec;      /* and microseconds, 0..999999 */
} zcfw_manifest_row;

/* What was wrong with a line that did not parse. */
typedef struct zcfw_manifest_error {
    int field;            /* zcfw_manifest_field, or -1 for the line as a whole */
    const char *what;     /* static English text */
} zcfw_manifest_error;

/* Column name of a field ("file", "zoom", ...; "line" for -1). */
const char *zcfw_manifest_field_name(int field);

/* 1 when line[len] (without newline, an optional trailing '\r') is the header row. */
int zcfw_manifest_is_header(const char *line, size_t len);

/*
 * Parse one data row line[len] (without the newline). On ZCFW_ERR_SYNTAX, *err (may be
 * NULL) names the field and the fault and *row is untouched.
 */
int zcfw_manifest_parse(const char *line, size_t len, zcfw_manifest_row *row,
                        zcfw_manifest_error *err);

/*
 * The same for a row already split into n fields (field[i] of len[i] bytes, no NUL needed;
 * e.g. by an RFC 4180 reader that has removed quotes): the checks of zcfw_manifest_parse on
 * each field. ZCFW_ERR_SYNTAX with *err when n is not 6 or a field is wrong; ZCFW_ERR_INVAL
 * for NULL arrays.
 */
int zcfw_manifest_parse_fields(const char *const field[], const size_t len[], size_t n,
                               zcfw_manifest_row *row, zcfw_manifest_error *err);

/*
 * Format a row, newline included and NUL-terminated, into out[cap]; *len excludes the NUL.
 * ZCFW_ERR_INVAL (with *err) for a row that would not parse back (bad name, |pos| >= 1e9,
 * frames out of range, ...), ZCFW_ERR_NOSPACE if cap < ZCFW_MANIFEST_LINE_MAX.
 */
int zcfw_manifest_format(const zcfw_manifest_row *row, char *out, size_t cap, size_t *len,
                         zcfw_manifest_error *err);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_MANIFEST_H */
