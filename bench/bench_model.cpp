// Point undistortion and projection: libzoomcal against OpenCV, same process, one thread.
//
// zc_undistort_point is closed form (the paper's distortion is a function of the observed
// point); cv::undistortPoints iterates (OpenCV's distortion maps ideal to observed).
// zc_project inverts the distortion by Newton; cv::projectPoints applies its forward model.
// Each pair is timed in alternating rounds, best round kept, so both see the same machine load.
// Both sides get distortion of the same size (about 5 px radial, 1 px tangential at the
// corners of a 768 x 576 image, f = 1000 px). Errors are against exact references computed in
// long double: ours against eq. 6-8 directly, OpenCV's against its own forward model.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "zoomcal/zoomcal.h"

namespace {

constexpr size_t kPoints = 1000000;
constexpr int kRepeats = 15;

const zc_intrinsics kth = {384.0, 288.0, 1000.0, 1000.0, 200.0, -2.5e-3, 1e-5, -2e-7,
                           2e-6,  -1.5e-6, 1e-7};
const double cv_k1 = -0.05, cv_k2 = 0.01, cv_p1 = 2e-3, cv_p2 = -1.5e-3, cv_k3 = 0.0;

// Times two contenders in alternating rounds (so both see the same load on a shared machine)
// and keeps the best round of each, in ns per point.
struct Race {
    double a, b;
};
template <class A, class B> Race race(A &&fa, B &&fb)
{
    Race best = {1e300, 1e300};
    for (int r = 0; r < kRepeats; r++) {
        auto t0 = std::chrono::steady_clock::now();
        fa();
        auto t1 = std::chrono::steady_clock::now();
        fb();
        auto t2 = std::chrono::steady_clock::now();
        best.a = std::min(best.a, std::chrono::duration<double, std::nano>(t1 - t0).count());
        best.b = std::min(best.b, std::chrono::duration<double, std::nano>(t2 - t1).count());
    }
    best.a /= kPoints;
    best.b /= kPoints;
    return best;
}

// Eq. 6-7 in long double: the exact reference for our undistortion.
void ref_distortion(long double x, long double y, long double &dx, long double &dy)
{
    const zc_intrinsics &in = kth;
    long double xt = x - in.x0, yt = y - in.y0, r2 = xt * xt + yt * yt;
    long double q = r2 / ((long double)in.r0 * in.r0);
    long double b = in.a1 * (q - 1) + in.a2 * (q * q - 1) + in.a3 * (q * q * q - 1);
    long double t = 1 + in.p3 * r2;
    dx = xt * b + (in.p1 * (r2 + 2 * xt * xt) + 2 * in.p2 * xt * yt) * t;
    dy = yt * b + (in.p2 * (r2 + 2 * yt * yt) + 2 * in.p1 * xt * yt) * t;
}

// OpenCV's forward model in long double (normalized coordinates).
void cv_forward(long double x, long double y, long double &xd, long double &yd)
{
    long double r2 = x * x + y * y;
    long double radial = 1 + cv_k1 * r2 + cv_k2 * r2 * r2 + cv_k3 * r2 * r2 * r2;
    xd = x * radial + 2 * cv_p1 * x * y + cv_p2 * (r2 + 2 * x * x);
    yd = y * radial + cv_p1 * (r2 + 2 * y * y) + 2 * cv_p2 * x * y;
}

} // namespace

