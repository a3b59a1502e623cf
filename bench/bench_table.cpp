// Zoom/focus table lookup: lib's zc_table_eval_all / zc_table_lookup against GSL's
// gsl_spline2d (bicubic) on the same 11 channels of the same 9 x 7 grid, same process, same
// settings. Prints ns per 11-channel lookup and the ratio (target: lib >= 5x faster).
//
// Grid: the paper's Table 10 axes (zoom steps 1..32, focus steps 1..22) with fx from Table 10,
// fy = 0.9999 fx (the paper's pixel ratio) and 9 smooth synthetic channels (principal point,
// distortion, a residual) of realistic size. Heap: the program counts malloc/calloc/realloc
// calls and fails if lib's lookups make any; GSL allocates only in gsl_spline2d_alloc/init,
// outside the timed loops. Time: this thread's CPU time, best of interleaved runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include <gsl/gsl_interp2d.h>
#include <gsl/gsl_spline2d.h>

#include "io/observations.h"
#include "table/builder.h"
#include "table/grid.h"
#include "table/table_image.h"
#include "zoomcal/zoomcal.h"

using namespace zc::table;

// Heap use, counted: this program's malloc/calloc/realloc forward to glibc's and count the
// calls, so the benchmark can show that lib's lookups make none (glibc exports __libc_*).
extern "C" void *__libc_malloc(size_t);
extern "C" void *__libc_calloc(size_t, size_t);
extern "C" void *__libc_realloc(void *, size_t);
static size_t heap_calls = 0;
extern "C" void *malloc(size_t n)
{
    heap_calls++;
    return __libc_malloc(n);
}
extern "C" void *calloc(size_t n, size_t m)
{
    heap_calls++;
    return __libc_calloc(n, m);
}
extern "C" void *realloc(void *p, size_t n)
{
    heap_calls++;
    return __libc_realloc(p, n);
}

static const char *const kNames[11] = {"fx", "fy", "x0", "y0", "a1", "a2",
                                       "a3", "p1", "p2", "p3", "sigma0"};

// The benchmark grid: Table 10's fx and 10 more channels.
static Grid bench_grid()
{
    const char *src = std::getenv("ZC_SOURCE_DIR");
    const std::string path = std::string(src ? src : ".") + "/tables/kth-table10.csv";
    Grid g = to_grid(parse_grid_csv(zc::read_text_file(path), path));
    const std::vector<double> fx = g.values[0];
    g.channels.assign(kNames, kNames + 11);
    g.values.assign(11, std::vector<double>(fx.size()));
    g.sigma.assign(11, {});
    g.value_column.assign(11, 3);
    for (size_t i = 0; i < g.nz(); i++)
        for (size_t j = 0; j < g.nf(); j++) {
            const size_t n = g.node(i, j);
            const double z = g.zoom[i], f = g.focus[j];
            const double v[11] = {fx[n], 0.9999 * fx[n], 383.5 + 0.06 * z - 0.02 * f,
                                  287.5 - 0.04 * z + 0.01 * f, -0.02 + 0.0015 * z - 1e-5 * z * f,
                                  0.004 - 1e-4 * z, 1e-4 * std::sin(0.2 * z), 2e-6 * (1 + 0.1 * f),
                                  -1e-6 * z / 32, 1e-8 * (1 + 0.05 * z), 0.19 + 0.002 * f};
            for (int c = 0; c < 11; c++)
                g.values[size_t(c)][n] = v[c];
        }
    return g;
}

// Heap calls made by one run of `body`.
static size_t heap_calls_of(const std::function<void()> &body)
{
    const size_t before = heap_calls;
    body();
    return heap_calls - before;
}

// This thread's CPU time, ns: unlike wall time it does not count the time other processes
// hold the (shared) cores.
static double thread_cpu_ns()
{
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e9 + double(t.tv_nsec);
}

// Runs each body `reps` times, interleaved (so that any disturbance hits all of them alike),
// and returns each one's best CPU time per call in ns.
static std::vector<double> best_ns_per_call(size_t calls, int reps,
                                            const std::vector<std::function<void()>> &bodies)
{
    std::vector<double> best(bodies.size(), 1e300);
    for (int rep = 0; rep < reps; rep++)
        for (size_t b = 0; b < bodies.size(); b++) {
            const double t0 = thread_cpu_ns();
            bodies[b]();
            best[b] = std::min(best[b], (thread_cpu_ns() - t0) / double(calls));
        }
    return best;
}

