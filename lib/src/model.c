/*
 * Camera model of Li & Lavest (1995), eq. 1-8. See zoomcal/model.h for the contract.
 */
#include "zoomcal/model.h"
#include "zc_math.h"

/*
 * Batch configuration. The batch forms treat ZC_BLOCK points in lockstep so the FPU pipelines
 * and SIMD lanes have independent work where one point would wait on its own results. On
 * 32-bit ARM (the Cortex-M4F has neither double precision nor SIMD) lockstep only costs code,
 * so ZC_BLOCK is 0 there and the batches take the per-point path. With GCC on x86-64 the batch
 * kernels are compiled twice, for the baseline ISA and for AVX2, and chosen at run time
 * (ZC_DISPATCH); both give identical results: AVX2 alone has no FMA, and -std=c99 does not
 * contract a * b + c.
 */
#ifndef ZC_BLOCK
#if defined(__arm__) || defined(__thumb__)
#define ZC_BLOCK 0
#else
#define ZC_BLOCK 8
#endif
#endif
#if ZC_BLOCK > 0 && defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(ZC_NO_DISPATCH)
#define ZC_DISPATCH 1
/* Hot helpers are inlined into each ISA's copy of the kernels. */
#define ZC_HOT static inline __attribute__((always_inline))
#else
#define ZC_HOT static inline
#endif

int zc_intrinsics_check(const zc_intrinsics *in)
{
    if (in == NULL)
        return ZC_ERR_INVAL;
    if (!ZC_FINITE(in->x0) || !ZC_FINITE(in->y0) || !ZC_FINITE(in->fx) || !ZC_FINITE(in->fy) ||
        !ZC_FINITE(in->r0) || !ZC_FINITE(in->a1) || !ZC_FINITE(in->a2) || !ZC_FINITE(in->a3) ||
        !ZC_FINITE(in->p1) || !ZC_FINITE(in->p2) || !ZC_FINITE(in->p3))
        return ZC_ERR_INVAL;
    if (!(in->fx > 0) || !(in->fy > 0) || !(in->r0 > 0))
        return ZC_ERR_INVAL;
    return ZC_OK;
}

static int pose_finite(const zc_pose *p)
{
    return ZC_FINITE(p->tx) && ZC_FINITE(p->ty) && ZC_FINITE(p->tz) && ZC_FINITE(p->alpha) &&
           ZC_FINITE(p->beta) && ZC_FINITE(p->gamma);
}

/* Eq. 2 of the paper, row-major. */
static void rotation_of(const zc_pose *pose, zc_real R[9])
{
    const zc_real ca = ZC_COS(pose->alpha), sa = ZC_SIN(pose->alpha);
    const zc_real cb = ZC_COS(pose->beta), sb = ZC_SIN(pose->beta);
    const zc_real cg = ZC_COS(pose->gamma), sg = ZC_SIN(pose->gamma);
    R[0] = cg * cb;
    R[1] = sg * ca + cg * sb * sa;
    R[2] = sg * sa - cg * sb * ca;
    R[3] = -sg * cb;
    R[4] = cg * ca - sg * sb * sa;
    R[5] = cg * sa + sg * sb * ca;
    R[6] = sb;
    R[7] = -cb * sa;
    R[8] = cb * ca;
}

int zc_rotation(const zc_pose *pose, zc_real R[9])
{
    if (pose == NULL || R == NULL)
        return ZC_ERR_INVAL;
    if (!ZC_FINITE(pose->alpha) || !ZC_FINITE(pose->beta) || !ZC_FINITE(pose->gamma))
        return ZC_ERR_INVAL;
    rotation_of(pose, R);
    return ZC_OK;
}

