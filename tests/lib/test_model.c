/*
 * Camera model (paper eq. 1-8): rotation (eq. 2), distortion (eq. 6-7), its inversion,
 * projection (eq. 3, 8) and every error path. Reference values are computed in the test
 * from the paper's formulas written out independently, or were worked out separately
 * (bisection / fixed-point iteration in Python, quoted below).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include "zoomcal/zoomcal.h"

#define DEG (M_PI / 180.0)

/* KTH-like camera: 768 x 576, r0 = 200 px; about 5 px radial and 1 px tangential
 * distortion at the corners (checked by corner_distortion_is_kth_like). */
static const zc_intrinsics kth = {
    .x0 = 384.0, .y0 = 288.0, .fx = 1000.0, .fy = 1000.0, .r0 = 200.0,
    .a1 = -2.5e-3, .a2 = 1e-5, .a3 = -2e-7, .p1 = 2e-6, .p2 = -1.5e-6, .p3 = 1e-7,
};

static zc_intrinsics pinhole(void)
{
    zc_intrinsics in = {.x0 = 384.0, .y0 = 288.0, .fx = 1000.0, .fy = 1000.0, .r0 = 200.0};
    return in;
}

/* ---- the distortion written out term by term, independently of lib ---- */
static void hand_distortion(const zc_intrinsics *in, double x, double y, double *dx, double *dy)
{
    double xt = x - in->x0, yt = y - in->y0, r2 = xt * xt + yt * yt, q = r2 / (in->r0 * in->r0);
    double radial = in->a1 * (q - 1) + in->a2 * (q * q - 1) + in->a3 * (q * q * q - 1);
    double tx = (in->p1 * (r2 + 2 * xt * xt) + 2 * in->p2 * xt * yt) * (1 + in->p3 * r2);
    double ty = (in->p2 * (r2 + 2 * yt * yt) + 2 * in->p1 * xt * yt) * (1 + in->p3 * r2);
    *dx = xt * radial + tx;
    *dy = yt * radial + ty;
}

static void mat3_mul(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            C[3 * i + j] = 0;
            for (int k = 0; k < 3; k++)
                C[3 * i + j] += A[3 * i + k] * B[3 * k + j];
        }
}

/* Eq. 2 is R = Rz(gamma) Ry(beta) Rx(alpha) with these elementary (passive) rotations. */
static void elementary_product(double a, double b, double g, double R[9])
{
    double Rx[9] = {1, 0, 0, 0, cos(a), sin(a), 0, -sin(a), cos(a)};
    double Ry[9] = {cos(b), 0, -sin(b), 0, 1, 0, sin(b), 0, cos(b)};
    double Rz[9] = {cos(g), sin(g), 0, -sin(g), cos(g), 0, 0, 0, 1};
    double T[9];
    mat3_mul(Ry, Rx, T);
    mat3_mul(Rz, T, R);
}

static const double angle_cases[][3] = {
    {0, 0, 0},       {30, 0, 0},     {0, 30, 0},    {0, 0, 30},   {10, 20, 30},
    {-45, 30, 30},   {170, -80, -170}, {29, -29, 5}, {-120, 60, 100}, {1, 89.9, -3},
};
#define N_ANGLE_CASES (sizeof angle_cases / sizeof angle_cases[0])

static void rotation_is_orthonormal_with_det_one(void **state)
{
    (void)state;
    for (size_t c = 0; c < N_ANGLE_CASES; c++) {
        zc_pose p = {0, 0, 0, angle_cases[c][0] * DEG, angle_cases[c][1] * DEG, angle_cases[c][2] * DEG};
        zc_real R[9];
        assert_int_equal(zc_rotation(&p, R), ZC_OK);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double dot = 0;
                for (int k = 0; k < 3; k++)
                    dot += R[3 * i + k] * R[3 * j + k];
                assert_true(fabs(dot - (i == j)) < 1e-14);
            }
        double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
        assert_true(fabs(det - 1) < 1e-14);
    }
}

