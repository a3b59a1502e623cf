/*
 * Host side of `make qemu-test`: defines the test inputs, runs them through the host's
 * libzoomcal (double) and writes a C header with the inputs and the host's results, which
 * the Cortex-M image (target_main.c, float build of the same sources) recomputes and checks.
 * Inputs are rounded to float first, so both sides start from the same numbers.
 * usage: gen_vectors OUT.h
 */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include "zoomcal/zoomcal.h"
#include "kth-table10.h"
#include "vectors_def.h"

static double f32(double v)
{
    return (double)(float)v;
}

/* Three lenses: mild, strong barrel, pincushion with decentring (o-xy, pixels). */
static const double cams[QV_N_CAMS][11] = {
    {322.5, 236.0, 800.0, 805.0, 200.0, -5e-3, 1e-4, -1e-5, 3e-6, -2e-6, 1e-7},
    {955.3, 545.7, 1500.0, 1500.0, 600.0, -1e-2, 5e-4, -2e-5, 1e-6, -5e-7, 1e-8},
    {31.7, 23.2, 70.0, 72.0, 40.0, 0.01, -5e-4, 2e-5, 2e-5, -3e-5, 1e-5},
};
/* Poses: optical centre (mm) and eq. 2 angles (rad); the camera looks along -z. */
static const double poses[QV_N_POSES][6] = {
    {0, 0, 1000, 0, 0, 0},
    {120, -80, 900, 0.05, -0.08, 0.3},
    {-300, 250, 1500, -0.2, 0.15, -1.2},
};
/* World points (mm); the last one is behind every camera. */
static const double points[QV_N_POINTS][3] = {
    {0, 0, 0}, {50, 20, 0}, {-80, 60, 10}, {100, -100, -20},
    {-150, -40, 30}, {10, 140, 0}, {200, 150, -50}, {0, 0, 5000},
};

static zc_intrinsics cam_of(const double *c)
{
    zc_intrinsics k = {f32(c[0]), f32(c[1]), f32(c[2]), f32(c[3]), f32(c[4]), f32(c[5]),
                       f32(c[6]), f32(c[7]), f32(c[8]), f32(c[9]), f32(c[10])};
    return k;
}

static zc_pose pose_of(const double *p)
{
    zc_pose q = {f32(p[0]), f32(p[1]), f32(p[2]), f32(p[3]), f32(p[4]), f32(p[5])};
    return q;
}

/* The small remap vector's source image: smooth pattern, deterministic. */
static unsigned scene(int i, int j, int bits16)
{
    const double v = 127.5 + 70 * sin(i / 4.3) * cos(j / 3.1) + 40 * sin((i + j) / 9.0);
    return bits16 ? (unsigned)floor(v * 257 + 0.5) : (unsigned)floor(v + 0.5);
}

/* One C array of `ctype` from doubles (integers print exactly with %.17g). */
static void emit_array(FILE *f, const char *ctype, const char *name, const double *v, int n)
{
    int i;
    fprintf(f, "static const %s %s[%d] = {", ctype, name, n);
    for (i = 0; i < n; i++)
        fprintf(f, "%s%.17g", i == 0 ? "\n    " : i % 8 ? ", " : ",\n    ", v[i]);
    fprintf(f, "\n};\n");
}

static void emit_doubles(FILE *f, const char *name, const double *v, int n)
{
    emit_array(f, "double", name, v, n);
}

static void emit_ints(FILE *f, const char *name, const int *v, int n)
{
    static double d[QV_IMG_W * QV_IMG_H];
    int i;
    for (i = 0; i < n; i++)
        d[i] = v[i];
    emit_array(f, "int", name, d, n);
}

static void emit_table(FILE *f, const char *name, const double (*rows)[11], int n, int width)
{
    int i, j;
    fprintf(f, "static const float %s[%d][%d] = {\n", name, n, width);
    for (i = 0; i < n; i++) {
        fprintf(f, "    {");
        for (j = 0; j < width; j++)
            fprintf(f, "%s%.9g", j ? ", " : "", f32(rows[i][j]));
        fprintf(f, "},\n");
    }
    fprintf(f, "};\n");
}

