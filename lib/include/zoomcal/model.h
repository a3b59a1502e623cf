/*
 * zoomcal camera model: Li & Lavest (KTH 1995), section 3, eq. 1-8.
 * docs/model.md is the contract this file implements.
 *
 * Coordinate systems
 *   World W-XYZ   right-handed, millimetres.
 *   Pixel o-xy    origin at the image's lower-left corner, x right, y UP, pixel centres
 *                 at integers. Row j of an image stored top row first is y = (H-1) - j.
 *   Camera        origin at the optical centre T, axes parallel to o-xy, looking along -z:
 *                 a point is in front of the camera when N.z = r3.(X - T) < 0.
 *
 * Projection (eq. 3, 8), with N = R (X - T):
 *   x = x0 + dx(x, y) - fx N.x / N.z
 *   y = y0 + dy(x, y) - fy N.y / N.z
 * The distortion d is a function of the OBSERVED pixel (photogrammetric convention), so
 *   ideal = observed - d(observed)      (closed form: zc_undistort_point)
 * and observed from ideal needs an inversion (Newton: zc_distort_point).
 *
 * Distortion (eq. 5-7), x~ = x - x0, y~ = y - y0, r^2 = x~^2 + y~^2, q = r^2 / r0^2:
 *   dx = x~ [a1 (q-1) + a2 (q^2-1) + a3 (q^3-1)] + [p1 (r^2 + 2x~^2) + 2 p2 x~y~] (1 + p3 r^2)
 *   dy = y~ [same bracket]                        + [p2 (r^2 + 2y~^2) + 2 p1 x~y~] (1 + p3 r^2)
 * a1..a3 are the paper's a_i' (pixels per pixel, zero distortion at r = r0), p1, p2 in
 * 1/pixel, p3 in 1/pixel^2.
 *
 * Memory: nothing here allocates, uses stdio or global mutable state.
 * Errors: every function returns 0 (ZC_OK), a negative ZC_ERR_* or a positive ZC_WARN_*;
 * on error no output is written.
 */
#ifndef ZOOMCAL_MODEL_H
#define ZOOMCAL_MODEL_H

#include <stddef.h>
#include "zoomcal/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* zc_real: double by default, float when built with -DZC_REAL_FLOAT (single-precision FPUs). */
#ifdef ZC_REAL_FLOAT
typedef float zc_real;
#else
typedef double zc_real;
#endif

/* Intrinsic parameters, in the paper's units (pixels; see the distortion formula above). */
typedef struct zc_intrinsics {
    zc_real x0, y0;     /* principal point, pixel o-xy (y up) */
    zc_real fx, fy;     /* focal lengths, pixels; > 0 */
    zc_real r0;         /* radius of zero radial distortion, pixels; > 0 (the paper: 200) */
    zc_real a1, a2, a3; /* radial coefficients a_i' of eq. 7, dimensionless */
    zc_real p1, p2;     /* decentring coefficients of eq. 6, 1/pixel */
    zc_real p3;         /* decentring radial factor of eq. 6, 1/pixel^2 */
} zc_intrinsics;

/* Exterior orientation: the optical centre T in world mm, and the eq. 2 angles in radians. */
typedef struct zc_pose {
    zc_real tx, ty, tz;        /* optical centre in world coordinates, mm */
    zc_real alpha, beta, gamma; /* rotations about X, Y, Z, radians */
} zc_pose;

/*
 * Check that intrinsics are usable: every field finite, fx > 0, fy > 0, r0 > 0.
 * Returns ZC_OK or ZC_ERR_INVAL (also for in == NULL).
 */
int zc_intrinsics_check(const zc_intrinsics *in);

/*
 * Rotation matrix of eq. 2, row-major R[3*i + j] = r_(i+1)(j+1):
 *   r11 =  cg cb   r12 = sg ca + cg sb sa   r13 = sg sa - cg sb ca
 *   r21 = -sg cb   r22 = cg ca - sg sb sa   r23 = cg sa + sg sb ca
 *   r31 =  sb      r32 = -cb sa             r33 = cb ca
 * Only the angles of `pose` are used. ZC_ERR_INVAL for NULL or non-finite angles.
 */
int zc_rotation(const zc_pose *pose, zc_real R[9]);

/*
 * Angles from a rotation matrix (inverse of zc_rotation), radians:
 *   sin(beta) = r31, tan(alpha) = -r32/r33, tan(gamma) = -r21/r11,
 * with beta in [-pi/2, pi/2], alpha and gamma in (-pi, pi]. At gimbal lock (cos beta = 0)
 * gamma is set to 0 and alpha taken from r22, r23. ZC_ERR_INVAL for NULL or non-finite R.
 * R is not checked for orthonormality.
 */