static void rotation_entries_follow_eq2(void **state)
{
    (void)state;
    /* Single-axis cases written out from eq. 2. */
    zc_real R[9];
    double s = sin(30 * DEG), c = cos(30 * DEG);
    zc_pose pa = {0, 0, 0, 30 * DEG, 0, 0};
    const double Ra[9] = {1, 0, 0, 0, c, s, 0, -s, c};
    zc_pose pb = {0, 0, 0, 0, 30 * DEG, 0};
    const double Rb[9] = {c, 0, -s, 0, 1, 0, s, 0, c};
    zc_pose pg = {0, 0, 0, 0, 0, 30 * DEG};
    const double Rg[9] = {c, s, 0, -s, c, 0, 0, 0, 1};
    assert_int_equal(zc_rotation(&pa, R), ZC_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(R[i] - Ra[i]) < 1e-15);
    assert_int_equal(zc_rotation(&pb, R), ZC_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(R[i] - Rb[i]) < 1e-15);
    assert_int_equal(zc_rotation(&pg, R), ZC_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(R[i] - Rg[i]) < 1e-15);
    /* General angles: eq. 2 equals Rz(g) Ry(b) Rx(a). */
    for (size_t k = 0; k < N_ANGLE_CASES; k++) {
        double a = angle_cases[k][0] * DEG, b = angle_cases[k][1] * DEG, g = angle_cases[k][2] * DEG;
        zc_pose p = {0, 0, 0, a, b, g};
        double E[9];
        elementary_product(a, b, g, E);
        assert_int_equal(zc_rotation(&p, R), ZC_OK);
        for (int i = 0; i < 9; i++)
            assert_true(fabs(R[i] - E[i]) < 1e-15);
        /* The three entries that define the angles (docs/model.md). */
        assert_true(fabs(R[6] - sin(b)) < 1e-15);
        assert_true(fabs(R[7] + cos(b) * sin(a)) < 1e-15);
        assert_true(fabs(R[3] + sin(g) * cos(b)) < 1e-15);
    }
}

static void rotation_angles_round_trip(void **state)
{
    (void)state;
    for (size_t c = 0; c < N_ANGLE_CASES; c++) {
        zc_pose p = {0, 0, 0, angle_cases[c][0] * DEG, angle_cases[c][1] * DEG, angle_cases[c][2] * DEG};
        zc_real R[9], a, b, g;
        assert_int_equal(zc_rotation(&p, R), ZC_OK);
        assert_int_equal(zc_rotation_angles(R, &a, &b, &g), ZC_OK);
        assert_true(fabs(a - p.alpha) < 1e-9);
        assert_true(fabs(b - p.beta) < 1e-9);
        assert_true(fabs(g - p.gamma) < 1e-9);
    }
    /* Gimbal lock, beta = 90 deg: only alpha + gamma is defined; R must be reproduced. */
    zc_pose lock = {0, 0, 0, 20 * DEG, 90 * DEG, 15 * DEG};
    zc_real R[9], R2[9], a, b, g;
    assert_int_equal(zc_rotation(&lock, R), ZC_OK);
    assert_int_equal(zc_rotation_angles(R, &a, &b, &g), ZC_OK);
    assert_true(fabs(b - 90 * DEG) < 1e-7);
    zc_pose back = {0, 0, 0, a, b, g};
    assert_int_equal(zc_rotation(&back, R2), ZC_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(R[i] - R2[i]) < 1e-7);
}

static void corner_distortion_is_kth_like(void **state)
{
    (void)state;
    zc_real d[2];
    assert_int_equal(zc_distortion(&kth, 0, 0, d, NULL), ZC_OK);
    double mag = hypot(d[0], d[1]);
    assert_true(mag > 3.0 && mag < 10.0); /* several pixels at the corner */
    zc_intrinsics tang = kth;
    tang.a1 = tang.a2 = tang.a3 = 0;
    assert_int_equal(zc_distortion(&tang, 0, 0, d, NULL), ZC_OK);
    mag = hypot(d[0], d[1]);
    assert_true(mag > 0.5 && mag < 2.0); /* about a pixel of decentring */
}