int main()
{
    cv::setNumThreads(1);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> ux(0, 767), uy(0, 575);

    // ---------------------------------------------------------------- undistortion
    std::vector<double> obs(2 * kPoints), ours(2 * kPoints);
    for (size_t i = 0; i < kPoints; i++) {
        obs[2 * i] = ux(rng);
        obs[2 * i + 1] = uy(rng);
    }
    // OpenCV: observed pixels produced by its own forward model from known ideal points.
    const double f = 1000, cx = 384, cy = 287;
    cv::Matx33d K(f, 0, cx, 0, f, cy, 0, 0, 1);
    cv::Mat dist = (cv::Mat_<double>(1, 5) << cv_k1, cv_k2, cv_p1, cv_p2, cv_k3);
    std::vector<cv::Point2d> cv_obs(kPoints), cv_ideal_true(kPoints), cv_out;
    for (size_t i = 0; i < kPoints; i++) {
        long double xn = (ux(rng) - cx) / f, yn = (uy(rng) - cy) / f, xd, yd;
        cv_forward(xn, yn, xd, yd);
        cv_ideal_true[i] = cv::Point2d((double)(xn * f + cx), (double)(yn * f + cy));
        cv_obs[i] = cv::Point2d((double)(xd * f + cx), (double)(yd * f + cy));
    }
    Race undist_t = race(
        [&] {
            if (zc_undistort_points(&kth, obs.data(), ours.data(), kPoints, nullptr) != ZC_OK)
                std::abort();
        },
        [&] { cv::undistortPoints(cv_obs, cv_out, K, dist, cv::noArray(), K); });
    const double ns_ours = undist_t.a, ns_cv = undist_t.b;
    double err_ours = 0;
    for (size_t i = 0; i < kPoints; i++) {
        long double dx, dy;
        ref_distortion(obs[2 * i], obs[2 * i + 1], dx, dy);
        err_ours = std::max(err_ours, (double)std::fabs((long double)ours[2 * i] - (obs[2 * i] - dx)));
        err_ours = std::max(err_ours, (double)std::fabs((long double)ours[2 * i + 1] - (obs[2 * i + 1] - dy)));
    }
    double err_cv = 0;
    for (size_t i = 0; i < kPoints; i++)
        err_cv = std::max({err_cv, std::fabs(cv_out[i].x - cv_ideal_true[i].x),
                           std::fabs(cv_out[i].y - cv_ideal_true[i].y)});

    std::printf("undistort %zu points, 1 thread:\n", kPoints);
    std::printf("  zc_undistort_points  %8.2f ns/point   worst error %.2e px (closed form, batch)\n", ns_ours, err_ours);
    std::printf("  cv::undistortPoints  %8.2f ns/point   worst error %.2e px (default 5 iterations)\n", ns_cv, err_cv);
    std::printf("  ratio OpenCV/zoomcal %8.1fx  (target >= 15x)\n", ns_cv / ns_ours);
    // One call per point: what a caller pays without the batch form.
    Race single_u = race(
        [&] {
            for (size_t i = 0; i < kPoints; i++)
                if (zc_undistort_point(&kth, obs[2 * i], obs[2 * i + 1], &ours[2 * i], &ours[2 * i + 1]) != ZC_OK)
                    std::abort();
        },
        [&] { cv::undistortPoints(cv_obs, cv_out, K, dist, cv::noArray(), K); });
    std::printf("  zc_undistort_point   %8.2f ns/point   (one call per point: checks and set-up each time)\n",
                single_u.a);

    // ---------------------------------------------------------------- projection
    std::uniform_real_distribution<double> uw(-300, 300), uz(0, 200);
    std::vector<double> XYZ(3 * kPoints), proj(2 * kPoints);
    std::vector<cv::Point3d> cvX(kPoints);
    for (size_t i = 0; i < kPoints; i++) {
        XYZ[3 * i] = uw(rng) * 0.9;
        XYZ[3 * i + 1] = uw(rng) * 0.7;
        XYZ[3 * i + 2] = uz(rng);
        cvX[i] = cv::Point3d(XYZ[3 * i], XYZ[3 * i + 1], XYZ[3 * i + 2]);
    }
    const zc_pose pose = {40, -30, 1100, 5 * M_PI / 180, -4 * M_PI / 180, 2 * M_PI / 180};
    double R[9];
    zc_rotation(&pose, R);
    cv::Matx33d Rcv;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            Rcv(r, c) = (r == 0 ? 1 : -1) * R[3 * r + c];
    cv::Vec3d T(pose.tx, pose.ty, pose.tz), rvec, tvec = -(Rcv * T);
    cv::Rodrigues(Rcv, rvec);
    std::vector<cv::Point2d> cv_proj;
    Race proj_t = race(
        [&] {
            if (zc_project_points(&kth, &pose, XYZ.data(), proj.data(), kPoints, nullptr) != ZC_OK)
                std::abort();
        },
        [&] { cv::projectPoints(cvX, rvec, tvec, K, dist, cv_proj); });
    const double ns_proj = proj_t.a, ns_cvproj = proj_t.b;
    // Reference: the observed point must satisfy x - d(x) = ideal (eq. 8) in long double.
    double err_proj = 0;
    for (size_t i = 0; i < kPoints; i++) {
        long double d[3] = {XYZ[3 * i] - pose.tx, XYZ[3 * i + 1] - pose.ty, XYZ[3 * i + 2] - pose.tz};
        long double N[3];
        for (int r = 0; r < 3; r++)
            N[r] = R[3 * r] * d[0] + R[3 * r + 1] * d[1] + R[3 * r + 2] * d[2];
        long double iu = kth.x0 - kth.fx * N[0] / N[2], iv = kth.y0 - kth.fy * N[1] / N[2];
        long double dx, dy;
        ref_distortion(proj[2 * i], proj[2 * i + 1], dx, dy);
        // Residual of the implicit equation, converted to px of observed position (J ~ I).
        err_proj = std::max(err_proj, (double)std::fabs(proj[2 * i] - dx - iu));
        err_proj = std::max(err_proj, (double)std::fabs(proj[2 * i + 1] - dy - iv));
    }
    double err_cvproj = 0;
    for (size_t i = 0; i < kPoints; i += 1) {
        cv::Vec3d Xc = Rcv * (cv::Vec3d(cvX[i].x, cvX[i].y, cvX[i].z) - T);
        long double xd, yd;
        cv_forward(Xc[0] / Xc[2], Xc[1] / Xc[2], xd, yd);
        err_cvproj = std::max({err_cvproj, (double)std::fabs(cv_proj[i].x - (xd * f + cx)),
                               (double)std::fabs(cv_proj[i].y - (yd * f + cy))});
    }
    std::printf("project %zu points, 1 thread:\n", kPoints);
    std::printf("  zc_project_points    %8.2f ns/point   worst residual %.2e px (Newton inversion, batch)\n", ns_proj, err_proj);
    std::printf("  cv::projectPoints    %8.2f ns/point   worst error %.2e px (forward model)\n", ns_cvproj, err_cvproj);
    std::printf("  ratio OpenCV/zoomcal %8.2fx  (target >= 1x)\n", ns_cvproj / ns_proj);
    Race single_p = race(
        [&] {
            for (size_t i = 0; i < kPoints; i++)
                if (zc_project(&kth, &pose, &XYZ[3 * i], &proj[2 * i], &proj[2 * i + 1]) != ZC_OK)
                    std::abort();
        },
        [&] { cv::projectPoints(cvX, rvec, tvec, K, dist, cv_proj); });
    std::printf("  zc_project           %8.2f ns/point   (one call per point: rotation, checks and set-up each time)\n",
                single_p.a);
    return 0;
}
