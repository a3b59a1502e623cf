/* The built zc-* tools, run as programs: clear errors and exit codes on missing devices,
 * usage errors, and zc-lens / zc-monitor end to end against a simulated VISCA camera. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <libgen.h>
#include <math.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include "zoomcal/zoomcal.h"
#include "visca_sim.h"

static char bin_dir[4096];

typedef struct run_result {
    int exit_code;     /* -1 if killed */
    char out[8192];
    char err[8192];
} run_result;

/* Drain fd into buf (NUL-terminated), keeping what fits. */
static void slurp(int fd, char *buf, size_t cap, size_t *len)
{
    char tmp[1024];
    ssize_t n;
    while ((n = read(fd, tmp, sizeof tmp)) > 0) {
        size_t k = (size_t)n < cap - 1 - *len ? (size_t)n : cap - 1 - *len;
        memcpy(buf + *len, tmp, k);
        *len += k;
    }
    buf[*len] = '\0';
}

/* Run bin_dir/tool with args (NULL-terminated), at most 15 s. */
static void run_tool(run_result *r, const char *tool, const char *const *args)
{
    char path[4200];
    const char *argv[32];
    int out[2], err[2], status = 0;
    size_t no = 0, ne = 0, n = 0;
    pid_t pid;
    snprintf(path, sizeof path, "%s/%s", bin_dir, tool);
    argv[n++] = path;
    while (args[n - 1] != NULL && n < 31) {
        argv[n] = args[n - 1];
        n++;
    }
    argv[n] = NULL;
    assert_int_equal(pipe(out), 0);
    assert_int_equal(pipe(err), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        dup2(out[1], 1);
        dup2(err[1], 2);
        close(out[0]);
        close(err[0]);
        alarm(15); /* a hang is a failure, not a stuck test run */
        execv(path, (char *const *)argv);
        _exit(127);
    }
    close(out[1]);
    close(err[1]);
    /* outputs are small: read stdout to EOF, then stderr */
    slurp(out[0], r->out, sizeof r->out, &no);
    slurp(err[0], r->err, sizeof r->err, &ne);
    close(out[0]);
    close(err[0]);
    waitpid(pid, &status, 0);
    r->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void expect_error(const char *tool, const char *const *args, int code,
                         const char *needle1, const char *needle2)
{
    run_result r;
    run_tool(&r, tool, args);
    if (r.exit_code != code || strstr(r.err, needle1) == NULL ||
        (needle2 != NULL && strstr(r.err, needle2) == NULL))
        print_error("%s: exit %d, stderr: %s\n", tool, r.exit_code, r.err);
    assert_int_equal(r.exit_code, code);
    assert_non_null(strstr(r.err, needle1));
    if (needle2 != NULL)
        assert_non_null(strstr(r.err, needle2));
    assert_null(strstr(r.err, "AddressSanitizer"));
}

static void encoder_reports_a_missing_chip(void **s)
{
    (void)s;
    const char *a[] = {"--chip", "gpiochip-nonexistent", "--zoom", "17,18", "--focus", "22,23",
                       NULL};
    expect_error("zc-encoder", a, 1, "gpiochip-nonexistent", "no such chip");
    const char *b[] = {"--chip", "gpiochip0", "--zoom", "17,17", NULL};
    expect_error("zc-encoder", b, 2, "line 17 is given twice", NULL); /* a usage error */
}

static void lens_reports_a_missing_or_wrong_port(void **s)
{
    (void)s;
    const char *a[] = {"--port", "/dev/ttyUSB-nonexistent", "--count", "1", NULL};
    expect_error("zc-lens", a, 1, "/dev/ttyUSB-nonexistent", "cannot open serial port");
    const char *b[] = {"--port", "/dev/null", NULL};
    expect_error("zc-lens", b, 1, "/dev/null", "not a serial port");
}

static void capture_reports_a_missing_or_non_video_device(void **s)
{
    (void)s;
    char dir[] = "/tmp/zcfw-cap-XXXXXX", out[64];
    struct stat st;
    assert_non_null(mkdtemp(dir));
    snprintf(out, sizeof out, "%s/run", dir);
    const char *a[] = {"--device", "/dev/video-nonexistent", "--frames", "32", "--out", out, NULL};
    expect_error("zc-capture", a, 1, "/dev/video-nonexistent", "cannot open video device");
    const char *b[] = {"--device", "/dev/null", "--out", out, NULL};
    expect_error("zc-capture", b, 1, "/dev/null", "not a V4L2 device");
    assert_int_not_equal(stat(out, &st), 0); /* nothing created on failure */
    rmdir(dir);
}

static void monitor_reports_missing_table_and_device(void **s)
{
    (void)s;
    const char *a[] = {"--table", "/nonexistent/lens.zct", "--port", "/dev/ttyUSB0", NULL};
    expect_error("zc-monitor", a, 1, "/nonexistent/lens.zct", "cannot open table");
    /* a file that is not a table */
    const char *b[] = {"--table", "/dev/null", "--port", "/dev/ttyUSB0", NULL};
    expect_error("zc-monitor", b, 1, "/dev/null", "not a valid zoom/focus table");
}

/* Write a table: zoom axis [0, zoom_hi], focus [0, 65535]; fx = 1000 + 0.1 zoom (exactly
 * representable by the Hermite patch with its derivative stored), x0 = 320, y0 = 240. */
static void write_table(const char *path, double zoom_hi)
{
    double zoom[2] = {0, zoom_hi}, focus[2] = {0, 65535};
    double fx[16], x0[16], y0[16];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double *f = fx + 4 * (2 * i + j), *a = x0 + 4 * (2 * i + j), *b = y0 + 4 * (2 * i + j);
            f[0] = 1000 + 0.1 * zoom[i];
            f[1] = 0.1;
            f[2] = f[3] = 0;
            a[0] = 320;
            b[0] = 240;
            a[1] = a[2] = a[3] = b[1] = b[2] = b[3] = 0;
        }
    zc_table_channel_spec ch[3] = {{"fx", ZC_TABLE_SPACE_VALUE, fx, NULL},
                                   {"x0", ZC_TABLE_SPACE_VALUE, x0, NULL},
                                   {"y0", ZC_TABLE_SPACE_VALUE, y0, NULL}};
    zc_table_spec spec = {2, 2, zoom, focus, 3, ch, 640, 480, 200, "test table"};
    static double buf[1024]; /* 8-byte aligned */
    size_t size;
    assert_int_equal(zc_table_encode(&spec, buf, sizeof buf, &size), ZC_OK);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(buf, 1, size, f), size);
    fclose(f);
}