static void distortion_matches_eq6_eq7_and_its_jacobian(void **state)
{
    (void)state;
    const double pts[][2] = {{0, 0}, {767, 575}, {100, 500}, {384, 288}, {600, 20}, {584, 288}};
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        zc_real d[2], J[4];
        double hx, hy;
        assert_int_equal(zc_distortion(&kth, pts[k][0], pts[k][1], d, J), ZC_OK);
        hand_distortion(&kth, pts[k][0], pts[k][1], &hx, &hy);
        assert_true(fabs(d[0] - hx) < 1e-12 && fabs(d[1] - hy) < 1e-12);
        /* Jacobian against central differences (h = 1e-4 px; error O(h^2 d''') << 1e-7). */
        const double h = 1e-4;
        double xp, yp, xm, ym;
        hand_distortion(&kth, pts[k][0] + h, pts[k][1], &xp, &yp);
        hand_distortion(&kth, pts[k][0] - h, pts[k][1], &xm, &ym);
        assert_true(fabs(J[0] - (xp - xm) / (2 * h)) < 1e-7);
        assert_true(fabs(J[2] - (yp - ym) / (2 * h)) < 1e-7);
        hand_distortion(&kth, pts[k][0], pts[k][1] + h, &xp, &yp);
        hand_distortion(&kth, pts[k][0], pts[k][1] - h, &xm, &ym);
        assert_true(fabs(J[1] - (xp - xm) / (2 * h)) < 1e-7);
        assert_true(fabs(J[3] - (yp - ym) / (2 * h)) < 1e-7);
    }
    /* Radial distortion vanishes on the circle r = r0 (eq. 7). */
    zc_intrinsics radial = kth;
    radial.p1 = radial.p2 = radial.p3 = 0;
    zc_real d[2];
    assert_int_equal(zc_distortion(&radial, 384 + 120, 288 + 160, d, NULL), ZC_OK);
    assert_true(fabs(d[0]) < 1e-13 && fabs(d[1]) < 1e-13);
}

static void undistort_after_distort_is_identity_over_the_image(void **state)
{
    (void)state;
    double worst_a = 0, worst_b = 0;
    for (int j = 0; j < 576; j += 4)
        for (int i = 0; i < 768; i += 4) {
            zc_real x, y, u, v;
            /* ideal -> observed -> ideal */
            assert_int_equal(zc_distort_point(&kth, i, j, &x, &y), ZC_OK);
            assert_int_equal(zc_undistort_point(&kth, x, y, &u, &v), ZC_OK);
            worst_a = fmax(worst_a, fmax(fabs(u - i), fabs(v - j)));
            /* observed -> ideal -> observed */
            assert_int_equal(zc_undistort_point(&kth, i, j, &u, &v), ZC_OK);
            assert_int_equal(zc_distort_point(&kth, u, v, &x, &y), ZC_OK);
            worst_b = fmax(worst_b, fmax(fabs(x - i), fabs(y - j)));
        }
    print_message("round trip worst error: %.3g px (ideal first), %.3g px (observed first)\n",
                  worst_a, worst_b);
    assert_true(worst_a < 1e-9);
    assert_true(worst_b < 1e-9);
}