static int model_vectors(FILE *f)
{
    static double rot[QV_N_POSES * 9], obs[QV_N_PROJ * 2], ideal[QV_N_PROJ * 2];
    static double undist[QV_N_PROJ * 2], redist[QV_N_PROJ * 2];
    static int st_obs[QV_N_PROJ], st_ideal[QV_N_PROJ];
    double pose_rows[QV_N_POSES][11] = {{0}}, point_rows[QV_N_POINTS][11] = {{0}};
    int c, p, q, n = 0, k;
    for (p = 0; p < QV_N_POSES; p++) {
        const zc_pose ps = pose_of(poses[p]);
        zc_real R[9];
        if (zc_rotation(&ps, R) != ZC_OK)
            return 1;
        for (k = 0; k < 9; k++)
            rot[9 * p + k] = R[k];
        for (k = 0; k < 6; k++)
            pose_rows[p][k] = poses[p][k];
    }
    for (q = 0; q < QV_N_POINTS; q++)
        for (k = 0; k < 3; k++)
            point_rows[q][k] = points[q][k];
    for (c = 0; c < QV_N_CAMS; c++) {
        const zc_intrinsics in = cam_of(cams[c]);
        for (p = 0; p < QV_N_POSES; p++) {
            const zc_pose ps = pose_of(poses[p]);
            for (q = 0; q < QV_N_POINTS; q++, n++) {
                const zc_real X[3] = {f32(points[q][0]), f32(points[q][1]), f32(points[q][2])};
                zc_real x = 0, y = 0, xu = 0, yu = 0, a = 0, b = 0;
                st_obs[n] = zc_project(&in, &ps, X, &x, &y);
                st_ideal[n] = zc_project_ideal(&in, &ps, X, &xu, &yu);
                obs[2 * n] = x;
                obs[2 * n + 1] = y;
                ideal[2 * n] = xu;
                ideal[2 * n + 1] = yu;
                /* undistortion of the (float-rounded) observed point, and distortion of
                   the ideal one: the two directions of eq. 5-7 on their own */
                if (st_obs[n] == ZC_OK && zc_undistort_point(&in, f32(x), f32(y), &a, &b) != ZC_OK)
                    return 1;
                undist[2 * n] = a;
                undist[2 * n + 1] = b;
                a = b = 0;
                if (st_ideal[n] == ZC_OK && zc_distort_point(&in, f32(xu), f32(yu), &a, &b) != ZC_OK)
                    return 1;
                redist[2 * n] = a;
                redist[2 * n + 1] = b;
            }
        }
    }
    emit_table(f, "qv_cams", cams, QV_N_CAMS, 11);
    emit_table(f, "qv_poses", (const double (*)[11])pose_rows, QV_N_POSES, 6);
    emit_table(f, "qv_points", (const double (*)[11])point_rows, QV_N_POINTS, 3);
    emit_doubles(f, "qv_rot", rot, QV_N_POSES * 9);
    emit_ints(f, "qv_st_obs", st_obs, QV_N_PROJ);
    emit_ints(f, "qv_st_ideal", st_ideal, QV_N_PROJ);
    emit_doubles(f, "qv_obs", obs, 2 * QV_N_PROJ);
    emit_doubles(f, "qv_ideal", ideal, 2 * QV_N_PROJ);
    emit_doubles(f, "qv_undist", undist, 2 * QV_N_PROJ);
    emit_doubles(f, "qv_redist", redist, 2 * QV_N_PROJ);
    return 0;
}

/* Remap of the small image with lens 2, an output camera of shorter focal length and an
   ROI, 8- and 16-bit; the host's output and grid step are the expected values. */
