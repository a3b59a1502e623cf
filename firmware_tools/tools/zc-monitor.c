/*
 * zc-monitor: the current intrinsics of a zoom lens, from its motor positions and a
 * zoom/focus table, as JSON lines at a chosen rate.
 *
 *   zc-monitor --table lens.zct (--chip CHIP --zoom A,B --focus A,B | --port SOURCE)
 *              [--timeout 200] [--rate 10] [--count N] [--axes FILE] [--units counts|steps|norm]
 *
 * SOURCE as in zc-lens: a tty path, udp:HOST[:PORT] or tcp:HOST:PORT, with the same
 * reply matching (no late reply is ever taken for another inquiry).
 *
 * Positions must be in the units the table was built in (--units with --axes as at
 * capture time). Each line carries "clamped":true when a motor is outside its end stops
 * or the setting outside the calibrated range (the values are then the edge's, never an
 * extrapolation). See zcfw/monitor.h for the line. Exit 1 for a missing or invalid
 * table or device, 2 for usage errors.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include "zcfw/cli.h"
#include "zcfw/monitor.h"

static const char usage_head[] =
    "usage: zc-monitor --table FILE.zct (--chip CHIP --zoom A,B [--focus A,B] | --port SOURCE\n"
    "                  [--address A] [--baud B] [--timeout MS]) [--rate HZ] [--count N]\n"
    "                  [--axes FILE] [--units counts|steps|norm]\n"
    "\n"
    "The current intrinsics of a zoom lens from its motor positions and a zoom/focus table,\n"
    "one JSON line per sample (\"clamped\":true outside the end stops or the table).\n"
    "\n"
    "  --table FILE.zct     the table (zoomcal table build), positions in its units\n"
    "  --chip CHIP          GPIO chip of the quadrature encoders (gpiochip0, /dev/gpiochip0)\n"
    "  --zoom A,B[,INDEX]   encoder line offsets 0..1023 (also --focus, --iris)\n";
static const char usage_tail[] =
    "  --rate HZ            samples per second, 0.01..1000 (default 10)\n"
    "  --count N            stop after N samples (default 0: until Ctrl-C)\n"
    "  --axes FILE          axis config (axis,lo,hi,counts_per_step) for --units steps|norm\n"
    "  --units U            counts (default), steps or norm, as the table was built\n"
    "  --help, --version\n"
    "Exit status: 0 ok, 1 a missing or invalid table or device, 2 usage error.\n";
static char usage[4096];

typedef struct opts {
    zcfw_source_opts src;
    const char *table;
    zcfw_cli_sampling smp;
    zc_table t;
} opts;

static int option(void *ctx, const char *name, const char *value, char *err, size_t cap)
{
    opts *o = ctx;
    int rc = zcfw_cli_sampling_option(&o->smp, name, value, err, cap);
    if (rc != 0)
        return rc;
    if (strcmp(name, "--table") == 0) {
        o->table = value;
        return 1;
    }
    return zcfw_source_option(&o->src, name, value, err, cap);
}

/* Read the whole table file into an 8-byte aligned buffer (malloc's alignment). */
static void *load_table(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    void *buf = NULL;
    long n;
    if (f == NULL) {
        fprintf(stderr, "zc-monitor: %s: cannot open table (%s)\n", path, strerror(errno));
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0 ||
        n > 256L * 1024 * 1024) {
        fprintf(stderr, "zc-monitor: %s: cannot read table size (or larger than 256 MiB)\n", path);
        fclose(f);
        return NULL;
    }
    buf = malloc(n > 0 ? (size_t)n : 1);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "zc-monitor: %s: cannot read table\n", path);
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static int emit(void *ctx, const zcfw_positions *p)
{
    opts *o = ctx;
    char line[768], err[300];
    if (zcfw_monitor_line(&o->t, p, line, sizeof line, err, sizeof err) != ZCFW_OK) {
        fprintf(stderr, "zc-monitor: %s: %s\n", o->table, err);
        return 1;
    }
    fputs(line, stdout);
    return 0;
}

/*
 * Run the per-sample step once, output discarded, before the loop: the first call pays
 * for lazy symbol binding and first-use page faults (milliseconds), which would
 * otherwise land on the first real sample.
 */
static void warm_up(const zc_table *t)
{
    const double *zoom, *focus;
    size_t nz, nf;
    zcfw_positions p;
    char line[768], err[300];
    memset(&p, 0, sizeof p);
    if (zc_table_axes(t, &zoom, &nz, &focus, &nf) != ZC_OK)
        return;
    p.has[0] = p.has[1] = 1;
    p.value[0] = zoom[0];
    p.value[1] = focus[0];
    (void)zcfw_monitor_line(t, &p, line, sizeof line, err, sizeof err);
}

int main(int argc, char **argv)
{
    opts o;
    zcfw_source s;
    void *buf;
    size_t len = 0;
    int rc;
    memset(&o, 0, sizeof o);
    snprintf(usage, sizeof usage, "%s%s%s", usage_head, zcfw_cli_lens_help, usage_tail);
    zcfw_cli_sampling_init(&o.src, &o.smp, 10, 1000);
    rc = zcfw_cli_parse(argc, argv, zcfw_source_is_flag, option, &o, usage);
    if (rc != 0)
        return rc == 3 ? ZCFW_EXIT_OK : rc;
    if (o.table == NULL)
        return zcfw_cli_missing("zc-monitor", "--table FILE.zct", usage);
    if ((buf = load_table(o.table, &len)) == NULL)
        return ZCFW_EXIT_ERROR;
    if ((rc = zc_table_open(&o.t, buf, len)) != ZC_OK) {
        fprintf(stderr, "zc-monitor: %s: not a valid zoom/focus table: %s\n", o.table,
                zc_status_str(rc));
        free(buf);
        return ZCFW_EXIT_ERROR;
    }
    if ((rc = zcfw_cli_open_source("zc-monitor", &s, &o.src)) != ZCFW_EXIT_OK) {
        free(buf);
        return rc;
    }
    warm_up(&o.t);
    zcfw_cli_catch_signals();
    rc = zcfw_cli_sample_loop("zc-monitor", &s, o.smp.rate, o.smp.count, emit, &o);
    zcfw_source_close(&s);
    free(buf);
    return rc;
}