int zc_rotation_angles(const zc_real R[9], zc_real *alpha, zc_real *beta, zc_real *gamma)
{
    int i;
    zc_real cb, a, b, g;
    if (R == NULL || alpha == NULL || beta == NULL || gamma == NULL)
        return ZC_ERR_INVAL;
    for (i = 0; i < 9; i++)
        if (!ZC_FINITE(R[i]))
            return ZC_ERR_INVAL;
    /* cos(beta) >= 0 from the first column; atan2 keeps full accuracy near +-90 deg. */
    cb = ZC_SQRT(R[0] * R[0] + R[3] * R[3]);
    b = ZC_ATAN2(R[6], cb);
    if (cb > 16 * ZC_EPS) {
        a = ZC_ATAN2(-R[7], R[8]); /* tan(alpha) = -r32 / r33 */
        g = ZC_ATAN2(-R[3], R[0]); /* tan(gamma) = -r21 / r11 */
    } else {
        /* Gimbal lock: only alpha +- gamma is defined. With gamma = 0, r22 = ca, r23 = sa. */
        g = 0;
        a = ZC_ATAN2(R[5], R[4]);
    }
    *alpha = a;
    *beta = b;
    *gamma = g;
    return ZC_OK;
}

/* Distortion coefficients prepared once per call: no division in the per-point work. */
typedef struct dist_coefs {
    zc_real x0, y0, a1, a2, a3, asum, inv_r02, p1, p2, p3;
    zc_real q_limit; /* the radial fold: no observed point has q >= q_limit (see below) */
} dist_coefs;

/*
 * The radial fold. Along a ray from the principal point the ideal radius is
 * u(t) = t (1 - B(q)), q = t^2/r0^2, with du/dt = P(q) = 1 + asum - 3 a1 q - 5 a2 q^2 - 7 a3 q^3.
 * Observed points are physical only on the central branch, where P > 0 from the centre out
 * to them; beyond the first zero of P the image folds over, and a second branch further out
 * (e.g. a3 < 0) solves x - d(x) = xu too but is not an image of anything.
 */
ZC_HOT zc_real fold_poly(const dist_coefs *c, zc_real q)
{
    return 1 + c->asum - q * (3 * c->a1 + q * (5 * c->a2 + q * 7 * c->a3));
}

/*
 * q_limit: 0 when P(0) <= 0; else the smallest critical point of P in (0, inf) at which
 * P <= 0, or +inf (stored as the largest finite value). P has at most two critical points
 * (roots of P' = -3 a1 - 10 a2 q - 21 a3 q^2), so P > 0 on [0, q] exactly when P(q) > 0 and
 * q < q_limit.
 */
static zc_real fold_limit(const dist_coefs *c)
{
    zc_real crit[2], lim;
    int n = 0, i;
    const zc_real A = 21 * c->a3, B = 10 * c->a2, C = 3 * c->a1;
#ifdef ZC_REAL_FLOAT
    lim = FLT_MAX;
#else
    lim = DBL_MAX;
#endif
    if (A != 0) {
        const zc_real disc = B * B - 4 * A * C;
        if (disc >= 0) {
            /* Stable roots of A q^2 + B q + C. */
            const zc_real h = -(B + (B >= 0 ? ZC_SQRT(disc) : -ZC_SQRT(disc))) / 2;
            crit[n++] = h / A;
            if (h != 0)
                crit[n++] = C / h;
        }
    } else if (B != 0) {
        crit[n++] = -C / B;
    }
    if (!(fold_poly(c, 0) > 0))
        return 0; /* folded at the centre already: no observed point is inside */
    for (i = 0; i < n; i++)
        if (ZC_FINITE(crit[i]) && crit[i] > 0 && crit[i] < lim && !(fold_poly(c, crit[i]) > 0))
            lim = crit[i];
    return lim;
}

/* Is an observed point (offset xt, yt from the principal point) inside the radial fold? */
ZC_HOT int inside_fold(const dist_coefs *c, zc_real xt, zc_real yt)
{
    const zc_real q = (xt * xt + yt * yt) * c->inv_r02;
    return (q < c->q_limit) & (fold_poly(c, q) > 0); /* & : no branch, so blocks vectorize */
}

