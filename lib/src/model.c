/*
 * Camera model of Li & Lavest (1995), eq. 1-8. See zoomcal/model.h for the contract.
 */
#include "zoomcal/model.h"
#include "zc_math.h"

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

/* Eq. 6-7 and the Jacobian with respect to the observed point; inputs already validated. */
static void distortion_of(const zc_intrinsics *in, zc_real x, zc_real y, zc_real d[2],
                          zc_real J[4])
{
    const zc_real xt = x - in->x0, yt = y - in->y0;
    const zc_real r2 = xt * xt + yt * yt;
    const zc_real inv_r02 = 1 / (in->r0 * in->r0);
    const zc_real q = r2 * inv_r02;
    const zc_real bracket = in->a1 * (q - 1) + in->a2 * (q * q - 1) + in->a3 * (q * q * q - 1);
    const zc_real t = 1 + in->p3 * r2;
    const zc_real px = in->p1 * (r2 + 2 * xt * xt) + 2 * in->p2 * xt * yt;
    const zc_real py = in->p2 * (r2 + 2 * yt * yt) + 2 * in->p1 * xt * yt;
    d[0] = xt * bracket + px * t;
    d[1] = yt * bracket + py * t;
    if (J != NULL) {
        /* d(bracket)/dxt = (a1 + 2 a2 q + 3 a3 q^2) * 2 xt / r0^2 */
        const zc_real db = (in->a1 + 2 * in->a2 * q + 3 * in->a3 * q * q) * 2 * inv_r02;
        const zc_real dt = 2 * in->p3; /* dt/dxt = dt * xt */
        J[0] = bracket + xt * db * xt + (6 * in->p1 * xt + 2 * in->p2 * yt) * t + px * dt * xt;
        J[1] = xt * db * yt + (2 * in->p1 * yt + 2 * in->p2 * xt) * t + px * dt * yt;
        J[2] = yt * db * xt + (2 * in->p2 * xt + 2 * in->p1 * yt) * t + py * dt * xt;
        J[3] = bracket + yt * db * yt + (6 * in->p2 * yt + 2 * in->p1 * xt) * t + py * dt * yt;
    }
}