static void usage_errors_exit_2(void **s)
{
    (void)s;
    const char *a[] = {"--chip", "gpiochip0", "--bogus", "1", NULL};
    expect_error("zc-encoder", a, 2, "unknown option --bogus", "usage:");
    const char *b[] = {"--zoom", "17,18", NULL};
    expect_error("zc-encoder", b, 2, "--chip CHIP is required", NULL);
    const char *c[] = {"--port", "/dev/ttyUSB0", "--address", "9", NULL};
    expect_error("zc-lens", c, 2, "--address 9", NULL);
    const char *d[] = {"--device", "/dev/video0", NULL};
    expect_error("zc-capture", d, 2, "--out DIR is required", NULL);
    char table[] = "/tmp/zcfw-table-XXXXXX";
    int fd = mkstemp(table);
    assert_true(fd >= 0);
    close(fd);
    write_table(table, 10000);
    const char *e[] = {"--table", table, "--port", "/dev/ttyUSB0", "--chip", "gpiochip0",
                       "--zoom", "1,2", NULL};
    expect_error("zc-monitor", e, 2, "not both", NULL);
    unlink(table);
    run_result r;
    const char *h[] = {"--help", NULL};
    run_tool(&r, "zc-capture", h);
    assert_int_equal(r.exit_code, 0);
    assert_non_null(strstr(r.out, "usage: zc-capture"));
}