static void prepare(const zc_intrinsics *in, dist_coefs *c)
{
    c->x0 = in->x0;
    c->y0 = in->y0;
    c->a1 = in->a1;
    c->a2 = in->a2;
    c->a3 = in->a3;
    c->asum = in->a1 + in->a2 + in->a3;
    c->inv_r02 = 1 / (in->r0 * in->r0);
    c->p1 = in->p1;
    c->p2 = in->p2;
    c->p3 = in->p3;
    c->q_limit = fold_limit(c);
}

/*
 * Eq. 6-7 and, if J is not NULL, the Jacobian with respect to the observed point; inputs
 * already validated. Written so the compiler shares the common terms:
 *   d = x~ B(q) + t P,  B = a1 (q-1) + a2 (q^2-1) + a3 (q^3-1),  t = 1 + p3 r^2,
 *   J = B I + (2 B'(q) / r0^2) x~ x~' + t dP + 2 p3 P x~'.
 */
ZC_HOT void distortion_of(const dist_coefs *in, zc_real x, zc_real y, zc_real d[2],
                                 zc_real J[4])
{
    const zc_real xt = x - in->x0, yt = y - in->y0;
    const zc_real xx = xt * xt, yy = yt * yt, xy = xt * yt;
    const zc_real r2 = xx + yy;
    const zc_real q = r2 * in->inv_r02;
    const zc_real bracket = q * (in->a1 + q * (in->a2 + q * in->a3)) - in->asum;
    const zc_real t = 1 + in->p3 * r2;
    const zc_real px = in->p1 * (r2 + 2 * xx) + 2 * in->p2 * xy;
    const zc_real py = in->p2 * (r2 + 2 * yy) + 2 * in->p1 * xy;
    d[0] = xt * bracket + px * t;
    d[1] = yt * bracket + py * t;
    if (J != NULL) {
        const zc_real g = (in->a1 + q * (2 * in->a2 + 3 * in->a3 * q)) * 2 * in->inv_r02;
        const zc_real h = 2 * in->p3;
        const zc_real s = 2 * (in->p1 * yt + in->p2 * xt) * t; /* t times dP's off-diagonal */
        const zc_real hx = h * px, hy = h * py, gxy = g * xy;
        J[0] = bracket + g * xx + (6 * in->p1 * xt + 2 * in->p2 * yt) * t + hx * xt;
        J[1] = gxy + s + hx * yt;
        J[2] = gxy + s + hy * xt;
        J[3] = bracket + g * yy + (6 * in->p2 * yt + 2 * in->p1 * xt) * t + hy * yt;
    }
}

int zc_distortion(const zc_intrinsics *in, zc_real x, zc_real y, zc_real d[2], zc_real J[4])
{
    zc_real dd[2], jj[4];
    int i;
    dist_coefs c;
    if (d == NULL || zc_intrinsics_check(in) != ZC_OK || !ZC_FINITE(x) || !ZC_FINITE(y))
        return ZC_ERR_INVAL;
    prepare(in, &c);
    distortion_of(&c, x, y, dd, jj);
    if (!ZC_FINITE(dd[0]) || !ZC_FINITE(dd[1]))
        return ZC_ERR_INVAL;
    for (i = 0; i < 4; i++)
        if (!ZC_FINITE(jj[i]))
            return ZC_ERR_INVAL;
    d[0] = dd[0];
    d[1] = dd[1];
    if (J != NULL)
        for (i = 0; i < 4; i++)
            J[i] = jj[i];
    return ZC_OK;
}

/* Closed-form undistortion of one point; intrinsics already validated. */
static inline int undistort_one(const dist_coefs *in, zc_real x, zc_real y, zc_real *xu, zc_real *yu)
{
    zc_real d[2], u, v;
    /* A non-finite input always gives a non-finite result, so one check covers both. */
    distortion_of(in, x, y, d, NULL);
    u = x - d[0];
    v = y - d[1];
    if (!ZC_FINITE(u) || !ZC_FINITE(v))
        return ZC_ERR_INVAL;
    *xu = u;
    *yu = v;
    return ZC_OK;
}

