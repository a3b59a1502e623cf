/* Command-line plumbing of the zc-* tools; see zcfw/cli.h. */
#include "zcfw/cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "zoomcal/zoomcal.h"

static const char *g_prog = "zc";

const char *zcfw_cli_prog(void)
{
    return g_prog;
}

void zcfw_cli_deprecated(const char *old_name, const char *new_name)
{
    fprintf(stderr, "%s: note: %s is deprecated, use %s (the old spelling still works)\n",
            g_prog, old_name, new_name);
}

const char zcfw_cli_lens_help[] =
    "  --port SOURCE        the lens: a tty path (/dev/ttyUSB0), udp:HOST[:PORT] (Sony VISCA\n"
    "                       over IP, port 52381 by default) or tcp:HOST:PORT (raw VISCA bytes)\n"
    "  --address N          VISCA camera address 1..7 (default 1)\n"
    "  --baud B             serial rate 9600, 19200 or 38400 baud (default 9600; tty only)\n"
    "  --timeout MS         wait for each lens reply, milliseconds (default 200); a reply\n"
    "                       later than this is dropped, never taken for another inquiry,\n"
    "                       and reported once on stderr, then counted\n"
    "  --no-block           ask CAM_ZoomPosInq and CAM_FocusPosInq instead of the lens block\n"
    "                       inquiry (default: the block inquiry, and these two automatically\n"
    "                       when the camera refuses or ignores it)\n"
    "  --lens-iris          also read the iris position (CAM_IrisPosInq)\n";

volatile sig_atomic_t zcfw_cli_stop = 0;

static void on_signal(int sig)
{
    (void)sig;
    zcfw_cli_stop = 1;
}

void zcfw_cli_catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

static const char *prog_name(const char *argv0)
{
    const char *s = strrchr(argv0, '/');
    return s ? s + 1 : argv0;
}

void zcfw_cli_error(const char *prog, const char *msg)
{
    fprintf(stderr, "%s: %s\n", prog, msg);
}

/* The usage lines of a help text: up to its first blank line. */
static void print_usage(FILE *f, const char *help)
{
    const char *end = strstr(help, "\n\n");
    fprintf(f, "%.*s\n", end ? (int)(end - help) : (int)strlen(help), help);
}

static int usage_error(const char *prog, const char *usage, const char *msg)
{
    fprintf(stderr, "%s: %s\n", prog, msg);
    print_usage(stderr, usage);
    fprintf(stderr, "(%s --help describes every option)\n", prog);
    return ZCFW_EXIT_USAGE;
}

int zcfw_cli_parse(int argc, char **argv, int (*is_flag)(const char *name),
                   zcfw_cli_option_fn fn, void *ctx, const char *usage)
{
    const char *prog = prog_name(argv[0]);
    char msg[600], name[64];
    g_prog = prog;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i], *value = NULL, *eq;
        int rc;
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            fputs(usage, stdout);
            return 3;
        }
        if (strcmp(arg, "--version") == 0) {
            printf("%s (zoomcal) %s\n", prog, ZOOMCAL_VERSION_STRING);
            return 3;
        }
        if (strncmp(arg, "--", 2) != 0) {
            snprintf(msg, sizeof msg, "unexpected argument \"%s\"", arg);
            return usage_error(prog, usage, msg);
        }
        eq = strchr(arg, '=');
        if ((eq ? (size_t)(eq - arg) : strlen(arg)) >= sizeof name) {
            snprintf(msg, sizeof msg, "unknown option %.60s", arg);
            return usage_error(prog, usage, msg);
        }
        snprintf(name, sizeof name, "%.*s", eq ? (int)(eq - arg) : (int)strlen(arg), arg);
        if (eq != NULL) {
            value = eq + 1;
        } else if (!is_flag(name)) {
            if (i + 1 >= argc) {
                snprintf(msg, sizeof msg, "option %s needs a value", name);
                return usage_error(prog, usage, msg);
            }
            value = argv[++i];
        }
        if (is_flag(name) && eq != NULL) {
            snprintf(msg, sizeof msg, "option %s takes no value", name);
            return usage_error(prog, usage, msg);
        }
        msg[0] = '\0';
        rc = fn(ctx, name, value, msg, sizeof msg);
        if (rc == 0) {
            snprintf(msg, sizeof msg, "unknown option %s", name);
            return usage_error(prog, usage, msg);
        }
        if (rc < 0)
            return usage_error(prog, usage, msg);
    }
    return 0;
}

int zcfw_cli_unsigned(const char *s, unsigned lo, unsigned hi, unsigned *out)
{
    char *end;
    unsigned long v;
    if (s == NULL || *s < '0' || *s > '9')
        return 0;
    v = strtoul(s, &end, 10);
    if (*end != '\0' || v < lo || v > hi)
        return 0;
    *out = (unsigned)v;
    return 1;
}