static void lens_prints_positions_from_the_simulated_camera(void **state)
{
    sim *s = *state;
    run_result r;
    const char *a[] = {"--port", s->link, "--count", "3", "--rate", "50", "--lens-iris", NULL};
    run_tool(&r, "zc-lens", a);
    assert_int_equal(r.exit_code, 0);
    /* three lines, each with the camera's positions: 0x1A2B = 6699, 0xC0DE = 49374 */
    int lines = 0;
    for (char *p = r.out; (p = strstr(p, "\"zoom\":6699,\"focus\":49374,\"iris\":17,")) != NULL; p++)
        lines++;
    assert_int_equal(lines, 3);
    assert_non_null(strstr(r.out, "\"zoom_raw\":6699"));
}

static double json_number(const char *line, const char *key)
{
    char pat[32];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *p = strstr(line, pat);
    assert_non_null(p);
    return strtod(p + strlen(pat), NULL);
}

static void monitor_looks_up_intrinsics_for_the_camera_position(void **state)
{
    sim *s = *state;
    char table[128];
    run_result r;
    snprintf(table, sizeof table, "%s/lens.zct", s->dir);
    write_table(table, 10000);
    const char *a[] = {"--table", table, "--port", s->link, "--count", "2", "--rate", "50", NULL};
    run_tool(&r, "zc-monitor", a);
    assert_int_equal(r.exit_code, 0);
    assert_non_null(strstr(r.out, "\"clamped\":false"));
    /* fx = 1000 + 0.1 * 6699 = 1669.9; the patch is exact for a linear channel, the JSON
     * carries 10 significant digits */
    assert_true(fabs(json_number(r.out, "fx") - 1669.9) < 1e-6);
    assert_true(fabs(json_number(r.out, "fy") - 1669.9) < 1e-6); /* fy defaults to fx */
    assert_true(json_number(r.out, "x0") == 320 && json_number(r.out, "y0") == 240);
    assert_true(json_number(r.out, "r0") == 200);
    assert_true(json_number(r.out, "zoom") == 6699 && json_number(r.out, "focus") == 49374);
    /* outside the calibrated zoom range: the edge value, flagged */
    write_table(table, 5000);
    run_tool(&r, "zc-monitor", a);
    assert_int_equal(r.exit_code, 0);
    assert_non_null(strstr(r.out, "\"clamped\":true"));
    assert_true(fabs(json_number(r.out, "fx") - 1500) < 1e-6);
    unlink(table);
}

static void monitor_needs_end_stops_for_normalized_units(void **state)
{
    sim *s = *state;
    char table[128];
    snprintf(table, sizeof table, "%s/lens.zct", s->dir);
    write_table(table, 10000);
    const char *a[] = {"--table", table, "--port", s->link, "--units", "norm", NULL};
    expect_error("zc-monitor", a, 2, "--units norm needs end stops for zoom", NULL);
    unlink(table);
}

int main(int argc, char **argv)
{
    (void)argc;
    char self[4096];
    snprintf(self, sizeof self, "%s", argv[0]);
    /* build/[san/]tests/firmware_tools/test_tools -> build/[san/]bin */
    snprintf(bin_dir, sizeof bin_dir, "%s/../../bin", dirname(self));
    signal(SIGPIPE, SIG_IGN);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(encoder_reports_a_missing_chip),
        cmocka_unit_test(lens_reports_a_missing_or_wrong_port),
        cmocka_unit_test(capture_reports_a_missing_or_non_video_device),
        cmocka_unit_test(monitor_reports_missing_table_and_device),
        cmocka_unit_test(usage_errors_exit_2),
        cmocka_unit_test_setup_teardown(lens_prints_positions_from_the_simulated_camera, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(monitor_looks_up_intrinsics_for_the_camera_position, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(monitor_needs_end_stops_for_normalized_units, sim_setup, sim_teardown),
    };
    return cmocka_run_group_tests_name("firmware_tools/tools", tests, NULL, NULL);
}