static int distort_one(const dist_coefs *in, zc_real xu, zc_real yu, zc_real *xo, zc_real *yo);

/* One point either way: validation shared by zc_undistort_point and zc_distort_point. */
static int map_one(int inverse, const zc_intrinsics *in, zc_real x, zc_real y, zc_real *ox,
                   zc_real *oy)
{
    dist_coefs c;
    if (ox == NULL || oy == NULL || zc_intrinsics_check(in) != ZC_OK)
        return ZC_ERR_INVAL;
    prepare(in, &c);
    return inverse ? distort_one(&c, x, y, ox, oy) : undistort_one(&c, x, y, ox, oy);
}

int zc_undistort_point(const zc_intrinsics *in, zc_real x, zc_real y, zc_real *xu, zc_real *yu)
{
    return map_one(0, in, x, y, xu, yu);
}

/* Newton's tolerance at an ideal point, px; float resolves about 6e-5 px at 1000 px, so
 * there the tolerance grows with the coordinates. */
ZC_HOT zc_real tolerance_at(zc_real xu, zc_real yu)
{
#ifdef ZC_REAL_FLOAT
    return ZC_DISTORT_TOL_PX * (1 + (ZC_FABS(xu) + ZC_FABS(yu)) / 1024);
#else
    return ZC_DISTORT_TOL_PX * (1 + (ZC_FABS(xu) + ZC_FABS(yu)) / 65536);
#endif
}

/* Step s after step prev (iteration it): converged when the step, or the error C s^2 it
 * leaves in Newton's quadratic regime (C ~ s / prev^2), is below the tolerance. */
ZC_HOT int converged(zc_real s, zc_real prev, zc_real tol, int it)
{
    /* & and | : no branch, so blocks vectorize */
    return (s <= tol) | ((it > 0) & (s < ZC_C(0.25) * prev) & (s * s * s <= ZC_C(0.1) * tol * prev * prev));
}

/*
 * Newton on F(x) = x - d(x) - xu, J_F = I - J_d, started at x = xu (so the first step is
 * the first-order inverse xu + (I - J_d)^-1 d(xu)). A step s_k of Newton in its quadratic
 * regime leaves an error of about C s_k^2 with C ~ s_k / s_(k-1)^2; the iteration stops when
 * that predicted error, or the step itself, is below the tolerance. Every iteration checks
 * det(J_F) > 0: where it is not, the observed image folds over and there is no inverse; the
 * solution must also lie inside the radial fold (inside_fold), not on an outer branch.
 */
static int distort_one(const dist_coefs *in, zc_real xu, zc_real yu, zc_real *xo, zc_real *yo)
{
    zc_real d[2], J[4], x = xu, y = yu, tol, prev = 0;
    int it;
    if (!ZC_FINITE(xu) || !ZC_FINITE(yu))
        return ZC_ERR_INVAL;
    tol = tolerance_at(xu, yu);
    for (it = 0; it < ZC_DISTORT_MAX_ITER; it++) {
        zc_real fx, fy, a, b, c, e, det, sx, sy, s;
        distortion_of(in, x, y, d, J);
        fx = x - d[0] - xu;
        fy = y - d[1] - yu;
        a = 1 - J[0];
        b = -J[1];
        c = -J[2];
        e = 1 - J[3];
        det = a * e - b * c;
        if (!ZC_FINITE(fx) || !ZC_FINITE(fy) || !ZC_FINITE(det) || !(det > 0))
            return ZC_ERR_NOCONV; /* folded or diverged: not invertible here */
        det = 1 / det;
        sx = (e * fx - b * fy) * det;
        sy = (a * fy - c * fx) * det;
        x -= sx;
        y -= sy;
        s = ZC_FABS(sx) > ZC_FABS(sy) ? ZC_FABS(sx) : ZC_FABS(sy);
        if (!ZC_FINITE(x) || !ZC_FINITE(y))
            return ZC_ERR_NOCONV;
        if (converged(s, prev, tol, it)) {
            if (!inside_fold(in, x - in->x0, y - in->y0))
                return ZC_ERR_NOCONV; /* a root beyond the fold: no physical pre-image */
            *xo = x;
            *yo = y;
            return ZC_OK;
        }
        prev = s;
    }
    return ZC_ERR_NOCONV;
}