int zc_rotation_angles(const zc_real R[9], zc_real *alpha, zc_real *beta, zc_real *gamma);

/*
 * Distortion d(x, y) at an OBSERVED pixel (x, y) (o-xy, pixels), eq. 6-7: d[0] = dx,
 * d[1] = dy. If J is not NULL it receives the Jacobian of d with respect to (x, y),
 * row-major: J = [ddx/dx, ddx/dy, ddy/dx, ddy/dy].
 * ZC_ERR_INVAL for NULL in/d, invalid intrinsics or non-finite x, y.
 */
int zc_distortion(const zc_intrinsics *in, zc_real x, zc_real y, zc_real d[2], zc_real J[4]);

/*
 * Observed pixel -> ideal (distortion-free) pixel, closed form: (xu, yu) = (x, y) - d(x, y).
 * Pixels in o-xy. ZC_ERR_INVAL for NULL pointers, invalid intrinsics, non-finite input
 * or a non-finite result (overflow far outside any image).
 */
int zc_undistort_point(const zc_intrinsics *in, zc_real x, zc_real y, zc_real *xu, zc_real *yu);

/*
 * Ideal pixel -> observed pixel: solves (x, y) - d(x, y) = (xu, yu) by Newton's method.
 * Converged when the residual is below ZC_DISTORT_TOL_PX pixels (scaled by the size of the
 * coordinates in the float build). ZC_ERR_NOCONV when Newton does not converge within
 * ZC_DISTORT_MAX_ITER iterations, the mapping's Jacobian is not positive there (the
 * distortion is not invertible: the observed point would fold over), or the only solution
 * lies beyond the radial fold (the first radius where the ideal radius stops growing with
 * the observed one; an outer branch of the polynomial is not an image of anything).
 * ZC_ERR_INVAL as for zc_undistort_point.
 */
int zc_distort_point(const zc_intrinsics *in, zc_real xu, zc_real yu, zc_real *x, zc_real *y);

/*
 * World point -> camera frame: N = R (X - T), mm. ZC_ERR_INVAL for NULL or non-finite input.
 */
int zc_world_to_camera(const zc_pose *pose, const zc_real X[3], zc_real N[3]);

/*
 * World point (mm) -> ideal pixel (o-xy): x = x0 - fx N.x/N.z, y = y0 - fy N.y/N.z.
 * ZC_ERR_BEHIND when the point is on or behind the camera plane (N.z >= 0).
 * ZC_ERR_INVAL for NULL, invalid intrinsics, non-finite pose or point.
 */
int zc_project_ideal(const zc_intrinsics *in, const zc_pose *pose, const zc_real X[3],
                     zc_real *xu, zc_real *yu);

/*
 * World point (mm) -> observed pixel (o-xy): zc_project_ideal, then zc_distort_point.
 * Errors as those two functions.
 */
int zc_project(const zc_intrinsics *in, const zc_pose *pose, const zc_real X[3],
               zc_real *x, zc_real *y);

/*
 * Batch forms over n points. xy arrays are interleaved (x0, y0, x1, y1, ...), XYZ arrays
 * (X0, Y0, Z0, X1, ...). The intrinsics and pose are validated once. Points are processed
 * in order; on the first failing point processing stops, its error is returned and, if
 * bad_index is not NULL, its index is stored there; outputs of earlier points are written,
 * those of the failing and later points are not. in and out may not overlap, except that
 * zc_undistort_points and zc_distort_points allow out == in.
 * Speed: on hosts, points go 8 at a time in lockstep (vectorized; built with GCC for x86-64,
 * an AVX2 copy is chosen at run time where the CPU has it), each accepted by the same tests
 * as the single-point functions and otherwise redone one by one; the results do not depend
 * on the copy. On 32-bit ARM the batches are plain loops over the single-point code.
 */
int zc_undistort_points(const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out, size_t n,
                        size_t *bad_index);
int zc_distort_points(const zc_intrinsics *in, const zc_real *xy, zc_real *xy_out, size_t n,
                      size_t *bad_index);
int zc_project_points(const zc_intrinsics *in, const zc_pose *pose, const zc_real *XYZ,
                      zc_real *xy_out, size_t n, size_t *bad_index);

/* Newton limits of zc_distort_point. */
#define ZC_DISTORT_MAX_ITER 30
#ifdef ZC_REAL_FLOAT
#define ZC_DISTORT_TOL_PX 2e-4f
#else
#define ZC_DISTORT_TOL_PX 1e-10
#endif

#ifdef __cplusplus
}
#endif

#endif /* ZOOMCAL_MODEL_H */
