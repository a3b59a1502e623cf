/*
 * The float build (-DZC_REAL_FLOAT, as on a Cortex-M4F) agrees with the double build
 * within 2e-3 px on the same cases.
 *
 * This translation unit compiles lib's model.c a second time with zc_real = float and every
 * public name prefixed zcf_ (model_rename.h), next to the double library linked as usual.
 */
#define MODEL_PREFIX zcf_
#define ZC_REAL_FLOAT
#include "model_rename.h"
#include "model_rename_end.h"
#undef ZC_REAL_FLOAT
#include "zoomcal/model.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#define DEG (M_PI / 180.0)
#define FLOAT_BOUND_PX 2e-3 /* the bound for float vs double */

static const zc_intrinsics kth = {384.0, 288.0, 1000.0, 1000.0, 200.0, -2.5e-3, 1e-5, -2e-7,
                                  2e-6, -1.5e-6, 1e-7};

static zcf_intrinsics to_float(const zc_intrinsics *d)
{
    zcf_intrinsics f = {(float)d->x0, (float)d->y0, (float)d->fx, (float)d->fy, (float)d->r0,
                        (float)d->a1, (float)d->a2, (float)d->a3, (float)d->p1, (float)d->p2,
                        (float)d->p3};
    return f;
}

static void float_undistortion_and_distortion_agree_with_double(void **state)
{
    (void)state;
    zcf_intrinsics kf = to_float(&kth);
    double worst_u = 0, worst_d = 0;
    for (int j = 0; j < 576; j += 8)
        for (int i = 0; i < 768; i += 8) {
            double u, v, x, y;
            float uf = 0, vf = 0, xf = 0, yf = 0;
            assert_int_equal(zc_undistort_point(&kth, i, j, &u, &v), ZC_OK);
            assert_int_equal(zcf_undistort_point(&kf, (float)i, (float)j, &uf, &vf), ZC_OK);
            worst_u = fmax(worst_u, fmax(fabs(u - uf), fabs(v - vf)));
            assert_int_equal(zc_distort_point(&kth, i, j, &x, &y), ZC_OK);
            assert_int_equal(zcf_distort_point(&kf, (float)i, (float)j, &xf, &yf), ZC_OK);
            worst_d = fmax(worst_d, fmax(fabs(x - xf), fabs(y - yf)));
        }
    print_message("float vs double, worst: undistort %.3g px, distort %.3g px\n", worst_u, worst_d);
    assert_true(worst_u < FLOAT_BOUND_PX);
    assert_true(worst_d < FLOAT_BOUND_PX);
}

static void float_projection_agrees_with_double(void **state)
{
    (void)state;
    zcf_intrinsics kf = to_float(&kth);
    const double poses[][6] = {{0, 0, 1000, 0, 0, 0},
                               {120, -80, 900, -20, 15, 5},
                               {-300, 200, 1500, 10, -25, 170}};
    double worst = 0;
    for (size_t k = 0; k < sizeof poses / sizeof poses[0]; k++) {
        zc_pose pd = {poses[k][0], poses[k][1], poses[k][2], poses[k][3] * DEG, poses[k][4] * DEG,
                      poses[k][5] * DEG};
        zcf_pose pf = {(float)pd.tx, (float)pd.ty, (float)pd.tz, (float)pd.alpha, (float)pd.beta,
                       (float)pd.gamma};
        for (int i = -2; i <= 2; i++)
            for (int j = -2; j <= 2; j++)
                for (int l = 0; l < 3; l++) {
                    double X[3] = {i * 60.0, j * 60.0, l * 50.0}, x, y;
                    float Xf[3] = {(float)X[0], (float)X[1], (float)X[2]}, xf, yf;
                    int sd = zc_project(&kth, &pd, X, &x, &y);
                    int sf = zcf_project(&kf, &pf, Xf, &xf, &yf);
                    assert_int_equal(sd, sf);
                    if (sd == ZC_OK)
                        worst = fmax(worst, fmax(fabs(x - xf), fabs(y - yf)));
                }
    }
    print_message("float vs double projection, worst %.3g px\n", worst);
    assert_true(worst < FLOAT_BOUND_PX);
}

static void float_build_reports_the_same_errors(void **state)
{
    (void)state;
    zcf_intrinsics kf = to_float(&kth);
    float x = -7, y = -7;
    zcf_intrinsics bad = kf;
    bad.r0 = 0;
    assert_int_equal(zcf_undistort_point(&bad, 1, 2, &x, &y), ZC_ERR_INVAL);
    assert_int_equal(zcf_distort_point(&kf, NAN, 2, &x, &y), ZC_ERR_INVAL);
    zcf_intrinsics fold = kf;
    fold.a1 = 0.5f;
    fold.a2 = fold.a3 = fold.p1 = fold.p2 = fold.p3 = 0;
    assert_int_equal(zcf_distort_point(&fold, 384 + 300, 288, &x, &y), ZC_ERR_NOCONV);
    zcf_pose p = {0, 0, 1000, 0, 0, 0};
    const float behind[3] = {0, 0, 1500};
    assert_int_equal(zcf_project(&kf, &p, behind, &x, &y), ZC_ERR_BEHIND);
    assert_true(x == -7 && y == -7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(float_undistortion_and_distortion_agree_with_double),
        cmocka_unit_test(float_projection_agrees_with_double),
        cmocka_unit_test(float_build_reports_the_same_errors),
    };
    return cmocka_run_group_tests_name("lib/model_float", tests, NULL, NULL);
}