int zc_distort_point(const zc_intrinsics *in, zc_real xu, zc_real yu, zc_real *x, zc_real *y)
{
    return map_one(1, in, xu, yu, x, y);
}

static int camera_of(const zc_real R[9], const zc_pose *pose, const zc_real X[3], zc_real N[3])
{
    const zc_real dx = X[0] - pose->tx, dy = X[1] - pose->ty, dz = X[2] - pose->tz;
    if (!ZC_FINITE(X[0]) || !ZC_FINITE(X[1]) || !ZC_FINITE(X[2]))
        return ZC_ERR_INVAL;
    N[0] = R[0] * dx + R[1] * dy + R[2] * dz;
    N[1] = R[3] * dx + R[4] * dy + R[5] * dz;
    N[2] = R[6] * dx + R[7] * dy + R[8] * dz;
    if (!ZC_FINITE(N[0]) || !ZC_FINITE(N[1]) || !ZC_FINITE(N[2]))
        return ZC_ERR_INVAL;
    return ZC_OK;
}

int zc_world_to_camera(const zc_pose *pose, const zc_real X[3], zc_real N[3])
{
    zc_real R[9], n[3];
    int st;
    if (pose == NULL || X == NULL || N == NULL || !pose_finite(pose))
        return ZC_ERR_INVAL;
    rotation_of(pose, R);
    st = camera_of(R, pose, X, n);
    if (st != ZC_OK)
        return st;
    N[0] = n[0];
    N[1] = n[1];
    N[2] = n[2];
    return ZC_OK;
}

/* Ideal pixel of a world point given R; everything validated except X. */
static int ideal_of(const zc_intrinsics *in, const zc_real R[9], const zc_pose *pose,
                    const zc_real X[3], zc_real *xu, zc_real *yu)
{
    zc_real N[3], u, v, inv;
    int st = camera_of(R, pose, X, N);
    if (st != ZC_OK)
        return st;
    if (!(N[2] < 0))
        return ZC_ERR_BEHIND;
    inv = 1 / N[2];
    u = in->x0 - in->fx * N[0] * inv;
    v = in->y0 - in->fy * N[1] * inv;
    if (!ZC_FINITE(u) || !ZC_FINITE(v))
        return ZC_ERR_BEHIND; /* so close to the camera plane that the image is at infinity */
    *xu = u;
    *yu = v;
    return ZC_OK;
}

static int check_projection_args(const zc_intrinsics *in, const zc_pose *pose, const void *X,
                                 const void *x, const void *y)
{
    if (pose == NULL || X == NULL || x == NULL || y == NULL)
        return ZC_ERR_INVAL;
    if (zc_intrinsics_check(in) != ZC_OK || !pose_finite(pose))
        return ZC_ERR_INVAL;
    return ZC_OK;
}

int zc_project_ideal(const zc_intrinsics *in, const zc_pose *pose, const zc_real X[3],
                     zc_real *xu, zc_real *yu)
{
    zc_real R[9];
    int st = check_projection_args(in, pose, X, xu, yu);
    if (st != ZC_OK)
        return st;
    rotation_of(pose, R);
    return ideal_of(in, R, pose, X, xu, yu);
}

