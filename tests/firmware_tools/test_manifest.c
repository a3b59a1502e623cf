/* Manifest rows and axis config rows: round trips, exact decimals, every field's error. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>
#include "zcfw/axes_config.h"
#include "zcfw/manifest.h"
#include "zcfw/text.h"

static zcfw_field field(const char *s)
{
    zcfw_field f = {s, strlen(s)};
    return f;
}

static void decimals_format_and_parse_exactly(void **s)
{
    (void)s;
    char buf[32];
    size_t n;
    double v;
    struct { double v; const char *text; } cases[] = {
        {12.5, "12.5"}, {-3, "-3"}, {0.000001, "0.000001"}, {0, "0"}, {-0.0000004, "0"},
        {0.0000005, "0.000001"}, {999999999.999999, "999999999.999999"}, {0.1, "0.1"},
        {-1234.25, "-1234.25"}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        assert_int_equal(zcfw_format_decimal(cases[i].v, buf, sizeof buf, &n), ZCFW_OK);
        assert_string_equal(buf, cases[i].text);
        assert_int_equal(n, strlen(cases[i].text));
    }
    assert_int_equal(zcfw_format_decimal(1e9, buf, sizeof buf, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_format_decimal(0.0 / 0.0, buf, sizeof buf, &n), ZCFW_ERR_INVAL);
    assert_int_equal(zcfw_format_decimal(1, buf, 17, &n), ZCFW_ERR_NOSPACE);
    /* parsing is correctly rounded: the same double as the C literal */
    assert_int_equal(zcfw_parse_decimal(field("0.1"), &v), ZCFW_OK);
    assert_true(v == 0.1);
    assert_int_equal(zcfw_parse_decimal(field("-1234.25"), &v), ZCFW_OK);
    assert_true(v == -1234.25);
    assert_int_equal(zcfw_parse_decimal(field("999999999.999999"), &v), ZCFW_OK);
    assert_true(v == 999999999.999999);
    const char *bad[] = {"", "-", "1.", ".5", "1e3", "+1", " 1", "1 ", "0x10", "1.2.3",
                         "1234567890123456", "--1", "nan"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(zcfw_parse_decimal(field(bad[i]), &v), ZCFW_ERR_SYNTAX);
    int64_t k;
    assert_int_equal(zcfw_parse_int64(field("-40215"), &k), ZCFW_OK);
    assert_int_equal(k, -40215);
    assert_int_equal(zcfw_parse_int64(field("1234567890123456789"), &k), ZCFW_ERR_SYNTAX);
    assert_int_equal(zcfw_parse_int64(field("12.0"), &k), ZCFW_ERR_SYNTAX);
}

static void manifest_row_round_trips(void **s)
{
    (void)s;
    zcfw_manifest_row row = {"captures/capture_0007.pgm", {1234, 567.5, 0}, {1, 1, 0}, 32,
                             1765597513, 123456};
    zcfw_manifest_row back;
    zcfw_manifest_error err;
    char line[ZCFW_MANIFEST_LINE_MAX];
    size_t n;
    assert_int_equal(zcfw_manifest_format(&row, line, sizeof line, &n, &err), ZCFW_OK);
    assert_string_equal(line, "captures/capture_0007.pgm,1234,567.5,,32,1765597513.123456\n");
    assert_int_equal(zcfw_manifest_parse(line, n - 1, &back, &err), ZCFW_OK);
    assert_string_equal(back.file, row.file);
    assert_true(back.pos[0] == 1234 && back.pos[1] == 567.5);
    assert_true(back.has_pos[0] && back.has_pos[1] && !back.has_pos[2]);
    assert_int_equal(back.frames, 32);
    assert_int_equal(back.t_sec, 1765597513);
    assert_int_equal(back.t_usec, 123456);
    /* CRLF and short fractions are read */
    const char *crlf = "a.pgm,0.25,-1,3,1,17.5\r";
    assert_int_equal(zcfw_manifest_parse(crlf, strlen(crlf), &back, &err), ZCFW_OK);
    assert_int_equal(back.t_usec, 500000);
    assert_true(back.pos[2] == 3 && back.has_pos[2]);
    assert_true(zcfw_manifest_is_header(ZCFW_MANIFEST_HEADER "\r",
                                        strlen(ZCFW_MANIFEST_HEADER) + 1));
    assert_false(zcfw_manifest_is_header("file,zoom,focus", 15));
}