int zcfw_cli_real(const char *s, double lo, double hi, double *out)
{
    char *end;
    double v;
    if (s == NULL || *s == '\0')
        return 0;
    v = strtod(s, &end);
    if (*end != '\0' || !isfinite(v) || v < lo || v > hi)
        return 0;
    *out = v;
    return 1;
}

void zcfw_cli_print_positions(FILE *f, const zcfw_positions *p)
{
    int clamped = 0;
    fprintf(f, "\"t\":%lld.%06lld", (long long)(p->t_us / 1000000), (long long)(p->t_us % 1000000));
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        if (p->has[a]) {
            fprintf(f, ",\"%s\":%.10g", zcfw_axis_name(a), p->value[a]);
            clamped |= p->clamped[a];
        }
    fprintf(f, ",\"clamped\":%s", clamped ? "true" : "false");
}

int zcfw_cli_sample_loop(const char *prog, zcfw_source *s, double rate_hz, unsigned count,
                         int (*emit)(void *ctx, const zcfw_positions *p), void *ctx)
{
    int64_t period_ms = (int64_t)(1000.0 / rate_hz + 0.5), next = zcfw_monotonic_ms();
    unsigned emitted = 0, repeats = 0;
    int last_rc = 0; /* status of the failed readings since the last good one */
    int rc_exit = ZCFW_EXIT_OK;
    if (period_ms < 1)
        period_ms = 1;
    while (!zcfw_cli_stop && (count == 0 || emitted < count)) {
        zcfw_positions p;
        int rc = zcfw_source_read(s, &p);
        zcfw_source_print_notices(s, prog);
        if (rc == ZCFW_OK) {
            if (last_rc != 0) {
                if (repeats > 0)
                    fprintf(stderr, "%s: (the error above repeated %u more times)\n", prog,
                            repeats);
                fprintf(stderr, "%s: positions again\n", prog);
                last_rc = 0;
                repeats = 0;
            }
            if (emit(ctx, &p) != 0) {
                rc_exit = ZCFW_EXIT_ERROR;
                break;
            }
            fflush(stdout);
            emitted++;
        } else {
            if (s->kind != 2 || rc == ZCFW_ERR_INVAL) {
                zcfw_cli_error(prog, s->err);
                rc_exit = ZCFW_EXIT_ERROR;
                break;
            }
            if (rc == last_rc) {
                repeats++; /* the same failure again: counted, not printed line after line */
            } else {
                if (repeats > 0)
                    fprintf(stderr, "%s: (the error above repeated %u more times)\n", prog,
                            repeats);
                zcfw_cli_error(prog, s->err);
                last_rc = rc;
                repeats = 0;
            }
        }
        next += period_ms;
        if (zcfw_monotonic_ms() > next)
            next = zcfw_monotonic_ms(); /* fell behind (slow device): do not burst */
        if ((count == 0 || emitted < count) && zcfw_source_wait(s, next) != ZCFW_OK) {
            zcfw_cli_error(prog, s->err);
            rc_exit = ZCFW_EXIT_ERROR;
            break;
        }
    }
    if (repeats > 0)
        fprintf(stderr, "%s: (the error above repeated %u more times)\n", prog, repeats);
    zcfw_source_print_summary(s, prog);
    return rc_exit;
}

int zcfw_cli_sampling_option(zcfw_cli_sampling *smp, const char *name, const char *value,
                             char *err, size_t cap)
{
    if (strcmp(name, "--rate") == 0) {
        if (!zcfw_cli_real(value, 0.01, smp->max_rate, &smp->rate)) {
            snprintf(err, cap, "--rate %s: expected 0.01 to %g samples per second", value,
                     smp->max_rate);
            return -1;
        }
        return 1;
    }
    if (strcmp(name, "--count") == 0) {
        if (!zcfw_cli_unsigned(value, 0, 100000000, &smp->count)) {
            snprintf(err, cap, "--count %s: expected a number of samples (0 = until stopped)",
                     value);
            return -1;
        }
        return 1;
    }
    return 0;
}

int zcfw_cli_open_source(const char *prog, zcfw_source *s, const zcfw_source_opts *o)
{
    int rc = zcfw_source_open(s, o);
    if (rc == ZCFW_OK)
        return ZCFW_EXIT_OK;
    zcfw_cli_error(prog, s->err);
    return rc == ZCFW_ERR_INVAL ? ZCFW_EXIT_USAGE : ZCFW_EXIT_ERROR;
}

void zcfw_cli_sampling_init(zcfw_source_opts *src, zcfw_cli_sampling *smp, double rate,
                            double max_rate)
{
    zcfw_source_opts_init(src);
    smp->rate = rate;
    smp->max_rate = max_rate;
    smp->count = 0;
}

int zcfw_cli_missing(const char *prog, const char *option, const char *usage)
{
    char msg[200];
    snprintf(msg, sizeof msg, "%s is required", option);
    return usage_error(prog, usage, msg);
}