static int project_one(const zc_intrinsics *in, const dist_coefs *c, const zc_real R[9],
                       const zc_pose *pose, const zc_real X[3], zc_real *x, zc_real *y)
{
    zc_real u, v;
    int st = ideal_of(in, R, pose, X, &u, &v);
    if (st != ZC_OK)
        return st;
    return distort_one(c, u, v, x, y);
}

int zc_project(const zc_intrinsics *in, const zc_pose *pose, const zc_real X[3], zc_real *x,
               zc_real *y)
{
    zc_real R[9];
    dist_coefs c;
    int st = check_projection_args(in, pose, X, x, y);
    if (st != ZC_OK)
        return st;
    rotation_of(pose, R);
    prepare(in, &c);
    return project_one(in, &c, R, pose, X, x, y);
}

/*
 * Batches invert ZC_BLOCK points in lockstep: from the fixed-point start, ZC_BLOCK_ITER
 * Newton steps on independent points. Each point is then accepted by the same tests as
 * distort_one (det(J_F) > 0 at every step, last step or its predicted error below the
 * tolerance); when any point of the block is not accepted, the block is redone point by point
 * by distort_one, which iterates further or reports the error.
 */
#if ZC_BLOCK > 0
#define ZC_BLOCK_ITER 2
#ifdef ZC_REAL_FLOAT
#define ZC_REAL_MAX FLT_MAX
#else
#define ZC_REAL_MAX DBL_MAX
#endif

ZC_HOT int finite_block(const zc_real *uv)
{
    int k;
    for (k = 0; k < 2 * ZC_BLOCK; k++)
        if (!ZC_FINITE(uv[k]))
            return 0;
    return 1;
}

ZC_HOT int distort_block(const dist_coefs *in, const zc_real *uv, zc_real *out)
{
    zc_real x[ZC_BLOCK], y[ZC_BLOCK], s[ZC_BLOCK], prev[ZC_BLOCK], mindet[ZC_BLOCK];
    int k, it, ok = 1;
    for (k = 0; k < ZC_BLOCK; k++) {
        zc_real d[2];
        /* Fixed-point start x = xu + d(xu): within |J_d| |d| of the solution. */
        distortion_of(in, uv[2 * k], uv[2 * k + 1], d, NULL);
        x[k] = uv[2 * k] + d[0];
        y[k] = uv[2 * k + 1] + d[1];
        mindet[k] = 1;
        s[k] = prev[k] = 0;
    }
    for (it = 0; it < ZC_BLOCK_ITER; it++) {
        for (k = 0; k < ZC_BLOCK; k++) {
            zc_real d[2], J[4], fx, fy, a, e, det, inv, sx, sy;
            distortion_of(in, x[k], y[k], d, J);
            fx = x[k] - d[0] - uv[2 * k];
            fy = y[k] - d[1] - uv[2 * k + 1];
            a = 1 - J[0];
            e = 1 - J[3];
            det = a * e - J[1] * J[2];
            inv = 1 / det;
            sx = (e * fx + J[1] * fy) * inv;
            sy = (a * fy + J[2] * fx) * inv;
            x[k] -= sx;
            y[k] -= sy;
            mindet[k] = det < mindet[k] ? det : mindet[k];
            prev[k] = s[k];
            s[k] = ZC_FABS(sx) > ZC_FABS(sy) ? ZC_FABS(sx) : ZC_FABS(sy);
        }
    }
    for (k = 0; k < ZC_BLOCK; k++) {
        /* distort_one's tests, combined with & so the loop vectorizes; a NaN or an infinity
         * fails the comparisons. */
        const zc_real xt = x[k] - in->x0, yt = y[k] - in->y0;
        ok &= (mindet[k] > 0) & (ZC_FABS(xt) + ZC_FABS(yt) <= ZC_REAL_MAX) &
              converged(s[k], prev[k], tolerance_at(uv[2 * k], uv[2 * k + 1]), ZC_BLOCK_ITER - 1) &
              inside_fold(in, xt, yt);
    }
    if (ok) {
        for (k = 0; k < ZC_BLOCK; k++) {
            out[2 * k] = x[k];
            out[2 * k + 1] = y[k];
        }
    }
    return ok;
}

