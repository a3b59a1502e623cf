/*
 * zc-lens: zoom/focus (and iris) positions from a Sony VISCA camera or lens over a
 * serial port, VISCA over IP (udp:HOST[:PORT]) or a raw VISCA TCP stream (tcp:HOST:PORT),
 * as JSON lines.
 *
 *   zc-lens --port SOURCE [--address 1] [--baud 9600] [--timeout 200] [--rate 5]
 *           [--count N] [--lens-iris] [--no-block] [--axes axes.csv]
 *           [--units counts|steps|norm]
 *
 * One line per sample: {"t":SECONDS,"zoom":V,"focus":V[,"iris":V],"clamped":B,
 * "zoom_raw":Z,"focus_raw":F[,"iris_raw":I]}. By default one lens block inquiry per sample
 * (zoom and focus in one reply), CAM_ZoomPosInq and CAM_FocusPosInq when the camera
 * refuses or ignores it (or with --no-block). Every position printed is the camera's
 * answer to that very inquiry (zcfw/visca_link.h); timeouts, error replies and hang-ups
 * are reported on stderr and retried (the port is reopened after a hang-up). Exit 1 when
 * the port cannot be opened.
 */
#include <stdio.h>
#include <string.h>
#include "zcfw/cli.h"

static const char usage_head[] =
    "usage: zc-lens --port SOURCE [--address 1..7] [--baud 9600|19200|38400] [--timeout MS]\n"
    "               [--rate HZ] [--count N] [--lens-iris] [--no-block]\n"
    "               [--axes FILE] [--units counts|steps|norm]\n"
    "\n"
    "Zoom, focus (and iris) positions of a VISCA camera or lens, one JSON line per sample:\n"
    "{\"t\":SECONDS,\"zoom\":V,\"focus\":V,\"clamped\":B,\"zoom_raw\":Z,\"focus_raw\":F}.\n"
    "\n";
static const char usage_tail[] =
    "  --rate HZ            samples per second, 0.01..100 (default 5)\n"
    "  --count N            stop after N samples (default 0: until Ctrl-C)\n"
    "  --axes FILE          axis config (axis,lo,hi,counts_per_step) for --units steps|norm\n"
    "  --units U            counts (default: the camera's VISCA value), steps (counts /\n"
    "                       counts_per_step) or norm ((count - lo) / (hi - lo), clamped to [0, 1])\n"
    "  --help, --version\n"
    "Exit status: 0 ok, 1 the source cannot be opened, 2 usage error.\n";
static char usage[4096];

typedef struct opts {
    zcfw_source_opts src;
    zcfw_cli_sampling smp;
} opts;

static int option(void *ctx, const char *name, const char *value, char *err, size_t cap)
{
    opts *o = ctx;
    int rc = zcfw_cli_sampling_option(&o->smp, name, value, err, cap);
    if (rc != 0)
        return rc;
    if (strcmp(name, "--chip") == 0 || strcmp(name, "--encoders") == 0 ||
        strcmp(name, "--zoom") == 0 || strcmp(name, "--focus") == 0 ||
        strcmp(name, "--iris") == 0 || strcmp(name, "--home") == 0)
        return snprintf(err, cap, "%s: zc-lens reads VISCA; use zc-encoder for GPIO", name), -1;
    return zcfw_source_option(&o->src, name, value, err, cap);
}

static int emit(void *ctx, const zcfw_positions *p)
{
    (void)ctx;
    printf("{");
    zcfw_cli_print_positions(stdout, p);
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        if (p->has[a])
            printf(",\"%s_raw\":%lld", zcfw_axis_name(a), (long long)p->raw[a]);
    printf("}\n");
    return 0;
}

int main(int argc, char **argv)
{
    opts o;
    zcfw_source s;
    int rc;
    memset(&o, 0, sizeof o);
    snprintf(usage, sizeof usage, "%s%s%s", usage_head, zcfw_cli_lens_help, usage_tail);
    zcfw_cli_sampling_init(&o.src, &o.smp, 5, 100);
    rc = zcfw_cli_parse(argc, argv, zcfw_source_is_flag, option, &o, usage);
    if (rc != 0)
        return rc == 3 ? ZCFW_EXIT_OK : rc;
    if (o.src.port == NULL)
        return zcfw_cli_missing("zc-lens", "--port SOURCE", usage);
    if ((rc = zcfw_cli_open_source("zc-lens", &s, &o.src)) != ZCFW_EXIT_OK)
        return rc;
    zcfw_cli_catch_signals();
    rc = zcfw_cli_sample_loop("zc-lens", &s, o.smp.rate, o.smp.count, emit, &o);
    zcfw_source_close(&s);
    return rc;
}
