/* Capture manifest rows: parse and format; see zcfw/manifest.h. */
#include "zcfw/manifest.h"
#include "zcfw/text.h"

const char *zcfw_manifest_field_name(int field)
{
    static const char *const names[ZCFW_MF_COUNT] = {"file", "zoom", "focus",
                                                      "iris", "frames", "timestamp"};
    return field >= 0 && field < ZCFW_MF_COUNT ? names[field] : "line";
}

int zcfw_manifest_is_header(const char *line, size_t len)
{
    zcfw_field f;
    if (line == 0)
        return 0;
    if (len > 0 && line[len - 1] == '\r')
        len--;
    f.s = line;
    f.len = len;
    return zcfw_field_is(f, ZCFW_MANIFEST_HEADER);
}

static int set_error(zcfw_manifest_error *err, int field, const char *what)
{
    if (err != 0) {
        err->field = field;
        err->what = what;
    }
    return ZCFW_ERR_SYNTAX;
}

/* NULL when the name is acceptable, else what is wrong with it. */
static const char *file_name_fault(const char *s, size_t len)
{
    size_t i, seg = 0;
    if (len == 0)
        return "empty file name";
    if (len >= ZCFW_MANIFEST_FILE_MAX)
        return "file name longer than 255 characters";
    if (s[0] == '/')
        return "file name must be relative to the capture directory";
    for (i = 0; i <= len; i++) {
        char c = i < len ? s[i] : '/';
        if (c == '/') {
            if (i - seg == 2 && s[seg] == '.' && s[seg + 1] == '.')
                return "file name must not contain a \"..\" component";
            seg = i + 1;
            continue;
        }
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '-' || c == '+'))
            return "file name has a character outside [A-Za-z0-9._+/-]";
    }
    return 0;
}

static const char *timestamp_fault(zcfw_field f, int64_t *sec, uint32_t *usec)
{
    zcfw_field whole = f, frac = {0, 0};
    int64_t s;
    uint32_t u = 0;
    size_t i;
    for (i = 0; i < f.len; i++)
        if (f.s[i] == '.') {
            whole.len = i;
            frac.s = f.s + i + 1;
            frac.len = f.len - i - 1;
            if (frac.len == 0 || frac.len > 6)
                return "timestamp needs 1 to 6 decimals after '.'";
            break;
        }
    if (whole.len == 0 || whole.s[0] == '-' || zcfw_parse_int64(whole, &s) != ZCFW_OK)
        return "timestamp is not non-negative seconds[.micro] since the epoch";
    if (s > ZCFW_MANIFEST_T_MAX)
        return "timestamp beyond 999999999999 s (year 33658)";
    for (i = 0; i < 6; i++) {
        char c = i < frac.len ? frac.s[i] : '0';
        if (c < '0' || c > '9')
            return "timestamp decimals are not digits";
        u = u * 10u + (uint32_t)(c - '0');
    }
    *sec = s;
    *usec = u;
    return 0;
}

int zcfw_manifest_parse_fields(const char *const field[], const size_t len[], size_t n,
                               zcfw_manifest_row *row, zcfw_manifest_error *err)
{
    zcfw_field f[ZCFW_MF_COUNT];
    size_t i;
    int64_t frames;
    const char *fault;
    zcfw_manifest_row r;
    if (field == 0 || len == 0 || row == 0)
        return ZCFW_ERR_INVAL;
    if (n != ZCFW_MF_COUNT)
        return set_error(err, -1, "expected 6 comma-separated fields "
                                  "(file,zoom,focus,iris,frames,timestamp)");
    for (i = 0; i < n; i++) {
        if (field[i] == 0 && len[i] != 0)
            return ZCFW_ERR_INVAL;
        f[i].s = field[i];
        f[i].len = len[i];
    }
    if ((fault = file_name_fault(f[0].s, f[0].len)) != 0)
        return set_error(err, ZCFW_MF_FILE, fault);
    for (i = 0; i < f[0].len; i++)
        r.file[i] = f[0].s[i];
    r.file[f[0].len] = '\0';
    for (i = 0; i < 3; i++) {
        zcfw_field p = f[ZCFW_MF_ZOOM + i];
        r.has_pos[i] = p.len != 0;
        r.pos[i] = 0;
        if (p.len != 0 && zcfw_parse_decimal(p, &r.pos[i]) != ZCFW_OK)
            return set_error(err, ZCFW_MF_ZOOM + (int)i,
                             "not a decimal number ([-]digits[.digits], at most 15 digits)");
        if (p.len != 0 && !(r.pos[i] > -1e9 && r.pos[i] < 1e9))
            return set_error(err, ZCFW_MF_ZOOM + (int)i, "magnitude must be below 1e9");
    }
    if (zcfw_parse_int64(f[ZCFW_MF_FRAMES], &frames) != ZCFW_OK || frames < 1 ||
        frames > 4096)
        return set_error(err, ZCFW_MF_FRAMES, "must be an integer from 1 to 4096");
    r.frames = (uint32_t)frames;
    if ((fault = timestamp_fault(f[ZCFW_MF_TIMESTAMP], &r.t_sec, &r.t_usec)) != 0)
        return set_error(err, ZCFW_MF_TIMESTAMP, fault);
    *row = r;
    return ZCFW_OK;
}