static void project_pinhole_by_hand(void **state)
{
    (void)state;
    zc_intrinsics in = pinhole();
    zc_real x, y;
    const zc_real X[3] = {100, 50, 0};
    /* Camera at (0,0,1000) looking down -Z at the XY plane: N = (100, 50, -1000). */
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    assert_int_equal(zc_project(&in, &p, X, &x, &y), ZC_OK);
    assert_true(fabs(x - 484.0) < 1e-12 && fabs(y - 338.0) < 1e-12);
    /* gamma = 90 deg: N = (50, -100, -1000). */
    p.gamma = 90 * DEG;
    assert_int_equal(zc_project(&in, &p, X, &x, &y), ZC_OK);
    assert_true(fabs(x - 434.0) < 1e-9 && fabs(y - 188.0) < 1e-9);
    /* alpha = 180 deg from below: R = diag(1,-1,-1), T = (0,0,-1000): N = (100, -50, -1000). */
    zc_pose q = {0, 0, -1000, 180 * DEG, 0, 0};
    assert_int_equal(zc_project(&in, &q, X, &x, &y), ZC_OK);
    assert_true(fabs(x - 484.0) < 1e-9 && fabs(y - 238.0) < 1e-9);
    /* fx != fy scales each axis alone; the ideal projection agrees without distortion. */
    in.fx = 1200;
    in.fy = 900;
    zc_pose r = {0, 0, 1000, 0, 0, 0};
    zc_real u, v;
    assert_int_equal(zc_project(&in, &r, X, &x, &y), ZC_OK);
    assert_int_equal(zc_project_ideal(&in, &r, X, &u, &v), ZC_OK);
    assert_true(fabs(x - 504.0) < 1e-12 && fabs(y - 333.0) < 1e-12);
    assert_true(u == x && v == y);
    /* Camera centre shifted: T = (100, 50, 1000) puts X on the optical axis. */
    r.tx = 100;
    r.ty = 50;
    assert_int_equal(zc_project(&in, &r, X, &x, &y), ZC_OK);
    assert_true(fabs(x - 384.0) < 1e-12 && fabs(y - 288.0) < 1e-12);
}

static void project_radial_term_alone(void **state)
{
    (void)state;
    zc_intrinsics in = pinhole();
    in.a1 = -2.5e-3;
    zc_real x, y;
    const zc_real X[3] = {100, 0, 0};
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    assert_int_equal(zc_project(&in, &p, X, &x, &y), ZC_OK);
    /* Ideal x~ = 100 px; observed solves t (1 - a1 (t^2/r0^2 - 1)) = 100, by bisection in
     * Python: t = 100.18761659996244. */
    assert_true(fabs(x - 484.18761659996244) < 1e-9);
    assert_true(fabs(y - 288.0) < 1e-12);
    /* A point on the zero-distortion circle is not moved. */
    const zc_real X0[3] = {200, 0, 0};
    assert_int_equal(zc_project(&in, &p, X0, &x, &y), ZC_OK);
    assert_true(fabs(x - 584.0) < 1e-9);
}

static void project_tangential_terms_alone(void **state)
{
    (void)state;
    zc_intrinsics in = pinhole();
    in.p1 = 2e-6;
    in.p2 = -1.5e-6;
    zc_real x, y;
    const zc_real X[3] = {100, 50, 0};
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    assert_int_equal(zc_project(&in, &p, X, &x, &y), ZC_OK);
    /* Fixed-point iteration in Python of x = u + d_t(x): (484.0500531973764, 337.99374530222883). */
    assert_true(fabs(x - 484.0500531973764) < 1e-9);
    assert_true(fabs(y - 337.99374530222883) < 1e-9);
    /* The forward relation holds with the distortion written out by hand. */
    double dx, dy;
    hand_distortion(&in, x, y, &dx, &dy);
    assert_true(fabs(x - dx - 484.0) < 1e-9 && fabs(y - dy - 338.0) < 1e-9);
}

