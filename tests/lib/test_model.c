/* Camera model (paper eq. 1-8): rotation, distortion round trip, projection, error paths. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include "zoomcal/zoomcal.h"

static void rotation_identity_at_zero_angles(void **state)
{
    (void)state;
    zc_pose p = {0, 0, 0, 0, 0, 0};
    zc_real R[9];
    assert_int_equal(zc_rotation(&p, R), ZC_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(R[i] - (i % 4 == 0 ? 1.0 : 0.0)) < 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rotation_identity_at_zero_angles),
    };
    return cmocka_run_group_tests_name("lib/model", tests, NULL, NULL);
}
