/*
 * Start-up of the zoomcal command as a process, beside a bare C program (/bin/true): the
 * subcommands a script calls often and that read no image (--version, table lookup, table info),
 * and one that reads an image (detect on a rendered capture). Each command is run RUNS times by
 * fork/exec with its output thrown away; the median wall time and the ratio to the bare
 * program's median are printed. The target: <= 15 ms for every subcommand that reads no
 * image, and no GDAL chain (OpenCV's imgcodecs) for those that do.
 *
 * zoomcal is found beside this program's folder (BUILD/bench/.. /bin/zoomcal); the table is the
 * paper's Table 10 from the source tree ($ZC_SOURCE_DIR/tables/kth-table10.zct).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#define RUNS 31

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median wall time of RUNS runs of argv, ms; -1 when it cannot start or exits non-zero. */
static double median_run_ms(char *const argv[])
{
    double t[RUNS];
    int i;
    for (i = 0; i < RUNS; i++) {
        double t0 = now_ms();
        pid_t pid = fork();
        int status = 0;
        if (pid < 0)
            return -1;
        if (pid == 0) {
            int devnull = open("/dev/null", O_WRONLY);
            if (devnull >= 0) {
                dup2(devnull, 1);
                dup2(devnull, 2);
            }
            execv(argv[0], argv);
            _exit(127);
        }
        if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            fprintf(stderr, "bench_startup: %s %s failed (status %d)\n", argv[0], argv[1] ? argv[1] : "", status);
            return -1;
        }
        t[i] = now_ms() - t0;
    }
    qsort(t, RUNS, sizeof t[0], cmp_double);
    return t[RUNS / 2];
}

int main(int argc, char **argv)
{
    char zoomcal[4200], table[4200], dir[4000], image[4200], target[4200], obs[4200];
    const char *src = getenv("ZC_SOURCE_DIR");
    const char *slash = strrchr(argv[0], '/');
    size_t n = slash ? (size_t)(slash - argv[0]) : 1;
    (void)argc;
    if (n >= sizeof dir - 32)
        return 1;
    memcpy(dir, slash ? argv[0] : ".", n);
    dir[n] = '\0';
    snprintf(zoomcal, sizeof zoomcal, "%s/../bin/zoomcal", dir);
    snprintf(table, sizeof table, "%s/tables/kth-table10.zct", src ? src : ".");
    if (access(zoomcal, X_OK) != 0) {
        fprintf(stderr, "bench_startup: %s not built (make all)\n", zoomcal);
        return 1;
    }
    /* A capture to detect: the demo's target rendered once into a scratch folder. */
    char scratch[] = "/tmp/zc_bench_startup_XXXXXX";
    if (mkdtemp(scratch) == NULL)
        return 1;
    snprintf(target, sizeof target, "%s/grid.yaml", scratch);
    snprintf(image, sizeof image, "%s/view.png", scratch);
    snprintf(obs, sizeof obs, "%s/obs.csv", scratch);
    {
        char *mk_target[] = {zoomcal, "target", "grid", "--rows", "9", "--cols", "11", "--spacing", "20", "-o", target, NULL};
        char *mk_image[] = {zoomcal, "render", "--target", target, "--image-size", "640x480", "--f", "1300",
                            "--eye", "160,60,700", "--look-at", "100,80,0", "--up", "0,1,0", "--blur", "0.8",
                            "--noise", "2", "-o", image, NULL};
        if (median_run_ms(mk_target) < 0 || median_run_ms(mk_image) < 0)
            return 1;
    }
    char *bare[] = {"/bin/true", NULL};
    char *version[] = {zoomcal, "--version", NULL};
    char *help[] = {zoomcal, "--help", NULL};
    char *lookup[] = {zoomcal, "table", "lookup", table, "--zoom", "10", "--focus", "10", "--json", NULL};
    char *info[] = {zoomcal, "table", "info", table, NULL};
    char *detect[] = {zoomcal, "detect", image, "--target", target, "-o", obs, NULL};
    struct {
        const char *name;
        char **argv;
        int reads_image;
    } cases[] = {{"zoomcal --version", version, 0},
                 {"zoomcal --help", help, 0},
                 {"zoomcal table lookup --json", lookup, 0},
                 {"zoomcal table info", info, 0},
                 {"zoomcal detect (one 640x480 capture)", detect, 1}};
    const double base = median_run_ms(bare);
    int i, over = 0;
    printf("start-up as a process, median of %d runs (wall ms); bare C program /bin/true: %.2f ms\n", RUNS, base);
    printf("  %-40s %10s %12s %s\n", "command", "median ms", "vs bare", "");
    for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
        const double t = median_run_ms(cases[i].argv);
        if (t < 0)
            return 1;
        const int fails = !cases[i].reads_image && t > 15.0;
        over += fails;
        printf("  %-40s %10.2f %11.1fx %s\n", cases[i].name, t, base > 0 ? t / base : 0,
               cases[i].reads_image ? "(reads an image: detection included)" : fails ? "ABOVE the 15 ms target" : "<= 15 ms");
    }
    unlink(obs);
    unlink(image);
    unlink(target);
    rmdir(scratch);
    printf("  %d of the image-free subcommands above 15 ms (a busy machine inflates every figure)\n", over);
    return 0;
}