static void p3_scales_the_tangential_term_only(void **state)
{
    (void)state;
    zc_intrinsics in = pinhole();
    zc_real d0[2], d1[2];
    const double x = 700, y = 500, r2 = 316.0 * 316.0 + 212.0 * 212.0;
    in.p3 = 1e-6; /* alone: no decentring, so no effect */
    assert_int_equal(zc_distortion(&in, x, y, d0, NULL), ZC_OK);
    assert_true(d0[0] == 0 && d0[1] == 0);
    in.p3 = 0;
    in.p1 = 2e-6;
    in.p2 = 1e-6;
    assert_int_equal(zc_distortion(&in, x, y, d0, NULL), ZC_OK);
    in.p3 = 1e-6;
    assert_int_equal(zc_distortion(&in, x, y, d1, NULL), ZC_OK);
    assert_true(fabs(d1[0] - d0[0] * (1 + 1e-6 * r2)) < 1e-12);
    assert_true(fabs(d1[1] - d0[1] * (1 + 1e-6 * r2)) < 1e-12);
    /* And through the projection: the observed point satisfies x - d(x) = ideal. */
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    const zc_real X[3] = {316, 212, 0};
    zc_real ox, oy;
    double dx, dy;
    assert_int_equal(zc_project(&in, &p, X, &ox, &oy), ZC_OK);
    hand_distortion(&in, ox, oy, &dx, &dy);
    assert_true(fabs(ox - dx - 700) < 1e-9 && fabs(oy - dy - 500) < 1e-9);
}

static void projection_inverts_through_undistortion(void **state)
{
    (void)state;
    /* A tilted view of a 3-D grid: undistorting each observed point gives the pinhole image. */
    zc_pose p = {120, -80, 900, -20 * DEG, 15 * DEG, 5 * DEG};
    for (int i = -2; i <= 2; i++)
        for (int j = -2; j <= 2; j++)
            for (int k = 0; k < 3; k++) {
                zc_real X[3] = {i * 60.0, j * 60.0, k * 50.0}, x, y, u, v, iu, iv;
                assert_int_equal(zc_project(&kth, &p, X, &x, &y), ZC_OK);
                assert_int_equal(zc_undistort_point(&kth, x, y, &u, &v), ZC_OK);
                assert_int_equal(zc_project_ideal(&kth, &p, X, &iu, &iv), ZC_OK);
                assert_true(fabs(u - iu) < 1e-9 && fabs(v - iv) < 1e-9);
            }
}

static void batch_forms_equal_single_calls(void **state)
{
    (void)state;
    zc_real xy[8] = {0, 0, 767, 575, 400, 300, 10, 560}, out[8], back[8];
    assert_int_equal(zc_undistort_points(&kth, xy, out, 4, NULL), ZC_OK);
    for (int i = 0; i < 4; i++) {
        zc_real u, v;
        assert_int_equal(zc_undistort_point(&kth, xy[2 * i], xy[2 * i + 1], &u, &v), ZC_OK);
        assert_true(out[2 * i] == u && out[2 * i + 1] == v);
    }
    assert_int_equal(zc_distort_points(&kth, out, back, 4, NULL), ZC_OK);
    for (int i = 0; i < 8; i++)
        assert_true(fabs(back[i] - xy[i]) < 1e-9);
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    zc_real XYZ[9] = {100, 50, 0, -100, 20, 10, 0, 0, 0}, pr[6];
    assert_int_equal(zc_project_points(&kth, &p, XYZ, pr, 3, NULL), ZC_OK);
    for (int i = 0; i < 3; i++) {
        zc_real x, y;
        assert_int_equal(zc_project(&kth, &p, XYZ + 3 * i, &x, &y), ZC_OK);
        assert_true(fabs(pr[2 * i] - x) < 1e-9 && fabs(pr[2 * i + 1] - y) < 1e-9);
    }
    /* Undistortion in place is allowed. */
    zc_real inplace[8];
    for (int i = 0; i < 8; i++)
        inplace[i] = xy[i];
    assert_int_equal(zc_undistort_points(&kth, inplace, inplace, 4, NULL), ZC_OK);
    for (int i = 0; i < 8; i++)
        assert_true(inplace[i] == out[i]);
}

