/*
 * Command-line plumbing shared by the zc-* tools: option iteration, number parsing,
 * stop signals, JSON output of positions. Exit codes: 0 success, 1 device or input error
 * (message on stderr naming the device/file), 2 usage error.
 */
#ifndef ZCFW_CLI_H
#define ZCFW_CLI_H

#include <signal.h>
#include <stdio.h>
#include "zcfw/source.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_EXIT_OK 0
#define ZCFW_EXIT_ERROR 1
#define ZCFW_EXIT_USAGE 2

/* Set by SIGINT/SIGTERM once zcfw_cli_catch_signals() ran: loops finish and clean up. */
extern volatile sig_atomic_t zcfw_cli_stop;
void zcfw_cli_catch_signals(void);

/* Called per option; returns 1 used, 0 unknown option, < 0 bad value (message in err). */
typedef int (*zcfw_cli_option_fn)(void *ctx, const char *name, const char *value, char *err,
                                  size_t cap);

/*
 * Walk argv: "--name value", "--name=value", or a flag ("--name") when is_flag(name).
 * `help` is the tool's whole help text: its usage lines, a blank line, then every option
 * with its units and default. "--help"/"-h" prints it to stdout and returns 3;
 * "--version" prints "PROG (zoomcal) VERSION" and returns 3. A usage problem prints
 * "PROG: what", the usage lines and a pointer to --help to stderr and returns
 * ZCFW_EXIT_USAGE. Otherwise 0.
 */
int zcfw_cli_parse(int argc, char **argv, int (*is_flag)(const char *name),
                   zcfw_cli_option_fn fn, void *ctx, const char *usage);

/* The running tool's name (argv[0]'s last component once zcfw_cli_parse ran, else "zc"). */
const char *zcfw_cli_prog(void);

/* Print "PROG: OLD is deprecated, use NEW" to stderr (an old spelling still accepted). */
void zcfw_cli_deprecated(const char *old_name, const char *new_name);

/* The help text lines every lens tool shares: --port/--lens SOURCE spelling, --address,
 * --baud, --timeout, --no-block, --lens-iris (each with units and default). */
extern const char zcfw_cli_lens_help[];

/* Unsigned integer in [lo, hi]; 0 if not one. */
int zcfw_cli_unsigned(const char *s, unsigned lo, unsigned hi, unsigned *out);

/* Finite decimal in [lo, hi]; 0 if not one. */
int zcfw_cli_real(const char *s, double lo, double hi, double *out);

/* Print "t":SECONDS,"zoom":v,"focus":v[,"iris":v],"clamped":bool (no braces). */
void zcfw_cli_print_positions(FILE *f, const zcfw_positions *p);

/*
 * The tools' sampling loop: every 1/rate_hz seconds read the source and hand the
 * positions to emit (which prints a JSON line), until `count` readings were emitted
 * (0 = until SIGINT/SIGTERM) or emit returns non-zero. A lens that times out, answers
 * with an error or hangs up is reported on stderr (the same kind of failure reading after
 * reading is printed once, then counted, and the recovery is reported) and asked again at
 * the next tick (the port reconnects on its own); the lens's notices are printed as they
 * come and its counts at the end; an encoder read error ends the loop. Returns an exit
 * code.
 */
int zcfw_cli_sample_loop(const char *prog, zcfw_source *s, double rate_hz, unsigned count,
                         int (*emit)(void *ctx, const zcfw_positions *p), void *ctx);

/* --rate HZ and --count N of the sampling tools. */
typedef struct zcfw_cli_sampling {
    double rate;       /* samples per second, default set by the tool */
    double max_rate;   /* upper bound the tool accepts */
    unsigned count;    /* samples to emit, 0 = until stopped */
} zcfw_cli_sampling;

/* Defaults of a sampling tool: source options reset, `rate` per second up to max_rate. */
void zcfw_cli_sampling_init(zcfw_source_opts *src, zcfw_cli_sampling *smp, double rate,
                            double max_rate);

/* Print "PROG: OPTION is required" and the usage; returns ZCFW_EXIT_USAGE. */
int zcfw_cli_missing(const char *prog, const char *option, const char *usage);

/* Take --rate or --count: 1 used, 0 not one of them, -1 bad value (message in err). */
int zcfw_cli_sampling_option(zcfw_cli_sampling *smp, const char *name, const char *value,
                             char *err, size_t cap);

/*
 * Open the position source for tool `prog`; on failure print the reason and return the
 * exit code (ZCFW_EXIT_USAGE for inconsistent options, ZCFW_EXIT_ERROR for a device or
 * file problem), else ZCFW_EXIT_OK.
 */
int zcfw_cli_open_source(const char *prog, zcfw_source *s, const zcfw_source_opts *o);

/* Print "PROG: message" to stderr. */
void zcfw_cli_error(const char *prog, const char *msg);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_CLI_H */
