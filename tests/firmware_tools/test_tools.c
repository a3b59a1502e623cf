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
#include "zcfw/serial.h"
#include "visca_sim.h"
#include "visca_net_sim.h"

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

/* Run bin_dir/tool with args (NULL-terminated), at most 15 s; stop_after_ms > 0: send
 * it SIGTERM (a user's Ctrl-C) after that long. */
static void run_tool_for(run_result *r, const char *tool, const char *const *args,
                         int stop_after_ms);

static void run_tool(run_result *r, const char *tool, const char *const *args)
{
    run_tool_for(r, tool, args, 0);
}

static void run_tool_for(run_result *r, const char *tool, const char *const *args,
                         int stop_after_ms)
{
    pid_t killer = -1;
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
    if (stop_after_ms > 0) {
        killer = fork();
        assert_true(killer >= 0);
        if (killer == 0) {
            sleep_ms(stop_after_ms);
            kill(pid, SIGTERM);
            _exit(0);
        }
    }
    /* outputs are small: read stdout to EOF, then stderr */
    slurp(out[0], r->out, sizeof r->out, &no);
    slurp(err[0], r->err, sizeof r->err, &ne);
    close(out[0]);
    close(err[0]);
    waitpid(pid, &status, 0);
    r->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (killer > 0) {
        kill(killer, SIGKILL);
        waitpid(killer, NULL, 0);
    }
}

static int count_of(const char *hay, const char *needle)
{
    int n = 0;
    for (const char *q = hay; (q = strstr(q, needle)) != NULL; q++)
        n++;
    return n;
}

/* Every line of zc-lens output: returns the lines, fails on any with other positions
 * than the simulated camera's 0x1A2B = 6699, 0xC0DE = 49374. */
static int right_lines(const char *out)
{
    int lines = 0;
    for (const char *l = out; *l; ) {
        const char *nl = strchr(l, '\n');
        size_t len = nl ? (size_t)(nl - l) : strlen(l);
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)len, l);
        if (strstr(line, "\"zoom\":6699,\"focus\":49374,") == NULL) {
            print_error("wrong line: %s\n", line);
            fail();
        }
        lines++;
        l += len + (nl != NULL);
    }
    return lines;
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

/* The slow camera through the tool: replies late, never a wrong line, the late
 * replies reported once then counted, the errors not repeated line after line. */
static void lens_tool_never_prints_a_late_reply_as_a_position(void **state)
{
    sim *s = *state;
    run_result r;
    const char *a[] = {"--port", s->link, "--timeout", "40", "--no-block", "--rate", "20", NULL};
    pthread_mutex_lock(&s->lock);
    s->late_every = 1;
    s->late_ms = 55;
    pthread_mutex_unlock(&s->lock);
    run_tool_for(&r, "zc-lens", a, 900);
    if (getenv("SHOW")) print_message("%s", r.err);
    assert_int_equal(r.exit_code, 0);
    right_lines(r.out);
    assert_int_equal(count_of(r.err, "later than the 40 ms timeout"), 1);
    assert_true(count_of(r.err, "no reply from camera 1") <= 2); /* collapsed, then counted */
    assert_non_null(strstr(r.err, "late replies dropped"));
    assert_null(strstr(r.err, "AddressSanitizer"));
    /* intermittently late: readings go on, all right */
    pthread_mutex_lock(&s->lock);
    s->late_every = 4;
    s->late_ms = 70;
    pthread_mutex_unlock(&s->lock);
    run_tool_for(&r, "zc-lens", a, 1200);
    if (getenv("SHOW")) print_message("%s", r.err);
    assert_int_equal(r.exit_code, 0);
    assert_true(right_lines(r.out) >= 3);
    assert_int_equal(count_of(r.err, "later than the 40 ms timeout"), 1);
    assert_non_null(strstr(r.err, "late replies dropped")); /* the closing count */
}

/* "Done when": a camera without the block inquiry is read at the requested rate, no
 * options needed. */
static void lens_tool_reads_a_camera_without_the_block_inquiry_at_the_rate(void **state)
{
    sim *s = *state;
    run_result r;
    const char *a[] = {"--port", s->link, "--rate", "20", "--count", "10", NULL};
    pthread_mutex_lock(&s->lock);
    s->no_block = 1;
    pthread_mutex_unlock(&s->lock);
    int64_t t0 = zcfw_monotonic_ms();
    run_tool(&r, "zc-lens", a);
    int64_t dt = zcfw_monotonic_ms() - t0;
    assert_int_equal(r.exit_code, 0);
    assert_int_equal(right_lines(r.out), 10);
    assert_int_equal(count_of(r.err, "refused the lens block inquiry (syntax error)"), 1);
    /* 10 samples at 20 Hz: 9 periods of 50 ms; the bound allows a loaded machine */
    assert_true(dt >= 440 && dt < 2500);
}

/* "Done when": VISCA over IP, every 4th datagram lost and one stale reply, read
 * correctly and continuously, by zc-lens and zc-monitor. */