static void batch_forms_stop_at_the_first_bad_point(void **state)
{
    (void)state;
    zc_real xy[6] = {10, 10, NAN, 5, 20, 20}, out[6] = {-1, -1, -1, -1, -1, -1};
    size_t bad = 99;
    assert_int_equal(zc_undistort_points(&kth, xy, out, 3, &bad), ZC_ERR_INVAL);
    assert_int_equal(bad, 1);
    assert_true(out[0] != -1 && out[2] == -1 && out[4] == -1);
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    zc_real XYZ[6] = {0, 0, 0, 0, 0, 2000}, pr[4] = {-1, -1, -1, -1};
    assert_int_equal(zc_project_points(&kth, &p, XYZ, pr, 2, &bad), ZC_ERR_BEHIND);
    assert_int_equal(bad, 1);
    assert_true(pr[2] == -1 && pr[3] == -1);
    assert_int_equal(zc_project_points(&kth, &p, NULL, pr, 2, &bad), ZC_ERR_INVAL);
    assert_int_equal(zc_undistort_points(&kth, NULL, NULL, 0, NULL), ZC_OK);
}

static void batch_blocks_fall_back_and_report_the_right_index(void **state)
{
    (void)state;
    /* 4-point blocks take the lockstep path; a bad point inside a block must still be
     * reported at its own index with every earlier output written. */
    zc_intrinsics fold = pinhole();
    fold.a1 = 0.5; /* no pre-image beyond 200 px from the centre (see the NOCONV test) */
    zc_real xy[16], out[16], ref[16];
    for (int i = 0; i < 8; i++) {
        xy[2 * i] = 384 + 20 * i;
        xy[2 * i + 1] = 288 + 5 * i;
    }
    xy[2 * 6] = 384 + 300; /* point 6 has no inverse */
    for (int i = 0; i < 16; i++)
        out[i] = -1;
    size_t bad = 99;
    assert_int_equal(zc_distort_points(&fold, xy, out, 8, &bad), ZC_ERR_NOCONV);
    assert_int_equal(bad, 6);
    for (int i = 0; i < 6; i++) {
        assert_int_equal(zc_distort_point(&fold, xy[2 * i], xy[2 * i + 1], &ref[2 * i], &ref[2 * i + 1]), ZC_OK);
        assert_true(fabs(out[2 * i] - ref[2 * i]) < 1e-9 && fabs(out[2 * i + 1] - ref[2 * i + 1]) < 1e-9);
    }
    assert_true(out[12] == -1 && out[13] == -1 && out[14] == -1);
    /* Projection: point 5 behind the camera, inside the second block. */
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    zc_real XYZ[24];
    for (int i = 0; i < 8; i++) {
        XYZ[3 * i] = 10.0 * i;
        XYZ[3 * i + 1] = -5.0 * i;
        XYZ[3 * i + 2] = 0;
    }
    XYZ[3 * 5 + 2] = 1200;
    for (int i = 0; i < 16; i++)
        out[i] = -1;
    assert_int_equal(zc_project_points(&kth, &p, XYZ, out, 8, &bad), ZC_ERR_BEHIND);
    assert_int_equal(bad, 5);
    assert_true(out[8] != -1 && out[10] == -1);
    /* Undistortion: an infinity at index 4 starts the second block. */
    for (int i = 0; i < 8; i++) {
        xy[2 * i] = 10 + 90 * i;
        xy[2 * i + 1] = 500 - 60 * i;
    }
    xy[9] = INFINITY;
    for (int i = 0; i < 16; i++)
        out[i] = -1;
    assert_int_equal(zc_undistort_points(&kth, xy, out, 8, &bad), ZC_ERR_INVAL);
    assert_int_equal(bad, 4);
    assert_true(out[6] != -1 && out[8] == -1);
}

