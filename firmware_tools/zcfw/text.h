/*
 * Minimal text fields for the manifest and axis config CSV files: pure, freestanding C99
 * (no stdio, no locale, no heap). Only the forms these files use are accepted, so what
 * zcfw_format_decimal writes zcfw_parse_decimal reads back exactly.
 *
 *   integer:  [-]digits                  at most 18 digits
 *   decimal:  [-]digits[.digits]         at most 15 digits in all (exact in a double),
 *                                        no exponent, no leading '+', no blanks
 */
#ifndef ZCFW_TEXT_H
#define ZCFW_TEXT_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_CSV_MAX_FIELDS 8

/* A slice of a line (not NUL-terminated). */
typedef struct zcfw_field {
    const char *s;
    size_t len;
} zcfw_field;

/*
 * Split line[len] (no newline; one trailing '\r' is dropped) on commas into fields[max].
 * No quoting: a '"' anywhere is ZCFW_ERR_SYNTAX. ZCFW_ERR_NOSPACE for more than max fields.
 */
int zcfw_csv_split(const char *line, size_t len, zcfw_field *fields, size_t max, size_t *n);

/* 1 when field equals the NUL-terminated word, else 0. */
int zcfw_field_is(zcfw_field f, const char *word);

/* Parse an integer field; ZCFW_ERR_SYNTAX (nothing written) if not of the form above. */
int zcfw_parse_int64(zcfw_field f, int64_t *out);

/* Parse a decimal field; ZCFW_ERR_SYNTAX (nothing written) if not of the form above. */
int zcfw_parse_decimal(zcfw_field f, double *out);

/*
 * Write v rounded to 6 decimals, trailing zeros dropped ("12.5", "-3", "0.000001"),
 * NUL-terminated, into out[cap]; *len = characters without the NUL. ZCFW_ERR_INVAL
 * unless |v| < 1e9 (and not NaN); ZCFW_ERR_NOSPACE if cap < 18 would not hold it.
 */
int zcfw_format_decimal(double v, char *out, size_t cap, size_t *len);

/* Write integer v in decimal, NUL-terminated; as zcfw_format_decimal otherwise. */
int zcfw_format_int64(int64_t v, char *out, size_t cap, size_t *len);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_TEXT_H */