int zc_distortion(const zc_intrinsics *in, zc_real x, zc_real y, zc_real d[2], zc_real J[4])
{
    zc_real dd[2], jj[4];
    int i;
    if (d == NULL || zc_intrinsics_check(in) != ZC_OK || !ZC_FINITE(x) || !ZC_FINITE(y))
        return ZC_ERR_INVAL;
    distortion_of(in, x, y, dd, jj);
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
static int undistort_one(const zc_intrinsics *in, zc_real x, zc_real y, zc_real *xu, zc_real *yu)
{
    zc_real d[2], u, v;
    if (!ZC_FINITE(x) || !ZC_FINITE(y))
        return ZC_ERR_INVAL;
    distortion_of(in, x, y, d, NULL);
    u = x - d[0];
    v = y - d[1];
    if (!ZC_FINITE(u) || !ZC_FINITE(v))
        return ZC_ERR_INVAL;
    *xu = u;
    *yu = v;
    return ZC_OK;
}

int zc_undistort_point(const zc_intrinsics *in, zc_real x, zc_real y, zc_real *xu, zc_real *yu)
{
    if (xu == NULL || yu == NULL || zc_intrinsics_check(in) != ZC_OK)
        return ZC_ERR_INVAL;
    return undistort_one(in, x, y, xu, yu);
}

/*
 * Newton on F(x) = x - d(x) - xu, J_F = I - J_d. Started from the fixed-point guess
 * x = xu + d(xu), which is within a fraction of a pixel for usual lenses.
 */
static int distort_one(const zc_intrinsics *in, zc_real xu, zc_real yu, zc_real *xo, zc_real *yo)
{
    zc_real d[2], J[4], x, y, tol;
    int it;
    if (!ZC_FINITE(xu) || !ZC_FINITE(yu))
        return ZC_ERR_INVAL;
    tol = ZC_DISTORT_TOL_PX;
#ifdef ZC_REAL_FLOAT
    /* float resolves about 6e-5 px at 1000 px: scale the tolerance with the coordinates. */
    tol *= 1 + (ZC_FABS(xu) + ZC_FABS(yu)) / 1024;
#else
    tol *= 1 + (ZC_FABS(xu) + ZC_FABS(yu)) / 65536;
#endif
    distortion_of(in, xu, yu, d, NULL);
    x = xu + d[0];
    y = yu + d[1];
    for (it = 0; it < ZC_DISTORT_MAX_ITER; it++) {
        zc_real fx, fy, a, b, c, e, det;
        if (!ZC_FINITE(x) || !ZC_FINITE(y))
            return ZC_ERR_NOCONV;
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
        if (ZC_FABS(fx) <= tol && ZC_FABS(fy) <= tol) {
            *xo = x;
            *yo = y;
            return ZC_OK;
        }
        x -= (e * fx - b * fy) / det;
        y -= (a * fy - c * fx) / det;
    }
    return ZC_ERR_NOCONV;
}

int zc_distort_point(const zc_intrinsics *in, zc_real xu, zc_real yu, zc_real *x, zc_real *y)
{
    if (x == NULL || y == NULL || zc_intrinsics_check(in) != ZC_OK)
        return ZC_ERR_INVAL;
    return distort_one(in, xu, yu, x, y);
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
    zc_real N[3], u, v;
    int st = camera_of(R, pose, X, N);
    if (st != ZC_OK)
        return st;
    if (!(N[2] < 0))
        return ZC_ERR_BEHIND;
    u = in->x0 - in->fx * N[0] / N[2];
    v = in->y0 - in->fy * N[1] / N[2];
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

static int project_one(const zc_intrinsics *in, const zc_real R[9], const zc_pose *pose,
                       const zc_real X[3], zc_real *x, zc_real *y)
{
    zc_real u, v;
    int st = ideal_of(in, R, pose, X, &u, &v);
    if (st != ZC_OK)
        return st;
    return distort_one(in, u, v, x, y);
}

int zc_project(const zc_intrinsics *in, const zc_pose *pose, const zc_real X[3], zc_real *x,
               zc_real *y)
{
    zc_real R[9];
    int st = check_projection_args(in, pose, X, x, y);
    if (st != ZC_OK)
        return st;
    rotation_of(pose, R);
    return project_one(in, R, pose, X, x, y);
}

typedef int (*point_map_fn)(const zc_intrinsics *, zc_real, zc_real, zc_real *, zc_real *);

/* Shared loop of the 2-D batch forms. */
static int map_points(point_map_fn fn, const zc_intrinsics *in, const zc_real *xy,
                      zc_real *xy_out, size_t n, size_t *bad_index)
{
    size_t i;
    if ((n > 0 && (xy == NULL || xy_out == NULL)) || zc_intrinsics_check(in) != ZC_OK)
        return ZC_ERR_INVAL;
    for (i = 0; i < n; i++) {
        zc_real u, v;
        int st = fn(in, xy[2 * i], xy[2 * i + 1], &u, &v);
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

int zc_undistort_points(const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out, size_t n,
                        size_t *bad_index)
{
    return map_points(undistort_one, in, xy, xy_out, n, bad_index);
}

int zc_distort_points(const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out, size_t n,
                      size_t *bad_index)
{
    return map_points(distort_one, in, xy, xy_out, n, bad_index);
}

int zc_project_points(const zc_intrinsics *in, const zc_pose *pose, const zc_real *XYZ,
                      zc_real *xy_out, size_t n, size_t *bad_index)
{
    zc_real R[9];
    size_t i;
    if (pose == NULL || (n > 0 && (XYZ == NULL || xy_out == NULL)))
        return ZC_ERR_INVAL;
    if (zc_intrinsics_check(in) != ZC_OK || !pose_finite(pose))
        return ZC_ERR_INVAL;
    rotation_of(pose, R);
    for (i = 0; i < n; i++) {
        zc_real u, v;
        int st = project_one(in, R, pose, XYZ + 3 * i, &u, &v);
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
