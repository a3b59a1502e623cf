/*
 * zc-monitor latency: from a motor position to its intrinsics line (target <= 1 ms).
 * Times exactly the tool's per-sample step (zcfw_source_convert to normalized units,
 * zcfw_monitor_line: zc_table_lookup and the JSON line) on a 12 x 8 zoom/focus table
 * with 8 channels, side by side with GSL's bicubic 2-D interpolation (gsl_interp2d) of
 * the same node values, one interpolator per channel. Both are checked against the
 * smooth functions the nodes were sampled from.
 */
#include <gsl/gsl_interp2d.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include "zcfw/monitor.h"

enum { NZ = 12, NF = 8, NCH = 8 };
static const char *const names[NCH] = {"fx", "fy", "x0", "y0", "a1", "a2", "p1", "p2"};

/* Ground truth per channel at normalized (z, f) in [0,1]^2, and its derivatives. */
static void truth(int c, double z, double f, double g[4])
{
    /* value, d/dz, d/df, d2/dzdf */
    switch (c) {
    case 0: case 1: { /* focal length grows ~ exponentially with zoom, a little with focus */
        double s = c == 0 ? 1.0 : 0.9999, e = exp(2.0 * z);
        g[0] = s * 800 * e * (1 + 0.05 * f);
        g[1] = s * 1600 * e * (1 + 0.05 * f);
        g[2] = s * 800 * e * 0.05;
        g[3] = s * 1600 * e * 0.05;
        break;
    }
    case 2: g[0] = 320 + 4 * sin(3 * z) + f; g[1] = 12 * cos(3 * z); g[2] = 1; g[3] = 0; break;
    case 3: g[0] = 256 - 3 * z * z + 0.5 * f; g[1] = -6 * z; g[2] = 0.5; g[3] = 0; break;
    default: {
        double k = 1e-3 * (c - 3);
        g[0] = k * (1 - z) * (1 + f * f);
        g[1] = -k * (1 + f * f);
        g[2] = k * (1 - z) * 2 * f;
        g[3] = -k * 2 * f;
    }
    }
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(void)
{
    /* axes in motor counts: zoom 0..40000 unevenly, focus 0..18000 */
    double zoom[NZ], focus[NF];
    static double nodes[NCH][NZ * NF * 4], za[NCH][NZ * NF];
    static double image[16384];
    const double zspan = 40000, fspan = 18000;
    for (int i = 0; i < NZ; i++)
        zoom[i] = zspan * pow((double)i / (NZ - 1), 1.3);
    for (int j = 0; j < NF; j++)
        focus[j] = fspan * j / (NF - 1);
    zc_table_channel_spec ch[NCH];
    for (int c = 0; c < NCH; c++) {
        for (int i = 0; i < NZ; i++)
            for (int j = 0; j < NF; j++) {
                double g[4], *n = &nodes[c][4 * (i * NF + j)];
                truth(c, zoom[i] / zspan, focus[j] / fspan, g);
                /* chain rule to motor units */
                n[0] = g[0];
                n[1] = g[1] / zspan;
                n[2] = g[2] / fspan;
                n[3] = g[3] / (zspan * fspan);
                za[c][j * NZ + i] = g[0]; /* gsl_interp2d layout: za[y * nx + x] */
            }
        ch[c].name = names[c];
        ch[c].space = ZC_TABLE_SPACE_VALUE;
        ch[c].nodes = nodes[c];
        ch[c].sigma = NULL;
    }
    zc_table_spec spec = {NZ, NF, zoom, focus, NCH, ch, 640, 512, 200, "bench"};
    size_t size;
    zc_table t;
    if (zc_table_encode(&spec, image, sizeof image, &size) != ZC_OK ||
        zc_table_open(&t, image, size) != ZC_OK) {
        fprintf(stderr, "bench_fw_monitor: cannot build the table\n");
        return 1;
    }

    /* the source as zc-monitor has it, in counts: the table's axes are in counts too */
    zcfw_source src;
    memset(&src, 0, sizeof src);
    src.units = ZCFW_UNITS_COUNTS;
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++)
        zcfw_axis_init(&src.axis[a]);

    enum { N = 20000 };
    static int64_t raw[N][2];
    uint32_t lcg = 7u;
    for (int k = 0; k < N; k++) {
        lcg = lcg * 1664525u + 1013904223u;
        raw[k][0] = (int64_t)((lcg >> 8) % 40001u);
        lcg = lcg * 1664525u + 1013904223u;
        raw[k][1] = (int64_t)((lcg >> 8) % 18001u);
    }
    static double lat[N];
    struct rusage ru0, ru1;
    getrusage(RUSAGE_SELF, &ru0);
    char line[768], err[300];
    double err_zc = 0, err_gsl = 0, sink = 0;
    for (int k = 0; k < N; k++) {
        zcfw_positions p;
        memset(&p, 0, sizeof p);
        double t0 = now_ns();
        for (int a = 0; a < 2; a++) {
            p.has[a] = 1;
            p.raw[a] = raw[k][a];
            zcfw_source_convert(&src, a, raw[k][a], &p.value[a], &p.clamped[a]);
        }
        p.t_us = 1765597513000000LL + k;
        int rc = zcfw_monitor_line(&t, &p, line, sizeof line, err, sizeof err);
        lat[k] = now_ns() - t0;
        if (rc != ZCFW_OK) {
            fprintf(stderr, "bench_fw_monitor: %s\n", err);
            return 1;
        }
        sink += (double)line[10];
        /* accuracy of fx (the channel that matters most) against the truth */
        double g[4];
        truth(0, raw[k][0] / zspan, raw[k][1] / fspan, g);
        const char *fx = strstr(line, "\"fx\":");
        double v = strtod(fx + 5, NULL);
        if (fabs(v - g[0]) / g[0] > err_zc)
            err_zc = fabs(v - g[0]) / g[0];
    }
    getrusage(RUSAGE_SELF, &ru1);
    double mean = 0, cold = lat[0];
    int over = 0;
    for (int k = 1; k < N; k++)
        over += lat[k] > 1e6;
    int worst = 1;
    for (int k = 0; k < N; k++)
        mean += lat[k] / N;
    for (int k = 1; k < N; k++)
        if (lat[k] > lat[worst])
            worst = k;
    double worst_ns = lat[worst];

    qsort(lat, N, sizeof lat[0], cmp_double);

    /* peer: GSL bicubic over the same node values (no derivatives), 8 channels */
    gsl_interp2d *gi[NCH];
    gsl_interp_accel *xa = gsl_interp_accel_alloc(), *ya = gsl_interp_accel_alloc();
    for (int c = 0; c < NCH; c++) {
        gi[c] = gsl_interp2d_alloc(gsl_interp2d_bicubic, NZ, NF);
        gsl_interp2d_init(gi[c], zoom, focus, za[c], NZ, NF);
    }
    double t0 = now_ns();
    for (int k = 0; k < N; k++) {
        double v[NCH];
        for (int c = 0; c < NCH; c++)
            v[c] = gsl_interp2d_eval(gi[c], zoom, focus, za[c], (double)raw[k][0],
                                     (double)raw[k][1], xa, ya);
        sink += v[2];
    }
    double gsl_ns = (now_ns() - t0) / N;
    for (int k = 0; k < N; k++) {
        double g[4], v = gsl_interp2d_eval(gi[0], zoom, focus, za[0], (double)raw[k][0],
                                           (double)raw[k][1], xa, ya);
        truth(0, raw[k][0] / zspan, raw[k][1] / fspan, g);
        if (fabs(v - g[0]) / g[0] > err_gsl)
            err_gsl = fabs(v - g[0]) / g[0];
    }
    /* lookup alone, without JSON formatting */
    t0 = now_ns();
    for (int k = 0; k < N; k++) {
        zc_intrinsics in;
        zc_table_lookup(&t, (zc_real)raw[k][0], (zc_real)raw[k][1], &in);
        sink += in.fx;
    }
    double lookup_ns = (now_ns() - t0) / N;

    printf("zc-monitor latency, position -> intrinsics JSON line, %d random settings on a "
           "%dx%d table, %d channels:\n", N, NZ, NF, NCH);
    printf("  position -> line (convert, zc_table_lookup, JSON)  median %6.0f ns  p99 %6.0f ns  "
           "p99.9 %6.0f ns  mean %6.0f ns  max %8.0f ns  (target <= 1e6 ns; the max includes\n"
           "  preemption by other processes on this machine, the timed step makes no system call)\n",
           lat[N / 2], lat[N * 99 / 100], lat[N * 999 / 1000], mean, lat[N - 1]);
    printf("  first sample (cold: lazy binding, first-use page faults; zc-monitor warms this\n"
           "  path up before its loop) %.0f ns; slowest later sample #%d %.0f ns\n", cold, worst,
           worst_ns);
    printf("  samples over 1 ms: %d of %d; involuntary context switches during the run: %ld\n",
           over, N - 1, ru1.ru_nivcsw - ru0.ru_nivcsw);
    printf("  zc_table_lookup alone (all intrinsics)                  %8.0f ns\n", lookup_ns);
    printf("  GSL gsl_interp2d bicubic, 8 channels (peer)             %8.0f ns  ratio zc/gsl %.2f\n",
           gsl_ns, lookup_ns / gsl_ns);
    printf("  max relative error of fx vs the sampled function: zoomcal %.2e, GSL %.2e\n",
           err_zc, err_gsl);
    for (int c = 0; c < NCH; c++)
        gsl_interp2d_free(gi[c]);
    gsl_interp_accel_free(xa);
    gsl_interp_accel_free(ya);
    return sink == 12345.0; /* keep the work observable */
}