/*
 * Ideal pixels of ZC_BLOCK points at once, branch-free so the loop vectorizes. Returns 1 when
 * every point is finite and in front of the camera; otherwise 0, and the caller takes the
 * per-point path that says which error applies.
 */
ZC_HOT int ideal_block(const zc_intrinsics *in, const zc_real R[9], const zc_pose *pose,
                       const zc_real *X, zc_real *uv)
{
    int k, ok = 1;
    for (k = 0; k < ZC_BLOCK; k++) {
        const zc_real dx = X[3 * k] - pose->tx, dy = X[3 * k + 1] - pose->ty,
                      dz = X[3 * k + 2] - pose->tz;
        const zc_real n0 = R[0] * dx + R[1] * dy + R[2] * dz;
        const zc_real n1 = R[3] * dx + R[4] * dy + R[5] * dz;
        const zc_real n2 = R[6] * dx + R[7] * dy + R[8] * dz;
        const zc_real inv = 1 / n2;
        uv[2 * k] = in->x0 - in->fx * n0 * inv;
        uv[2 * k + 1] = in->y0 - in->fy * n1 * inv;
        ok &= (n2 < 0);
    }
    return ok && finite_block(uv);
}

/* Closed-form undistortion of ZC_BLOCK points, branch-free so it vectorizes; 0 if any
 * result is not finite (the caller then takes the per-point path and reports it). */
ZC_HOT int undistort_block(const dist_coefs *in, const zc_real *xy, zc_real *out)
{
    zc_real uv[2 * ZC_BLOCK];
    int k;
    for (k = 0; k < ZC_BLOCK; k++) {
        zc_real d[2];
        distortion_of(in, xy[2 * k], xy[2 * k + 1], d, NULL);
        uv[2 * k] = xy[2 * k] - d[0];
        uv[2 * k + 1] = xy[2 * k + 1] - d[1];
    }
    if (!finite_block(uv))
        return 0;
    for (k = 0; k < 2 * ZC_BLOCK; k++)
        out[k] = uv[k];
    return 1;
}

#endif /* ZC_BLOCK > 0 */

/* The batch forms. */
enum { BATCH_UNDISTORT, BATCH_DISTORT, BATCH_PROJECT };

/* One point of a batch (the per-point path, which also says which error applies). */
ZC_HOT int batch_one(int mode, const zc_intrinsics *in, const dist_coefs *c, const zc_real R[9],
                     const zc_pose *pose, const zc_real *p, zc_real *u, zc_real *v)
{
    if (mode == BATCH_PROJECT)
        return project_one(in, c, R, pose, p, u, v);
    return mode == BATCH_DISTORT ? distort_one(c, p[0], p[1], u, v) : undistort_one(c, p[0], p[1], u, v);
}

#if ZC_BLOCK > 0
/* ZC_BLOCK points in lockstep; 0 when any of them needs the per-point path. */
ZC_HOT int batch_block(int mode, const zc_intrinsics *in, const dist_coefs *c, const zc_real R[9],
                       const zc_pose *pose, const zc_real *p, zc_real *out)
{
    zc_real uv[2 * ZC_BLOCK];
    if (mode == BATCH_PROJECT)
        return ideal_block(in, R, pose, p, uv) && distort_block(c, uv, out);
    if (mode == BATCH_DISTORT)
        return finite_block(p) && distort_block(c, p, out);
    return undistort_block(c, p, out);
}
#endif

/* Loop of the batch forms, inputs validated: in = 2 (undistort, distort) or 3 (project)
 * coordinates per point, out = 2. */