int zcfw_manifest_parse(const char *line, size_t len, zcfw_manifest_row *row,
                        zcfw_manifest_error *err)
{
    zcfw_field f[ZCFW_CSV_MAX_FIELDS];
    const char *s[ZCFW_MF_COUNT];
    size_t l[ZCFW_MF_COUNT];
    size_t n, i;
    int rc;
    if (line == 0 || row == 0)
        return ZCFW_ERR_INVAL;
    rc = zcfw_csv_split(line, len, f, ZCFW_CSV_MAX_FIELDS, &n);
    if (rc == ZCFW_ERR_SYNTAX)
        return set_error(err, -1, "quotes are not allowed");
    if (rc != ZCFW_OK || n != ZCFW_MF_COUNT)
        return set_error(err, -1, "expected 6 comma-separated fields "
                                  "(file,zoom,focus,iris,frames,timestamp)");
    for (i = 0; i < n; i++) {
        s[i] = f[i].s;
        l[i] = f[i].len;
    }
    return zcfw_manifest_parse_fields(s, l, n, row, err);
}

/* Append src (NUL-terminated) at out + *n. The caller guarantees the room. */
static void append(char *out, size_t *n, const char *src)
{
    while (*src != '\0')
        out[(*n)++] = *src++;
}

int zcfw_manifest_format(const zcfw_manifest_row *row, char *out, size_t cap, size_t *len,
                         zcfw_manifest_error *err)
{
    char num[24];
    size_t n = 0, k, i;
    const char *fault;
    if (row == 0 || out == 0 || len == 0)
        return ZCFW_ERR_INVAL;
    if (cap < ZCFW_MANIFEST_LINE_MAX)
        return ZCFW_ERR_NOSPACE;
    for (k = 0; k < ZCFW_MANIFEST_FILE_MAX && row->file[k] != '\0'; k++)
        ;
    if ((fault = file_name_fault(row->file, k)) != 0) {
        set_error(err, ZCFW_MF_FILE, fault);
        return ZCFW_ERR_INVAL;
    }
    if (row->frames < 1 || row->frames > 4096 || row->t_sec < 0 ||
        row->t_sec > ZCFW_MANIFEST_T_MAX || row->t_usec > 999999u) {
        set_error(err, row->frames < 1 || row->frames > 4096 ? ZCFW_MF_FRAMES
                                                              : ZCFW_MF_TIMESTAMP,
                  "out of range");
        return ZCFW_ERR_INVAL;
    }
    for (i = 0; i < k; i++)
        out[n++] = row->file[i];
    for (i = 0; i < 3; i++) {
        out[n++] = ',';
        if (!row->has_pos[i])
            continue;
        if (zcfw_format_decimal(row->pos[i], num, sizeof num, &k) != ZCFW_OK) {
            set_error(err, ZCFW_MF_ZOOM + (int)i, "not finite or magnitude not below 1e9");
            return ZCFW_ERR_INVAL;
        }
        append(out, &n, num);
    }
    out[n++] = ',';
    zcfw_format_int64(row->frames, num, sizeof num, &k);
    append(out, &n, num);
    out[n++] = ',';
    zcfw_format_int64(row->t_sec, num, sizeof num, &k);
    append(out, &n, num);
    out[n++] = '.';
    for (k = 100000u; k != 0; k /= 10u)
        out[n++] = (char)('0' + (int)(row->t_usec / k % 10u));
    out[n++] = '\n';
    out[n] = '\0';
    *len = n;
    return ZCFW_OK;
}