static void batch_projection_over_an_image_matches_single_calls(void **state)
{
    (void)state;
    /* 1000 points (250 blocks) over a tilted 3-D grid: batch and single agree to 1e-9 px. */
    enum { N = 1000 };
    static zc_real XYZ[3 * N], out[2 * N];
    zc_pose p = {120, -80, 900, -20 * DEG, 15 * DEG, 5 * DEG};
    for (int i = 0; i < N; i++) {
        XYZ[3 * i] = (i % 10) * 30.0 - 150;
        XYZ[3 * i + 1] = ((i / 10) % 10) * 30.0 - 150;
        XYZ[3 * i + 2] = (i / 100) * 15.0;
    }
    assert_int_equal(zc_project_points(&kth, &p, XYZ, out, N, NULL), ZC_OK);
    double worst = 0;
    for (int i = 0; i < N; i++) {
        zc_real x, y;
        assert_int_equal(zc_project(&kth, &p, XYZ + 3 * i, &x, &y), ZC_OK);
        worst = fmax(worst, fmax(fabs(out[2 * i] - x), fabs(out[2 * i + 1] - y)));
    }
    assert_true(worst < 1e-9);
}

static void invalid_intrinsics_are_refused(void **state)
{
    (void)state;
    zc_real x = -7, y = -7;
    zc_intrinsics bad[8];
    for (int i = 0; i < 8; i++)
        bad[i] = kth;
    bad[0].r0 = 0;
    bad[1].r0 = -200;
    bad[2].fx = 0;
    bad[3].fy = -1;
    bad[4].fx = INFINITY;
    bad[5].a2 = NAN;
    bad[6].x0 = -INFINITY;
    bad[7].p3 = NAN;
    for (int i = 0; i < 8; i++) {
        assert_int_equal(zc_intrinsics_check(&bad[i]), ZC_ERR_INVAL);
        assert_int_equal(zc_undistort_point(&bad[i], 1, 2, &x, &y), ZC_ERR_INVAL);
        assert_int_equal(zc_distort_point(&bad[i], 1, 2, &x, &y), ZC_ERR_INVAL);
        zc_pose p = {0, 0, 1000, 0, 0, 0};
        const zc_real X[3] = {0, 0, 0};
        assert_int_equal(zc_project(&bad[i], &p, X, &x, &y), ZC_ERR_INVAL);
    }
    assert_true(x == -7 && y == -7);
    assert_int_equal(zc_intrinsics_check(NULL), ZC_ERR_INVAL);
    assert_int_equal(zc_intrinsics_check(&kth), ZC_OK);
}