ZC_HOT int batch_kernel(int mode, const zc_intrinsics *in, const dist_coefs *c,
                        const zc_real R[9], const zc_pose *pose, const zc_real *src,
                        zc_real *xy_out, size_t n, size_t *bad_index)
{
    const size_t stride = mode == BATCH_PROJECT ? 3 : 2;
    size_t i;
    for (i = 0; i < n; i++) {
        zc_real u, v;
        int st;
#if ZC_BLOCK > 0
        if (i % ZC_BLOCK == 0 && n - i >= ZC_BLOCK &&
            batch_block(mode, in, c, R, pose, src + stride * i, xy_out + 2 * i)) {
            i += ZC_BLOCK - 1;
            continue;
        }
#endif
        st = batch_one(mode, in, c, R, pose, src + stride * i, &u, &v);
        if (st != ZC_OK) {
            if (bad_index != NULL)
                *bad_index = i;
            return st;
        }
        xy_out[2 * i] = u;
        xy_out[2 * i + 1] = v;
    }
    return ZC_OK;
}

#ifdef ZC_DISPATCH
/* One copy of the kernel per ISA; the AVX2 one where the CPU (and the OS) supports it. */
__attribute__((target("avx2"))) static int batch_avx2(int mode, const zc_intrinsics *in,
                                                      const dist_coefs *c, const zc_real R[9],
                                                      const zc_pose *pose, const zc_real *src,
                                                      zc_real *xy_out, size_t n,
                                                      size_t *bad_index)
{
    return batch_kernel(mode, in, c, R, pose, src, xy_out, n, bad_index);
}

static int batch_base(int mode, const zc_intrinsics *in, const dist_coefs *c, const zc_real R[9],
                      const zc_pose *pose, const zc_real *src, zc_real *xy_out, size_t n,
                      size_t *bad_index)
{
    return batch_kernel(mode, in, c, R, pose, src, xy_out, n, bad_index);
}

static int batch(int mode, const zc_intrinsics *in, const dist_coefs *c, const zc_real R[9],
                 const zc_pose *pose, const zc_real *src, zc_real *xy_out, size_t n,
                 size_t *bad_index)
{
    __builtin_cpu_init(); /* idempotent; needed when called before libgcc's constructor */
    if (__builtin_cpu_supports("avx2"))
        return batch_avx2(mode, in, c, R, pose, src, xy_out, n, bad_index);
    return batch_base(mode, in, c, R, pose, src, xy_out, n, bad_index);
}
#else
#define batch batch_kernel
#endif

static int map_points(int inverse, const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out,
                      size_t n, size_t *bad_index)
{
    dist_coefs c;
    if ((n > 0 && (xy == NULL || xy_out == NULL)) || zc_intrinsics_check(in) != ZC_OK)
        return ZC_ERR_INVAL;
    prepare(in, &c);
    return batch(inverse ? BATCH_DISTORT : BATCH_UNDISTORT, in, &c, NULL, NULL, xy, xy_out, n,
                 bad_index);
}

int zc_undistort_points(const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out, size_t n,
                        size_t *bad_index)
{
    return map_points(0, in, xy, xy_out, n, bad_index);
}

int zc_distort_points(const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out, size_t n,
                      size_t *bad_index)
{
    return map_points(1, in, xy, xy_out, n, bad_index);
}

int zc_project_points(const zc_intrinsics *in, const zc_pose *pose, const zc_real *XYZ,
                      zc_real *xy_out, size_t n, size_t *bad_index)
{
    zc_real R[9];
    dist_coefs c;
    if (pose == NULL || (n > 0 && (XYZ == NULL || xy_out == NULL)))
        return ZC_ERR_INVAL;
    if (zc_intrinsics_check(in) != ZC_OK || !pose_finite(pose))
        return ZC_ERR_INVAL;
    rotation_of(pose, R);
    prepare(in, &c);
    return batch(BATCH_PROJECT, in, &c, R, pose, XYZ, xy_out, n, bad_index);
}
