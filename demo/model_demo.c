/*
 * The camera model at work: a KTH-like camera (768 x 576, r0 = 200 px) looks at a 3-D grid;
 * every grid point is projected to its observed pixel (eq. 8, distortion inverted by Newton),
 * then undistorted back (closed form) and compared with the pinhole image.
 */
#include <math.h>
#include <stdio.h>
#include "zoomcal/zoomcal.h"

int main(void)
{
    const zc_intrinsics cam = {384.0, 288.0, 1000.0, 1000.0, 200.0, -2.5e-3, 1e-5, -2e-7,
                               2e-6, -1.5e-6, 1e-7};
    const zc_pose pose = {40, -30, 1100, 5 * M_PI / 180, -4 * M_PI / 180, 2 * M_PI / 180};
    double worst = 0, biggest = 0;
    int n = 0;
    printf("model demo: camera fx=fy=%.0f px, principal point (%.0f, %.0f), r0=%.0f px\n", cam.fx,
           cam.x0, cam.y0, cam.r0);
    printf("  %-18s %-22s %-22s %s\n", "world (mm)", "observed (px)", "ideal (px)", "distortion (px)");
    for (int i = -2; i <= 2; i++)
        for (int j = -2; j <= 2; j++)
            for (int k = 0; k < 3; k++) {
                zc_real X[3] = {i * 80.0, j * 80.0, k * 60.0}, x, y, u, v, iu, iv;
                if (zc_project(&cam, &pose, X, &x, &y) != ZC_OK ||
                    zc_undistort_point(&cam, x, y, &u, &v) != ZC_OK ||
                    zc_project_ideal(&cam, &pose, X, &iu, &iv) != ZC_OK) {
                    fprintf(stderr, "model demo: projection failed\n");
                    return 1;
                }
                worst = fmax(worst, hypot(u - iu, v - iv));
                biggest = fmax(biggest, hypot(x - u, y - v));
                if ((i + j + k) % 4 == 0)
                    printf("  (%4.0f,%4.0f,%4.0f)   (%8.3f, %8.3f)   (%8.3f, %8.3f)   %.3f\n", X[0],
                           X[1], X[2], x, y, u, v, hypot(x - u, y - v));
                n++;
            }
    printf("  %d points: largest distortion %.2f px; undistort(project(X)) vs pinhole worst %.2e px\n",
           n, biggest, worst);
    return worst < 1e-9 ? 0 : 1;
}