int main()
{
    const Grid g = bench_grid();
    const TableImage table(build_table(g, BuildOptions{}).image, "bench table");
    const size_t nz = g.nz(), nf = g.nf();

    // GSL: one bicubic spline per channel, za[i] zoom, ya[j] focus, values z[j * nz + i].
    std::vector<gsl_spline2d *> splines;
    for (size_t c = 0; c < 11; c++) {
        std::vector<double> vals(nz * nf);
        for (size_t i = 0; i < nz; i++)
            for (size_t j = 0; j < nf; j++)
                vals[j * nz + i] = g.values[c][g.node(i, j)];
        gsl_spline2d *s = gsl_spline2d_alloc(gsl_interp2d_bicubic, nz, nf);
        gsl_spline2d_init(s, g.zoom.data(), g.focus.data(), vals.data(), nz, nf);
        splines.push_back(s);
    }
    gsl_interp_accel *xacc = gsl_interp_accel_alloc(), *yacc = gsl_interp_accel_alloc();

    // The same pseudo-random settings inside the grid for both.
    const size_t n = 200000;
    std::vector<double> zs(n), fs(n);
    uint32_t seed = 1;
    for (size_t k = 0; k < n; k++) {
        seed = seed * 1664525u + 1013904223u;
        zs[k] = 1 + 31 * double(seed >> 8) / 16777216.0;
        seed = seed * 1664525u + 1013904223u;
        fs[k] = 1 + 21 * double(seed >> 8) / 16777216.0;
    }

    volatile double sink = 0;
    auto lib_eval_all = [&] {
        zc_real v[11];
        double acc = 0;
        for (size_t k = 0; k < n; k++) {
            if (zc_table_eval_all(&table.table(), zs[k], fs[k], v, 11) != ZC_OK)
                std::abort();
            acc += v[0] + v[10];
        }
        sink = sink + acc;
    };
    auto lib_lookup = [&] {
        zc_intrinsics in;
        double acc = 0;
        for (size_t k = 0; k < n; k++) {
            if (zc_table_lookup(&table.table(), zs[k], fs[k], &in) != ZC_OK)
                std::abort();
            acc += in.fx + in.p3;
        }
        sink = sink + acc;
    };
    auto gsl_eval = [&] {
        double acc = 0;
        for (size_t k = 0; k < n; k++) {
            double v[11];
            for (size_t c = 0; c < 11; c++)
                v[c] = gsl_spline2d_eval(splines[c], zs[k], fs[k], xacc, yacc);
            acc += v[0] + v[10];
        }
        sink = sink + acc;
    };
    const size_t heap_lib = heap_calls_of(lib_eval_all) + heap_calls_of(lib_lookup);
    const size_t heap_gsl = heap_calls_of(gsl_eval);
    const std::vector<double> ns = best_ns_per_call(n, 9, {lib_eval_all, lib_lookup, gsl_eval});
    const double ns_lib = ns[0], ns_lookup = ns[1], ns_gsl = ns[2];

    // Both interpolate the nodes; between them they are different surfaces (GSL: bicubic
    // from natural splines in value space; lib: the builder's per-channel choice).
    double max_rel_fx = 0;
    for (size_t k = 0; k < 2000; k++) {
        zc_real v;
        zc_table_eval(&table.table(), 0, zs[k], fs[k], &v);
        const double gv = gsl_spline2d_eval(splines[0], zs[k], fs[k], xacc, yacc);
        max_rel_fx = std::max(max_rel_fx, std::fabs(double(v) - gv) / gv);
    }

    std::printf("table lookup, 11 channels on a %zu x %zu grid (Table 10 axes), %zu settings, best of 9 interleaved runs, thread CPU time\n",
                nz, nf, n);
    std::printf("  zoomcal zc_table_eval_all (11 channels)   %8.1f ns\n", ns_lib);
    std::printf("  zoomcal zc_table_lookup (zc_intrinsics)   %8.1f ns\n", ns_lookup);
    std::printf("  GSL gsl_spline2d_eval bicubic x 11        %8.1f ns\n", ns_gsl);
    std::printf("  ratio GSL / zoomcal eval_all               %8.2f x (target >= 5)\n", ns_gsl / ns_lib);
    std::printf("  ratio GSL / zoomcal lookup                 %8.2f x\n", ns_gsl / ns_lookup);
    std::printf("  fx, zoomcal vs GSL surface, max relative difference at 2000 settings: %.2f %%\n",
                100 * max_rel_fx);
    std::printf("  heap calls in the timed loops: zoomcal %zu, GSL %zu (GSL allocates its %zu splines "
                "at init); zoomcal table image %zu bytes, read in place\n",
                heap_lib, heap_gsl, splines.size(), table->size);
    if (heap_lib != 0) {
        std::fprintf(stderr, "bench_table: zoomcal lookups used the heap\n");
        return 1;
    }
    for (gsl_spline2d *s : splines)
        gsl_spline2d_free(s);
    gsl_interp_accel_free(xacc);
    gsl_interp_accel_free(yacc);
    return 0;
}