static void manifest_errors_name_the_field(void **s)
{
    (void)s;
    struct { const char *line; int field; } cases[] = {
        {"a.pgm,1,2,3,32", -1},
        {"a.pgm,1,2,3,32,5,6", -1},
        {"\"a.pgm\",1,2,3,32,5", -1},
        {",1,2,3,32,5", ZCFW_MF_FILE},
        {"/etc/passwd,1,2,3,32,5", ZCFW_MF_FILE},
        {"../x.pgm,1,2,3,32,5", ZCFW_MF_FILE},
        {"a b.pgm,1,2,3,32,5", ZCFW_MF_FILE},
        {"a.pgm,1e3,2,3,32,5", ZCFW_MF_ZOOM},
        {"a.pgm,1,x,3,32,5", ZCFW_MF_FOCUS},
        {"a.pgm,1,2,1000000000,32,5", ZCFW_MF_IRIS},
        {"a.pgm,1,2,3,0,5", ZCFW_MF_FRAMES},
        {"a.pgm,1,2,3,4097,5", ZCFW_MF_FRAMES},
        {"a.pgm,1,2,3,,5", ZCFW_MF_FRAMES},
        {"a.pgm,1,2,3,32,-5", ZCFW_MF_TIMESTAMP},
        {"a.pgm,1,2,3,32,5.1234567", ZCFW_MF_TIMESTAMP},
        {"a.pgm,1,2,3,32,5.", ZCFW_MF_TIMESTAMP},
        {"a.pgm,1,2,3,32,", ZCFW_MF_TIMESTAMP},
        {"a.pgm,1,2,3,32,1000000000000", ZCFW_MF_TIMESTAMP}, /* found by fuzzing */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        zcfw_manifest_row row;
        zcfw_manifest_error err = {99, NULL};
        row.frames = 777;
        assert_int_equal(zcfw_manifest_parse(cases[i].line, strlen(cases[i].line), &row, &err),
                         ZCFW_ERR_SYNTAX);
        assert_int_equal(err.field, cases[i].field);
        assert_non_null(err.what);
        assert_int_equal(row.frames, 777); /* untouched */
    }
    assert_string_equal(zcfw_manifest_field_name(ZCFW_MF_FOCUS), "focus");
    assert_string_equal(zcfw_manifest_field_name(-1), "line");
    /* the writer refuses what the reader would refuse */
    zcfw_manifest_row bad = {"../up.pgm", {0, 0, 0}, {0, 0, 0}, 1, 0, 0};
    zcfw_manifest_error err;
    char line[ZCFW_MANIFEST_LINE_MAX];
    size_t n;
    assert_int_equal(zcfw_manifest_format(&bad, line, sizeof line, &n, &err), ZCFW_ERR_INVAL);
    assert_int_equal(err.field, ZCFW_MF_FILE);
    strcpy(bad.file, "ok.pgm");
    bad.has_pos[1] = 1;
    bad.pos[1] = 2e9;
    assert_int_equal(zcfw_manifest_format(&bad, line, sizeof line, &n, &err), ZCFW_ERR_INVAL);
    assert_int_equal(err.field, ZCFW_MF_FOCUS);
}

static void axis_config_rows_parse_and_round_trip(void **s)
{
    (void)s;
    zcfw_axis ax;
    int axis = -1;
    const char *what = NULL;
    char line[96];
    size_t n;
    assert_int_equal(zcfw_axes_parse_line(ZCFW_AXES_HEADER, strlen(ZCFW_AXES_HEADER), &axis,
                                          &ax, &what), 0);
    assert_int_equal(zcfw_axes_parse_line("", 0, &axis, &ax, &what), 0);
    const char *row = "focus,-120,40215,2.5";
    assert_int_equal(zcfw_axes_parse_line(row, strlen(row), &axis, &ax, &what), 1);
    assert_int_equal(axis, ZCFW_AXIS_FOCUS);
    assert_int_equal(ax.lo, -120);
    assert_int_equal(ax.hi, 40215);
    assert_true(ax.counts_per_step == 2.5);
    assert_int_equal(zcfw_axes_format_line(axis, &ax, line, sizeof line, &n), ZCFW_OK);
    assert_string_equal(line, "focus,-120,40215,2.5\n");
    const char *bad[] = {"pan,0,10,1", "zoom,10,0,1", "zoom,0,10,0", "zoom,0,10",
                         "zoom,a,10,1", "zoom,0,1.5,1", "zoom,0,10,-1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        what = NULL;
        assert_int_equal(zcfw_axes_parse_line(bad[i], strlen(bad[i]), &axis, &ax, &what),
                         ZCFW_ERR_SYNTAX);
        assert_non_null(what);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(decimals_format_and_parse_exactly),
        cmocka_unit_test(manifest_row_round_trips),
        cmocka_unit_test(manifest_errors_name_the_field),
        cmocka_unit_test(axis_config_rows_parse_and_round_trip),
    };
    return cmocka_run_group_tests_name("firmware_tools/manifest", tests, NULL, NULL);
}
