/* CSV field splitting and exact decimal text for the firmware tools' files; see zcfw/text.h. */
#include "zcfw/text.h"

int zcfw_csv_split(const char *line, size_t len, zcfw_field *fields, size_t max, size_t *n)
{
    size_t i, start = 0, count = 0;
    if (line == 0 || fields == 0 || n == 0 || max == 0)
        return ZCFW_ERR_INVAL;
    if (len > 0 && line[len - 1] == '\r')
        len--;
    for (i = 0; i <= len; i++) {
        if (i < len && line[i] == '"')
            return ZCFW_ERR_SYNTAX;
        if (i == len || line[i] == ',') {
            if (count == max)
                return ZCFW_ERR_NOSPACE;
            fields[count].s = line + start;
            fields[count].len = i - start;
            count++;
            start = i + 1;
        }
    }
    *n = count;
    return ZCFW_OK;
}

int zcfw_field_is(zcfw_field f, const char *word)
{
    size_t i;
    for (i = 0; i < f.len; i++)
        if (word[i] == '\0' || word[i] != f.s[i])
            return 0;
    return word[f.len] == '\0';
}

/* Digits f.s[from..to) into *mant (at most max_digits of them), 1 on success. */
static int digits_value(const char *s, size_t from, size_t to, unsigned max_digits,
                        uint64_t *mant, unsigned *ndigits)
{
    size_t i;
    for (i = from; i < to; i++) {
        if (s[i] < '0' || s[i] > '9' || *ndigits >= max_digits)
            return 0;
        *mant = *mant * 10u + (uint64_t)(s[i] - '0');
        (*ndigits)++;
    }
    return 1;
}

int zcfw_parse_int64(zcfw_field f, int64_t *out)
{
    size_t start = 0;
    uint64_t mant = 0;
    unsigned nd = 0;
    if (out == 0 || f.s == 0)
        return ZCFW_ERR_INVAL;
    if (f.len > 0 && f.s[0] == '-')
        start = 1;
    if (f.len == start || !digits_value(f.s, start, f.len, 18, &mant, &nd))
        return ZCFW_ERR_SYNTAX;
    *out = start ? -(int64_t)mant : (int64_t)mant;
    return ZCFW_OK;
}

int zcfw_parse_decimal(zcfw_field f, double *out)
{
    static const double pow10[16] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7,
                                     1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
    size_t start = 0, dot = f.len, i;
    uint64_t mant = 0;
    unsigned nd = 0, before;
    double v;
    if (out == 0 || f.s == 0)
        return ZCFW_ERR_INVAL;
    if (f.len > 0 && f.s[0] == '-')
        start = 1;
    for (i = start; i < f.len; i++)
        if (f.s[i] == '.') {
            dot = i;
            break;
        }
    /* Digits required on both sides of a dot: "1.", ".5" and "-" are rejected. */
    if (dot == start || (dot < f.len && dot + 1 == f.len))
        return ZCFW_ERR_SYNTAX;
    if (!digits_value(f.s, start, dot, 15, &mant, &nd))
        return ZCFW_ERR_SYNTAX;
    before = nd;
    if (dot < f.len && !digits_value(f.s, dot + 1, f.len, 15, &mant, &nd))
        return ZCFW_ERR_SYNTAX;
    /* mant < 1e15 < 2^53 is exact, and so is 10^k: one correctly rounded division. */
    v = (double)mant / pow10[nd - before];
    *out = start ? -v : v;
    return ZCFW_OK;
}

/* Decimal digits of u into out (reversed build), NUL-terminated; returns the length. */
static size_t put_uint(uint64_t u, char *out)
{
    char tmp[20];
    size_t n = 0, i;
    do {
        tmp[n++] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u != 0);
    for (i = 0; i < n; i++)
        out[i] = tmp[n - 1 - i];
    out[n] = '\0';
    return n;
}

int zcfw_format_int64(int64_t v, char *out, size_t cap, size_t *len)
{
    size_t n = 0;
    uint64_t u;
    if (out == 0 || len == 0)
        return ZCFW_ERR_INVAL;
    if (cap < 21)
        return ZCFW_ERR_NOSPACE;
    if (v < 0) {
        out[n++] = '-';
        u = (uint64_t)0 - (uint64_t)v;
    } else {
        u = (uint64_t)v;
    }
    n += put_uint(u, out + n);
    *len = n;
    return ZCFW_OK;
}

int zcfw_format_decimal(double v, char *out, size_t cap, size_t *len)
{
    size_t n = 0;
    uint64_t micro, ip, fp;
    int neg;
    unsigned k;
    if (out == 0 || len == 0 || !(v > -1e9 && v < 1e9))
        return ZCFW_ERR_INVAL;
    if (cap < 18)
        return ZCFW_ERR_NOSPACE;
    neg = v < 0;
    /* |v| * 1e6 < 1e15: rounding to an integer of micro-units is exact arithmetic. */
    micro = (uint64_t)((neg ? -v : v) * 1e6 + 0.5);
    ip = micro / 1000000u;
    fp = micro % 1000000u;
    if (neg && micro != 0)
        out[n++] = '-';
    n += put_uint(ip, out + n);
    if (fp != 0) {
        out[n++] = '.';
        for (k = 100000u; fp != 0; k /= 10u) {
            out[n++] = (char)('0' + (int)(fp / k));
            fp %= k;
        }
        out[n] = '\0';
    }
    *len = n;
    return ZCFW_OK;
}
