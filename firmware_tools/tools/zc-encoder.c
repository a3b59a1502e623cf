/*
 * zc-encoder: motor positions from quadrature encoders on GPIO lines, as JSON lines.
 *
 *   zc-encoder --chip gpiochip0 --zoom 17,18 --focus 22,23 [--iris 5,6] [--rate 10]
 *              [--axes axes.csv] [--units counts|steps|norm] [--home] [--count N]
 *              [--home-run OUT.csv [--min-span 100]]
 *
 * One line per sample: {"t":SECONDS,"zoom":V,...,"clamped":B,"zoom_count":C,
 * "zoom_illegal":I,"zoom_repeats":R,"zoom_resyncs":S,"zoom_homed":H,...,"full_reads":F}
 * (illegal, repeats, resyncs or full_reads non-zero: edges were lost, see
 * zcfw/gpio_encoders.h). --home zeroes an axis at its index pulse (third line offset).
 * --home-run tracks each axis's travel while the motors are driven end to end and, on
 * exit (Ctrl-C or --count), writes the end stops found as an axis config.
 * Exit 1 for a missing chip, a busy line or no permission, 2 for usage errors.
 */
#include <string.h>
#include "zcfw/cli.h"
#include "zcfw/files.h"

static const char usage[] =
    "usage: zc-encoder --chip CHIP --zoom A,B[,INDEX] [--focus A,B[,INDEX]] [--iris A,B[,INDEX]]\n"
    "                  [--rate HZ] [--count N] [--axes FILE] [--units counts|steps|norm]\n"
    "                  [--home] [--home-run OUT.csv] [--min-span COUNTS]\n"
    "\n"
    "Motor positions from quadrature encoders on GPIO lines (libgpiod), one JSON line per\n"
    "sample with each axis's count and its lost-edge counters.\n"
    "\n"
    "  --chip CHIP          GPIO chip (gpiochip0 or /dev/gpiochip0); required\n"
    "  --zoom A,B[,INDEX]   line offsets 0..1023 of the A and B channels and the index pulse\n"
    "  --focus A,B[,INDEX]  the same for focus; --iris A,B[,INDEX] for the iris\n"
    "  --rate HZ            samples per second, 0.01..1000 (default 10)\n"
    "  --count N            stop after N samples (default 0: until Ctrl-C)\n"
    "  --axes FILE          axis config (axis,lo,hi,counts_per_step) for --units steps|norm\n"
    "  --units U            counts (default: x4 quadrature counts), steps or norm\n"
    "  --home               zero each axis at its index pulse (needs INDEX lines)\n"
    "  --home-run OUT.csv   track the travel while the motors are driven end to end and\n"
    "                       write the end stops found as an axis config on exit\n"
    "  --min-span COUNTS    least travel --home-run accepts per axis (default 100)\n"
    "  --help, --version\n"
    "Exit status: 0 ok, 1 a missing chip, a busy line or no permission, 2 usage error.\n";

typedef struct opts {
    zcfw_source_opts src;
    zcfw_cli_sampling smp;
    unsigned min_span;
    const char *home_run;
    zcfw_source *s;
} opts;

static int is_flag(const char *name)
{
    return zcfw_source_is_flag(name);
}

static int option(void *ctx, const char *name, const char *value, char *err, size_t cap)
{
    opts *o = ctx;
    int rc = zcfw_cli_sampling_option(&o->smp, name, value, err, cap);
    if (rc != 0)
        return rc;
    if (strcmp(name, "--min-span") == 0) {
        if (!zcfw_cli_unsigned(value, 1, 1000000000, &o->min_span))
            return snprintf(err, cap, "--min-span %s: expected counts >= 1", value), -1;
    } else if (strcmp(name, "--home-run") == 0) {
        o->home_run = value;
    } else if (strcmp(name, "--port") == 0 || strcmp(name, "--lens") == 0) {
        return snprintf(err, cap, "%s: zc-encoder reads encoders; use zc-lens for VISCA", name), -1;
    } else {
        return zcfw_source_option(&o->src, name, value, err, cap);
    }
    return 1;
}

static int emit(void *ctx, const zcfw_positions *p)
{
    const opts *o = ctx;
    printf("{");
    zcfw_cli_print_positions(stdout, p);
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        if (p->has[a]) {
            const zcfw_quad *q = &o->s->enc.quad[a];
            const char *n = zcfw_axis_name(a);
            printf(",\"%s_count\":%lld,\"%s_illegal\":%u,\"%s_repeats\":%u,\"%s_resyncs\":%u,"
                   "\"%s_homed\":%s", n, (long long)q->count, n, q->illegal, n, q->repeats, n,
                   o->s->enc.resyncs[a], n, q->homed ? "true" : "false");
        }
    printf(",\"full_reads\":%u}\n", o->s->enc.full_reads);
    return 0;
}

/* Write the end stops seen during the run; counts_per_step kept from --axes. */
static int save_home_run(const opts *o, zcfw_source *s)
{
    char err[600];
    uint8_t has[ZCFW_AXIS_COUNT] = {0};
    zcfw_axis ax[ZCFW_AXIS_COUNT];
    int ok = 1;
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        ax[a] = s->axis[a];
        if (!o->src.axis[a].enabled)
            continue;
        if (zcfw_axis_from_run(&ax[a], &s->enc.quad[a], o->min_span) != ZCFW_OK) {
            fprintf(stderr, "zc-encoder: %s travelled %lld counts (%lld..%lld), less than "
                    "--min-span %u: not driven to both end stops\n", zcfw_axis_name(a),
                    (long long)(s->enc.quad[a].max_seen - s->enc.quad[a].min_seen),
                    (long long)s->enc.quad[a].min_seen, (long long)s->enc.quad[a].max_seen,
                    o->min_span);
            ok = 0;
            continue;
        }
        has[a] = 1;
    }
    if (!ok)
        return ZCFW_EXIT_ERROR;
    if (zcfw_axes_save(o->home_run, ax, has, err, sizeof err) != ZCFW_OK) {
        zcfw_cli_error("zc-encoder", err);
        return ZCFW_EXIT_ERROR;
    }
    return ZCFW_EXIT_OK;
}

int main(int argc, char **argv)
{
    opts o;
    zcfw_source s;
    int rc;
    memset(&o, 0, sizeof o);
    zcfw_cli_sampling_init(&o.src, &o.smp, 10, 1000);
    o.min_span = 100;
    rc = zcfw_cli_parse(argc, argv, is_flag, option, &o, usage);
    if (rc != 0)
        return rc == 3 ? ZCFW_EXIT_OK : rc;
    if (o.src.chip == NULL)
        return zcfw_cli_missing("zc-encoder", "--chip CHIP", usage);
    if ((rc = zcfw_cli_open_source("zc-encoder", &s, &o.src)) != ZCFW_EXIT_OK)
        return rc;
    o.s = &s;
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        zcfw_quad_track_reset(&s.enc.quad[a]);
    zcfw_cli_catch_signals();
    rc = zcfw_cli_sample_loop("zc-encoder", &s, o.smp.rate, o.smp.count, emit, &o);
    if (rc == ZCFW_EXIT_OK && o.home_run != NULL)
        rc = save_home_run(&o, &s);
    zcfw_source_close(&s);
    return rc;
}
