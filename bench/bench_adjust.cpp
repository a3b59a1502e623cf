// zoomcal's adjustment against cv::calibrateCamera on identical synthetic observations, in the
// same process: a 12 x 12 planar board and a three-plane object (a 12 x 12 grid whose three
// 12 x 4 bands sit at depths 0, 100, 200 mm), 144 points per image, 0.2 px noise, m = 5, 20, 80
// images, data without distortion. Two model settings:
//   pinhole: zoomcal's distortion fixed at 0; OpenCV with K1-K3 fixed and zero tangential;
//   5-term:  zoomcal a1, a2, a3, p1, p2 free (p3 fixed); OpenCV k1, k2, p1, p2, k3 free.
// Printed: time (ns, best of the repeats, initial values included for both), the ratio,
// rms (OpenCV's definition for both), and the error of fx, fy, x0, y0 against the truth.
// OpenCV needs an initial camera matrix for a non-planar target (CALIB_USE_INTRINSIC_GUESS):
// it is given the TRUE one there, an advantage zoomcal does not get (it starts from its DLT).
// mrcal (the third peer) is not installed on this machine, so it is not run.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>

#include "adjust/initial.h"
#include "simulate/scenarios.h"

using namespace zc;
using namespace zc::adjust;

static simulate::Target three_plane_object()
{
    simulate::Target t;
    for (int j = 0; j < 12; j++)
        for (int i = 0; i < 12; i++) {
            t.ids.push_back("q" + std::to_string(j) + "_" + std::to_string(i));
            t.X.emplace_back((i - 5.5) * 40, (j - 5.5) * 40, 100.0 * (j / 4));
        }
    return t;
}

struct Outcome {
    double ns = 0, rms = 0;
    double err[4] = {0, 0, 0, 0}; // fx, fy, x0, y0 minus truth, px
};

static double now_ns()
{
    return double(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count());
}

static Outcome run_zoomcal(const Problem &p, const simulate::Camera &cam, bool distortion, int repeats)
{
    Outcome o;
    o.ns = 1e300;
    Options opt;
    for (int k = A1; k <= P3; k++)
        opt.fixed.intrinsics(k) = !distortion || k == P3;
    Result r;
    for (int rep = 0; rep < repeats; rep++) {
        double t0 = now_ns();
        Parameters init = initial_values(p, {cam.width, cam.height});
        r = adjust::adjust(p, init, opt);
        o.ns = std::min(o.ns, now_ns() - t0);
    }
    o.rms = r.statistics.rms;
    o.err[0] = r.parameters.intrinsics(FX) - cam.intrinsics(FX);
    o.err[1] = r.parameters.intrinsics(FY) - cam.intrinsics(FY);
    o.err[2] = r.parameters.intrinsics(X0) - cam.intrinsics(X0);
    o.err[3] = r.parameters.intrinsics(Y0) - cam.intrinsics(Y0);
    return o;
}

static Outcome run_opencv(const Problem &p, const simulate::Camera &cam, bool distortion, bool planar, int repeats)
{
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const auto &im : p.images) {
        obj.emplace_back();
        img.emplace_back();
        for (const auto &pt : im.points) {
            obj.back().emplace_back(float(pt.X(0)), float(pt.X(1)), float(pt.X(2)));
            img.back().emplace_back(float(pt.x(0)), float((cam.height - 1) - pt.x(1)));
        }
    }
    int flags = distortion ? 0 : (cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
    if (!planar)
        flags |= cv::CALIB_USE_INTRINSIC_GUESS;
    Outcome o;
    o.ns = 1e300;
    cv::Mat K, dist;
    for (int rep = 0; rep < repeats; rep++) {
        K = (cv::Mat_<double>(3, 3) << cam.intrinsics(FX), 0, cam.intrinsics(X0), 0, cam.intrinsics(FY),
             (cam.height - 1) - cam.intrinsics(Y0), 0, 0, 1);
        dist = cv::Mat::zeros(1, 5, CV_64F);
        std::vector<cv::Mat> rv, tv;
        double t0 = now_ns();
        o.rms = cv::calibrateCamera(obj, img, cv::Size(cam.width, cam.height), K, dist, rv, tv, flags);
        o.ns = std::min(o.ns, now_ns() - t0);
    }
    o.err[0] = K.at<double>(0, 0) - cam.intrinsics(FX);
    o.err[1] = K.at<double>(1, 1) - cam.intrinsics(FY);
    o.err[2] = K.at<double>(0, 2) - cam.intrinsics(X0);
    o.err[3] = ((cam.height - 1) - K.at<double>(1, 2)) - cam.intrinsics(Y0);
    return o;
}

int main()
{
    simulate::Camera cam;
    cam.intrinsics.setZero();
    cam.intrinsics(X0) = 352;
    cam.intrinsics(Y0) = 347;
    cam.intrinsics(FX) = 1000;
    cam.intrinsics(FY) = 1002;
    cam.width = cam.height = 700;
    std::printf("%-12s %-8s %3s %13s %13s %7s %9s %9s %7s  %-26s %-26s\n", "target", "model", "m", "zoomcal ns",
                "opencv ns", "ratio", "rms zc", "rms cv", "rms %", "zoomcal err fx fy x0 y0", "opencv err fx fy x0 y0");
    for (int planar = 1; planar >= 0; planar--) {
        simulate::Target target = planar ? simulate::shifted_planes(12, 12, 40, 1, 0) : three_plane_object();
        for (int distortion = 0; distortion <= 1; distortion++)
            for (int m : {5, 20, 80}) {
                adjust::Pose base;
                base << 0, 0, 1300, 0, 0, 0;
                auto poses = simulate::orbit_poses(base, Eigen::Vector3d(0, 0, planar ? 0 : 100), m,
                                                   simulate::deg(planar ? 25 : 15), simulate::deg(10));
                if (planar) // a planar board needs no fronto-parallel view: tilt the first one too
                    poses[0] = simulate::look_at(Eigen::Vector3d(300, 0, 1250), Eigen::Vector3d(0, 0, 0), 0.05);
                std::mt19937_64 rng(42 + m);
                Problem p = simulate::observe(target, cam, poses, 0.2, false, rng);
                const int repeats = m >= 80 ? 1 : 3;
                Outcome z = run_zoomcal(p, cam, distortion, repeats);
                Outcome c = run_opencv(p, cam, distortion, planar, repeats);
                std::printf("%-12s %-8s %3d %13.0f %13.0f %7.1f %9.5f %9.5f %7.3f  %6.3f %6.3f %6.3f %6.3f  %6.3f %6.3f "
                            "%6.3f %6.3f\n",
                            planar ? "board12x12" : "three-plane", distortion ? "5-term" : "pinhole", m, z.ns, c.ns,
                            c.ns / z.ns, z.rms, c.rms, 100 * (z.rms - c.rms) / c.rms, z.err[0], z.err[1], z.err[2],
                            z.err[3], c.err[0], c.err[1], c.err[2], c.err[3]);
                std::fflush(stdout);
            }
    }
    return 0;
}
