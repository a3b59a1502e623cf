// The analytic Jacobian of the collinearity equations (eq. 8 on the observed point) against
// central differences of a residual computed by lib's functions only:
//   v = zc_project_ideal(X) - zc_undistort_point(x_obs) = x0 - fx Nx/Nz - (x_obs - d(x_obs)).

#include <cmath>
#include <cstdio>

#include "adjust/collinearity.h"

// cmocka last: its macros clash with the C++ standard headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc::adjust;

static Intrinsics sample_intrinsics()
{
    Intrinsics p;
    //   x0     y0     a1     a2      a3     p1      p2      p3     fx      fy
    p << 352.5, 347.0, 2e-3, -4e-4, 3e-5, 1.5e-5, -2.5e-5, 3e-7, 1010.0, 995.0;
    return p;
}

static Pose sample_pose()
{
    Pose p;
    p << 120.0, -80.0, 2100.0, 0.21, -0.13, 0.35;
    return p;
}

// Reference residual from lib only (independent of collinearity()).
static Eigen::Vector2d lib_residual(const Intrinsics &ip, const Pose &pp, const Eigen::Vector3d &X,
                                    const Eigen::Vector2d &xo)
{
    zc_intrinsics in = to_zc(ip, 200.0);
    zc_pose pose = to_zc(pp);
    zc_real Xr[3] = {X(0), X(1), X(2)}, xi, yi, xu, yu;
    assert_int_equal(zc_project_ideal(&in, &pose, Xr, &xi, &yi), ZC_OK);
    assert_int_equal(zc_undistort_point(&in, xo(0), xo(1), &xu, &yu), ZC_OK);
    return Eigen::Vector2d(xi - xu, yi - yu);
}

static const Eigen::Vector3d kPoints[] = {
    {0, 0, 0}, {300, -250, 40}, {-420, 380, 200}, {510, 470, -150}, {-330, -460, 90},
};
// Observed pixels (not the exact projections: the Jacobian must hold for any observation).
static const Eigen::Vector2d kObserved[] = {
    {360.2, 340.7}, {580.0, 120.5}, {90.3, 640.8}, {680.4, 690.1}, {25.0, 30.0},
};

static void residual_equals_lib_reference(void **state)
{
    (void)state;
    const Intrinsics ip = sample_intrinsics();
    const Pose pp = sample_pose();
    PoseFrame frame;
    assert_int_equal(make_pose_frame(pp, &frame), ZC_OK);
    for (int k = 0; k < 5; k++) {
        Eigen::Vector2d v;
        assert_int_equal(collinearity(to_zc(ip, 200.0), frame, kPoints[k], kObserved[k], &v, nullptr, nullptr), ZC_OK);
        // Same formula evaluated in a different order: agreement to rounding (values ~1e3 px).
        assert_true((v - lib_residual(ip, pp, kPoints[k], kObserved[k])).norm() < 1e-9);
    }
}

static void jacobian_matches_central_differences(void **state)
{
    (void)state;
    const Intrinsics ip = sample_intrinsics();
    const Pose pp = sample_pose();
    // Steps: the residual is linear in a_i, p_i, fx, fy (no truncation error), so those take
    // steps large enough that rounding (1e-16 |v| / h, |v| ~ 1e3 px) stays below 1e-9; x0, y0,
    // T and the angles are nonlinear and take steps whose truncation O(h^2) is below 1e-9.
    const double hi[kIntrinsics] = {1e-3, 1e-3, 1e-4, 1e-5, 1e-6, 1e-6, 1e-6, 1e-6, 1.0, 1.0};
    const double he[kExtrinsics] = {1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6};
    PoseFrame frame;
    assert_int_equal(make_pose_frame(pp, &frame), ZC_OK);
    double worst = 0;
    for (int k = 0; k < 5; k++) {
        Eigen::Vector2d v;
        Jacobian2x10 Ji;
        Jacobian2x6 Je;
        assert_int_equal(collinearity(to_zc(ip, 200.0), frame, kPoints[k], kObserved[k], &v, &Ji, &Je), ZC_OK);
        for (int c = 0; c < kIntrinsics + kExtrinsics; c++) {
            Intrinsics ia = ip, ib = ip;
            Pose pa = pp, pb = pp;
            double h;
            if (c < kIntrinsics) {
                h = hi[c];
                ia(c) += h;
                ib(c) -= h;
            } else {
                h = he[c - kIntrinsics];
                pa(c - kIntrinsics) += h;
                pb(c - kIntrinsics) -= h;
            }
            Eigen::Vector2d num = (lib_residual(ia, pa, kPoints[k], kObserved[k]) -
                                   lib_residual(ib, pb, kPoints[k], kObserved[k])) / (2 * h);
            Eigen::Vector2d ana = c < kIntrinsics ? Eigen::Vector2d(Ji.col(c)) : Eigen::Vector2d(Je.col(c - kIntrinsics));
            for (int r = 0; r < 2; r++) {
                double err = std::fabs(num(r) - ana(r)) / (1e-3 + std::fabs(ana(r)));
                worst = std::max(worst, err);
                if (err > 1e-6)
                    std::printf("point %d param %d row %d: analytic %.12g numeric %.12g\n", k, c, r, ana(r), num(r));
                // 1e-6 relative: a wrong sign or term is off by O(1); rounding is < 1e-8.
                assert_true(err < 1e-6);
            }
        }
    }
    std::printf("worst relative Jacobian error %.3g\n", worst);
}

static void rotation_derivatives_match_central_differences(void **state)
{
    (void)state;
    const Pose pp = sample_pose();
    PoseFrame frame;
    assert_int_equal(make_pose_frame(pp, &frame), ZC_OK);
    for (int a = 0; a < 3; a++) {
        Pose p1 = pp, p2 = pp;
        const double h = 1e-6;
        p1(ALPHA + a) += h;
        p2(ALPHA + a) -= h;
        PoseFrame f1, f2;
        make_pose_frame(p1, &f1);
        make_pose_frame(p2, &f2);
        // dR from the factorisation Rz Ry Rx vs differences of lib's eq. 2: O(h^2) ~ 1e-12.
        assert_true(((f1.R - f2.R) / (2 * h) - frame.dR[a]).cwiseAbs().maxCoeff() < 1e-8);
    }
}

static void point_behind_camera_is_an_error(void **state)
{
    (void)state;
    PoseFrame frame;
    assert_int_equal(make_pose_frame(sample_pose(), &frame), ZC_OK);
    Eigen::Vector2d v(7, 7);
    // 3000 mm along +z from a camera at z = 2100 looking along -z: behind it.
    assert_int_equal(collinearity(to_zc(sample_intrinsics(), 200.0), frame, Eigen::Vector3d(0, 0, 5000),
                                  Eigen::Vector2d(300, 300), &v, nullptr, nullptr),
                     ZC_ERR_BEHIND);
    assert_true(v(0) == 7 && v(1) == 7);
    Intrinsics bad = sample_intrinsics();
    bad(FX) = -1;
    assert_int_equal(collinearity(to_zc(bad, 200.0), frame, kPoints[0], kObserved[0], &v, nullptr, nullptr),
                     ZC_ERR_INVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(residual_equals_lib_reference),
        cmocka_unit_test(jacobian_matches_central_differences),
        cmocka_unit_test(rotation_derivatives_match_central_differences),
        cmocka_unit_test(point_behind_camera_is_an_error),
    };
    return cmocka_run_group_tests_name("calibrate/adjust_jacobian", tests, NULL, NULL);
}