static void lens_and_monitor_read_a_lossy_visca_over_ip_camera(void **state)
{
    (void)state;
    netsim *s = netsim_start(0);
    run_result r;
    char table[] = "/tmp/zcfw-table-XXXXXX";
    NETSIM_SET(s, drop_every, 4);
    NETSIM_SET(s, stale_once, 1);
    const char *a[] = {"--port", s->spec, "--timeout", "90", "--rate", "50", "--count", "20", NULL};
    run_tool(&r, "zc-lens", a);
    if (r.exit_code != 0)
        print_error("%s", r.err);
    assert_int_equal(r.exit_code, 0);
    assert_int_equal(right_lines(r.out), 20);
    assert_null(strstr(r.err, "no reply")); /* not one reading lost */
    int fd = mkstemp(table);
    assert_true(fd >= 0);
    close(fd);
    write_table(table, 10000);
    const char *b[] = {"--table", table, "--port", s->spec, "--timeout", "90", "--count", "5",
                       "--rate", "50", NULL};
    run_tool(&r, "zc-monitor", b);
    assert_int_equal(r.exit_code, 0);
    assert_true(fabs(json_number(r.out, "fx") - 1669.9) < 1e-6);
    assert_int_equal(count_of(r.out, "\"fx\":"), 5);
    unlink(table);
    /* zc-capture takes the same spelling (it fails on the missing video device, exit 1) */
    char lens[96];
    snprintf(lens, sizeof lens, "visca:%s", s->spec);
    const char *c[] = {"--device", "/dev/video-nonexistent", "--out", "/tmp/zcfw-never",
                       "--lens", lens, "--timeout", "90", NULL};
    expect_error("zc-capture", c, 1, "/dev/video-nonexistent", NULL);
    const char *d[] = {"--port", "udp:127.0.0.1:70000", NULL};
    expect_error("zc-lens", d, 2, "not a number 1..65535", NULL);
    const char *e[] = {"--device", "/dev/video0", "--out", "/tmp/x", "--lens", "serial:/dev/tty0", NULL};
    expect_error("zc-capture", e, 2, "udp:HOST[:PORT] or tcp:HOST:PORT", NULL);
    netsim_stop(s);
}

static void every_tool_has_help_and_version_and_one_vocabulary(void **state)
{
    (void)state;
    static const char *const tools[] = {"zc-encoder", "zc-lens", "zc-capture", "zc-monitor"};
    run_result r;
    for (int i = 0; i < 4; i++) {
        const char *h[] = {"--help", NULL}, *v[] = {"--version", NULL};
        run_tool(&r, tools[i], h);
        assert_int_equal(r.exit_code, 0);
        assert_non_null(strstr(r.out, "usage: "));
        assert_non_null(strstr(r.out, "(default"));
        if (i != 1) /* zc-lens reads no encoders */
            assert_non_null(strstr(r.out, "--chip CHIP"));
        if (i > 0) { /* every lens tool: the same source spelling and timeout */
            assert_non_null(strstr(r.out, "udp:HOST[:PORT]"));
            assert_non_null(strstr(r.out, "tcp:HOST:PORT"));
            assert_non_null(strstr(r.out, "--timeout MS"));
            assert_non_null(strstr(r.out, "milliseconds (default 200)"));
        }
        run_tool(&r, tools[i], v);
        assert_int_equal(r.exit_code, 0);
        assert_non_null(strstr(r.out, tools[i]));
        assert_non_null(strstr(r.out, ZOOMCAL_VERSION_STRING));
    }
    /* the old spellings still work, with a note */
    const char *a[] = {"--device", "/dev/video-nonexistent", "--out", "/tmp/zcfw-never",
                       "--size", "320x240", "--timeout-ms", "500", "--encoders", "gpiochip0",
                       "--zoom", "1,2", NULL};
    run_tool(&r, "zc-capture", a);
    assert_int_equal(r.exit_code, 1); /* the device, not the options */
    assert_non_null(strstr(r.err, "--size is deprecated, use --image-size"));
    assert_non_null(strstr(r.err, "--timeout-ms is deprecated, use --frame-timeout"));
    assert_non_null(strstr(r.err, "--encoders is deprecated, use --chip"));
    const char *b[] = {"--port", "/dev/null", "--timeout", "0", NULL};
    expect_error("zc-lens", b, 2, "--timeout 0", "milliseconds");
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
        cmocka_unit_test_setup_teardown(lens_tool_never_prints_a_late_reply_as_a_position, sim_setup, sim_teardown),
        cmocka_unit_test_setup_teardown(lens_tool_reads_a_camera_without_the_block_inquiry_at_the_rate, sim_setup, sim_teardown),
        cmocka_unit_test(lens_and_monitor_read_a_lossy_visca_over_ip_camera),
        cmocka_unit_test(every_tool_has_help_and_version_and_one_vocabulary),
    };
    return cmocka_run_group_tests_name("firmware_tools/tools", tests, NULL, NULL);
}
