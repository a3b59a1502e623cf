/* Files the tools write and read: manifest appends, axis config load/save, 16-bit PGM. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "zcfw/files.h"

typedef struct tmpdir { char path[64]; } tmpdir;

static int dir_setup(void **state)
{
    tmpdir *d = malloc(sizeof *d);
    snprintf(d->path, sizeof d->path, "/tmp/zcfw-files-XXXXXX");
    if (mkdtemp(d->path) == NULL)
        return -1;
    *state = d;
    return 0;
}

static int dir_teardown(void **state)
{
    tmpdir *d = *state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", d->path);
    if (system(cmd) != 0)
        return -1;
    free(d);
    return 0;
}

static size_t read_file(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    assert_non_null(f);
    n = fread(buf, 1, cap - 1, f);
    buf[n] = '\0';
    fclose(f);
    return n;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void manifest_gets_a_header_once_then_rows(void **state)
{
    tmpdir *d = *state;
    char path[128], text[1024], err[512];
    zcfw_manifest_row row = {"capture_0001.pgm", {100, 2.5, 0}, {1, 1, 0}, 32, 1765597513, 42};
    assert_int_equal(zcfw_manifest_append(d->path, &row, err, sizeof err), ZCFW_OK);
    strcpy(row.file, "capture_0002.pgm");
    row.pos[0] = -7;
    assert_int_equal(zcfw_manifest_append(d->path, &row, err, sizeof err), ZCFW_OK);
    snprintf(path, sizeof path, "%s/captures.csv", d->path);
    read_file(path, text, sizeof text);
    assert_string_equal(text, "file,zoom,focus,iris,frames,timestamp\n"
                              "capture_0001.pgm,100,2.5,,32,1765597513.000042\n"
                              "capture_0002.pgm,-7,2.5,,32,1765597513.000042\n");
    /* a foreign file is not appended to */
    write_file(path, "image,point,X,Y,Z,x,y\n");
    assert_int_equal(zcfw_manifest_append(d->path, &row, err, sizeof err), ZCFW_ERR_SYNTAX);
    assert_non_null(strstr(err, path));
    assert_non_null(strstr(err, "not the manifest header"));
    read_file(path, text, sizeof text);
    assert_string_equal(text, "image,point,X,Y,Z,x,y\n");
    /* a row the reader would refuse is refused before writing */
    unlink(path);
    strcpy(row.file, "../escape.pgm");
    assert_int_equal(zcfw_manifest_append(d->path, &row, err, sizeof err), ZCFW_ERR_INVAL);
    assert_non_null(strstr(err, "field file"));
    assert_int_not_equal(access(path, F_OK), 0);
    /* a directory that does not exist */
    assert_int_equal(zcfw_manifest_append("/nonexistent/dir", &row, err, sizeof err), ZCFW_ERR_INVAL);
    strcpy(row.file, "ok.pgm");
    assert_int_equal(zcfw_manifest_append("/nonexistent/dir", &row, err, sizeof err), ZCFW_ERR_IO);
    assert_non_null(strstr(err, "/nonexistent/dir/captures.csv"));
}

static void axes_config_round_trips_and_names_bad_lines(void **state)
{
    tmpdir *d = *state;
    char path[128], text[512], err[512];
    zcfw_axis ax[ZCFW_AXIS_COUNT], back[ZCFW_AXIS_COUNT];
    uint8_t has[ZCFW_AXIS_COUNT] = {1, 0, 1}, hb[ZCFW_AXIS_COUNT] = {0, 0, 0};
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        zcfw_axis_init(&ax[a]);
        zcfw_axis_init(&back[a]);
    }
    zcfw_axis_set(&ax[0], -120, 40215, 4);
    zcfw_axis_set(&ax[2], 0, 255, 1);
    snprintf(path, sizeof path, "%s/axes.csv", d->path);
    assert_int_equal(zcfw_axes_save(path, ax, has, err, sizeof err), ZCFW_OK);
    read_file(path, text, sizeof text);
    assert_string_equal(text, "axis,lo,hi,counts_per_step\nzoom,-120,40215,4\niris,0,255,1\n");
    assert_int_equal(zcfw_axes_load(path, back, hb, err, sizeof err), ZCFW_OK);
    assert_true(hb[0] && !hb[1] && hb[2]);
    assert_int_equal(back[0].lo, -120);
    assert_int_equal(back[0].hi, 40215);
    assert_true(back[0].counts_per_step == 4);
    write_file(path, "axis,lo,hi,counts_per_step\nzoom,0,100,1\nfocus,50,10,1\n");
    assert_int_equal(zcfw_axes_load(path, back, hb, err, sizeof err), ZCFW_ERR_SYNTAX);
    char expect[160];
    snprintf(expect, sizeof expect, "%s:3: need lo < hi", path);
    assert_non_null(strstr(err, expect));
    /* One row per axis: a second zoom row is refused, never silently the one that wins. */
    write_file(path, "axis,lo,hi,counts_per_step\nzoom,0,100,1\nfocus,0,10,1\nzoom,0,200,2\n");
    assert_int_equal(zcfw_axes_load(path, back, hb, err, sizeof err), ZCFW_ERR_SYNTAX);
    snprintf(expect, sizeof expect, "%s:4: a second zoom row", path);
    assert_non_null(strstr(err, expect));
    assert_int_equal(zcfw_axes_load("/nonexistent/axes.csv", back, hb, err, sizeof err), ZCFW_ERR_IO);
    assert_non_null(strstr(err, "/nonexistent/axes.csv"));
}

static void pgm16_is_big_endian_top_row_first(void **state)
{
    tmpdir *d = *state;
    char path[128], buf[64];
    const uint16_t px[6] = {0, 1, 256, 65280, 65535, 4660};
    snprintf(path, sizeof path, "%s/a.pgm", d->path);
    char err[256];
    assert_int_equal(zcfw_write_pgm16(path, 3, 2, px, err, sizeof err), ZCFW_OK);
    size_t n = read_file(path, buf, sizeof buf);
    const char head[] = "P5\n3 2\n65535\n";
    assert_int_equal(n, strlen(head) + 12);
    assert_memory_equal(buf, head, strlen(head));
    const unsigned char body[12] = {0, 0, 0, 1, 1, 0, 0xFF, 0, 0xFF, 0xFF, 0x12, 0x34};
    assert_memory_equal(buf + strlen(head), body, 12);
    assert_int_equal(zcfw_write_pgm16("/nonexistent/a.pgm", 3, 2, px, err, sizeof err), ZCFW_ERR_IO);
    assert_non_null(strstr(err, "/nonexistent/a.pgm"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(manifest_gets_a_header_once_then_rows, dir_setup, dir_teardown),
        cmocka_unit_test_setup_teardown(axes_config_round_trips_and_names_bad_lines, dir_setup, dir_teardown),
        cmocka_unit_test_setup_teardown(pgm16_is_big_endian_top_row_first, dir_setup, dir_teardown),
    };
    return cmocka_run_group_tests_name("firmware_tools/files", tests, NULL, NULL);
}