static int remap_vectors(FILE *f)
{
    static unsigned char src8[QV_IMG_W * QV_IMG_H], out8[QV_ROI_W * QV_ROI_H];
    static uint16_t src16[QV_IMG_W * QV_IMG_H], out16[QV_ROI_W * QV_ROI_H];
    static int vals[QV_IMG_W * QV_IMG_H];
    static uint64_t work[512];
    zc_remap_config cfg;
    zc_remap plan;
    int i, j, fmt;
    for (j = 0; j < QV_IMG_H; j++)
        for (i = 0; i < QV_IMG_W; i++) {
            src8[j * QV_IMG_W + i] = (unsigned char)scene(i, j, 0);
            src16[j * QV_IMG_W + i] = (uint16_t)scene(i, j, 1);
        }
    qv_remap_config(&cfg, ZC_PIXEL_U8);
    cfg.src_cam = cam_of(cams[2]);
    cfg.dst_cam = cfg.src_cam;
    cfg.dst_cam.fx = f32(QV_DST_F);
    cfg.dst_cam.fy = f32(QV_DST_F);
    for (fmt = ZC_PIXEL_U8; fmt <= ZC_PIXEL_U16; fmt++) {
        const int n = QV_ROI_W * QV_ROI_H;
        int st;
        cfg.format = fmt;
        cfg.outside = fmt == ZC_PIXEL_U8 ? QV_OUTSIDE_U8 : QV_OUTSIDE_U16;
        st = zc_remap_init(&plan, &cfg, work, sizeof work);
        if (st != ZC_OK) {
            fprintf(stderr, "gen_vectors: zc_remap_init: %s\n", zc_status_str(st));
            return 1;
        }
        if (fmt == ZC_PIXEL_U8) {
            if (zc_remap_rows(&plan, src8, sizeof src8, QV_IMG_W, 0, QV_ROI_H, out8, sizeof out8,
                              QV_ROI_W) != ZC_OK)
                return 1;
            for (i = 0; i < n; i++)
                vals[i] = out8[i];
            emit_ints(f, "qv_remap_out_u8", vals, n);
            fprintf(f, "#define QV_REMAP_STEP_U8 %u\n", plan.step);
        } else {
            if (zc_remap_rows(&plan, src16, sizeof src16, 2 * QV_IMG_W, 0, QV_ROI_H, out16,
                              sizeof out16, 2 * QV_ROI_W) != ZC_OK)
                return 1;
            for (i = 0; i < n; i++)
                vals[i] = out16[i];
            emit_ints(f, "qv_remap_out_u16", vals, n);
            fprintf(f, "#define QV_REMAP_STEP_U16 %u\n", plan.step);
        }
    }
    for (i = 0; i < QV_IMG_W * QV_IMG_H; i++)
        vals[i] = src8[i];
    emit_ints(f, "qv_img_u8", vals, QV_IMG_W * QV_IMG_H);
    for (i = 0; i < QV_IMG_W * QV_IMG_H; i++)
        vals[i] = src16[i];
    emit_ints(f, "qv_img_u16", vals, QV_IMG_W * QV_IMG_H);
    return 0;
}

/* tables/kth-table10 (linked as C source): channel 0 (fx) at each setting, statuses of
   zc_table_eval and zc_table_lookup (the table has no x0/y0 and no image size). */
static int table_vectors(FILE *f)
{
    double val[QV_N_SETTINGS];
    int st_eval[QV_N_SETTINGS], st_lookup[QV_N_SETTINGS], i, st;
    zc_table t;
    st = zc_table_open(&t, zc_table_kth_table10, zc_table_kth_table10_size);
    if (st != ZC_OK) {
        fprintf(stderr, "gen_vectors: zc_table_open(kth-table10): %s\n", zc_status_str(st));
        return 1;
    }
    for (i = 0; i < QV_N_SETTINGS; i++) {
        zc_real v = 0;
        zc_intrinsics in;
        st_eval[i] = zc_table_eval(&t, 0, qv_settings[i][0], qv_settings[i][1], &v);
        st_lookup[i] = zc_table_lookup(&t, qv_settings[i][0], qv_settings[i][1], &in);
        val[i] = v;
        if (st_eval[i] < 0)
            return 1;
    }
    fprintf(f, "#define QV_TABLE_CHANNELS %u\n", (unsigned)t.n_channels);
    emit_doubles(f, "qv_table_fx", val, QV_N_SETTINGS);
    emit_ints(f, "qv_table_st_eval", st_eval, QV_N_SETTINGS);
    emit_ints(f, "qv_table_st_lookup", st_lookup, QV_N_SETTINGS);
    return 0;
}

int main(int argc, char **argv)
{
    FILE *f;
    if (argc != 2) {
        fprintf(stderr, "usage: gen_vectors OUT.h\n");
        return 2;
    }
    f = fopen(argv[1], "w");
    if (f == NULL) {
        perror(argv[1]);
        return 1;
    }
    fprintf(f, "/* Generated by tests/qemu/gen_vectors.c from the host's libzoomcal. */\n");
    if (model_vectors(f) != 0 || remap_vectors(f) != 0 || table_vectors(f) != 0) {
        fprintf(stderr, "gen_vectors: the host library failed on a test input\n");
        fclose(f);
        remove(argv[1]);
        return 1;
    }
    if (fclose(f) != 0) {
        perror(argv[1]);
        return 1;
    }
    return 0;
}