static void non_finite_and_null_inputs_are_refused(void **state)
{
    (void)state;
    zc_real x = -7, y = -7, R[9] = {0}, d[2] = {-7, -7};
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    const zc_real X[3] = {0, 0, 0}, Xnan[3] = {0, NAN, 0};
    assert_int_equal(zc_undistort_point(&kth, NAN, 2, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_undistort_point(&kth, 1, INFINITY, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_distort_point(&kth, NAN, 2, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_distort_point(&kth, 1, -INFINITY, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_undistort_point(NULL, 1, 2, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_undistort_point(&kth, 1, 2, NULL, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_distort_point(&kth, 1, 2, &x, NULL), ZC_ERR_INVAL);
    assert_int_equal(zc_distortion(&kth, NAN, 0, d, NULL), ZC_ERR_INVAL);
    assert_int_equal(zc_distortion(&kth, 0, 0, NULL, NULL), ZC_ERR_INVAL);
    assert_int_equal(zc_project(&kth, &p, Xnan, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_project(&kth, NULL, X, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_project(&kth, &p, NULL, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_project(&kth, &p, X, NULL, &y), ZC_ERR_INVAL);
    p.beta = NAN;
    assert_int_equal(zc_project(&kth, &p, X, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_rotation(&p, R), ZC_ERR_INVAL);
    p.beta = 0;
    p.tz = INFINITY;
    assert_int_equal(zc_project(&kth, &p, X, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zc_rotation(NULL, R), ZC_ERR_INVAL);
    R[4] = NAN;
    zc_real a = -7, b = -7, g = -7;
    assert_int_equal(zc_rotation_angles(R, &a, &b, &g), ZC_ERR_INVAL);
    assert_int_equal(zc_rotation_angles(NULL, &a, &b, &g), ZC_ERR_INVAL);
    /* Overflow far outside any image is an error, not an infinity. */
    assert_int_equal(zc_undistort_point(&kth, 1e80, 1e80, &x, &y), ZC_ERR_INVAL);
    assert_true(x == -7 && y == -7 && a == -7 && d[0] == -7);
}

static void points_on_or_behind_the_camera_plane_are_refused(void **state)
{
    (void)state;
    zc_real x = -7, y = -7;
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    const zc_real behind[3] = {0, 0, 1500}, on_plane[3] = {300, 10, 1000};
    assert_int_equal(zc_project(&kth, &p, behind, &x, &y), ZC_ERR_BEHIND);
    assert_int_equal(zc_project(&kth, &p, on_plane, &x, &y), ZC_ERR_BEHIND);
    assert_int_equal(zc_project_ideal(&kth, &p, on_plane, &x, &y), ZC_ERR_BEHIND);
    assert_true(x == -7 && y == -7);
}

static void non_invertible_distortion_reports_noconv(void **state)
{
    (void)state;
    /* a1 = +0.5: ideal radius u(t) = t (1.5 - 0.5 t^2/r0^2) peaks at u = r0 = 200 for t = r0,
     * so an ideal point at 300 px has no observed pre-image. */
    zc_intrinsics in = pinhole();
    in.a1 = 0.5;
    zc_real x = -7, y = -7;
    assert_int_equal(zc_distort_point(&in, 384 + 300, 288, &x, &y), ZC_ERR_NOCONV);
    assert_true(x == -7 && y == -7);
    zc_pose p = {0, 0, 1000, 0, 0, 0};
    const zc_real X[3] = {300, 0, 0};
    assert_int_equal(zc_project(&in, &p, X, &x, &y), ZC_ERR_NOCONV);
    /* Inside the fold it still inverts. */
    assert_int_equal(zc_distort_point(&in, 384 + 100, 288, &x, &y), ZC_OK);
    assert_true(x - 384 < 200);
}

static void status_strings_exist(void **state)
{
    (void)state;
    assert_string_equal(zc_status_str(ZC_OK), "ok");
    assert_non_null(zc_status_str(ZC_ERR_NOCONV));
    assert_non_null(zc_status_str(-999));
    assert_non_null(zc_status_str(999));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rotation_is_orthonormal_with_det_one),
        cmocka_unit_test(rotation_entries_follow_eq2),
        cmocka_unit_test(rotation_angles_round_trip),
        cmocka_unit_test(corner_distortion_is_kth_like),
        cmocka_unit_test(distortion_matches_eq6_eq7_and_its_jacobian),
        cmocka_unit_test(undistort_after_distort_is_identity_over_the_image),
        cmocka_unit_test(project_pinhole_by_hand),
        cmocka_unit_test(project_radial_term_alone),
        cmocka_unit_test(project_tangential_terms_alone),
        cmocka_unit_test(p3_scales_the_tangential_term_only),
        cmocka_unit_test(projection_inverts_through_undistortion),
        cmocka_unit_test(batch_forms_equal_single_calls),
        cmocka_unit_test(batch_forms_stop_at_the_first_bad_point),
        cmocka_unit_test(batch_blocks_fall_back_and_report_the_right_index),
        cmocka_unit_test(batch_projection_over_an_image_matches_single_calls),
        cmocka_unit_test(invalid_intrinsics_are_refused),
        cmocka_unit_test(non_finite_and_null_inputs_are_refused),
        cmocka_unit_test(points_on_or_behind_the_camera_plane_are_refused),
        cmocka_unit_test(non_invertible_distortion_reports_noconv),
        cmocka_unit_test(status_strings_exist),
    };
    return cmocka_run_group_tests_name("lib/model", tests, NULL, NULL);
}
