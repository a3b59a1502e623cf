// zoomcal's adjustment against cv::calibrateCamera and mrcal's optimizer (mrcal_optimize, the
// libmrcal-dev 2.2 C API) on identical synthetic observations, in the same process: a 12 x 12
// planar board and a three-plane object (a 12 x 12 grid whose three 12 x 4 bands sit at
// depths 0, 100, 200 mm), 144 points per image, 0.2 px noise, m = 5, 20, 80 images, data
// without distortion. Two model settings:
//   pinhole: zoomcal's distortion fixed at 0; OpenCV with K1-K3 fixed and zero tangential;
//            mrcal LENSMODEL_PINHOLE;
//   5-term:  zoomcal a1, a2, a3, p1, p2 free (p3 fixed); OpenCV k1, k2, p1, p2, k3 free;
//            mrcal LENSMODEL_OPENCV5 (the same k1, k2, p1, p2, k3 as OpenCV).
// Printed: time (ms, best of the repeats, initial values included for all three), the ratios
// peer/zoomcal, rms (OpenCV's definition, sqrt of the mean over points of vx^2 + vy^2, for all
// three), the rms differences in %, and the error of fx, fy, x0, y0 against the truth; after
// each group the growth of time from m = 20 to m = 80.
//
// Starts: OpenCV needs an initial camera matrix for a non-planar target
// (CALIB_USE_INTRINSIC_GUESS): it is given the TRUE one there, an advantage zoomcal does not
// get (it starts from its DLT); on the board OpenCV seeds itself (Zhang). mrcal has no seeding
// in its C API (mrcal's Python tools seed it): it starts from zoomcal's own initial values
// (initial_values(), converted to OpenCV's convention by to_opencv()), computed inside its
// timed region, so mrcal and zoomcal start from the same point at the same cost.
// mrcal settings: regularization off and outlier rejection off (the least-squares problem is
// then the same as ours and OpenCV's: every observation, weight 1); the board through mrcal's
// chessboard interface (the planar 12 x 12 grid, spacing 40 mm, one frame per image, the
// camera at the reference); the three-plane object, which is not a planar board, through its
// point interface: 144 fixed points with known coordinates, one camera pose (extrinsics) per
// image, one set of intrinsics.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <malloc.h>
#include <map>
#include <opencv2/calib3d.hpp>
extern "C" {
#include <mrcal/mrcal.h>
}

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "adjust/initial.h"
#include "adjust/opencv_export.h"
#include "io/observations.h"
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
    double init_ns = 0; // initial_values() (and for mrcal the conversion to its convention), included in ns
    int iterations = 0; // zoomcal only
    double opt_median_ns = 0; // mrcal only: the median over the repeats of mrcal_optimize alone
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
        const double t1 = now_ns();
        r = adjust::adjust(p, init, opt);
        const double t2 = now_ns();
        if (t2 - t0 < o.ns) {
            o.ns = t2 - t0;
            o.init_ns = t1 - t0;
        }
    }
    o.rms = r.statistics.rms;
    o.iterations = r.iterations;
    o.err[0] = r.parameters.intrinsics(FX) - cam.intrinsics(FX);
    o.err[1] = r.parameters.intrinsics(FY) - cam.intrinsics(FY);
    o.err[2] = r.parameters.intrinsics(X0) - cam.intrinsics(X0);
    o.err[3] = r.parameters.intrinsics(Y0) - cam.intrinsics(Y0);
    return o;
}

// OpenCV-convention object and image points of `p` (v = (H-1) - y).
static void opencv_points(const Problem &p, const simulate::Camera &cam, std::vector<std::vector<cv::Point3f>> &obj,
                          std::vector<std::vector<cv::Point2f>> &img)
{
    obj.clear();
    img.clear();
    for (const auto &im : p.images) {
        obj.emplace_back();
        img.emplace_back();
        for (const auto &pt : im.points) {
            obj.back().emplace_back(float(pt.X(0)), float(pt.X(1)), float(pt.X(2)));
            img.back().emplace_back(float(pt.x(0)), float((cam.height - 1) - pt.x(1)));
        }
    }
}

static Outcome run_opencv(const Problem &p, const simulate::Camera &cam, bool distortion, bool planar, int repeats)
{
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    opencv_points(p, cam, obj, img);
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

static mrcal_point3_t point3(const Eigen::Vector3d &v)
{
    mrcal_point3_t q;
    q.x = v(0);
    q.y = v(1);
    q.z = v(2);
    return q;
}

// mrcal_optimize on the observations of `p`, from zoomcal's initial values (see the header).
// planar: the chessboard interface (board point (i, j) at (i, j) x spacing in the board
// frame, ours at ((i - 5.5), (j - 5.5)) x spacing); else the point interface.
static Outcome run_mrcal(const Problem &p, const simulate::Camera &cam, bool distortion, bool planar, int repeats)
{
    constexpr int kGrid = 12;
    constexpr double kSpacing = 40;
    const int m = int(p.images.size());
    mrcal_lensmodel_t model;
    model.type = distortion ? MRCAL_LENSMODEL_OPENCV5 : MRCAL_LENSMODEL_PINHOLE;
    const int nparams = mrcal_lensmodel_num_params(&model);
    mrcal_problem_selections_t sel;
    sel.do_optimize_intrinsics_core = true;
    sel.do_optimize_intrinsics_distortions = distortion;
    sel.do_optimize_extrinsics = !planar;
    sel.do_optimize_frames = planar;
    sel.do_optimize_calobject_warp = false;
    sel.do_apply_regularization = false;
    sel.do_apply_outlier_rejection = false;
    mrcal_problem_constants_t constants;
    constants.point_min_range = 1;   // mm; the camera is 1.1-1.5 m from every point
    constants.point_max_range = 1e5; // so mrcal's range penalty never acts
    const int imagersize[2] = {cam.width, cam.height};

    // Observations (not timed: the input, as for the two others).
    std::vector<mrcal_point3_t> pool;          // board: m x 12 x 12, z = weight (< 0: absent)
    std::vector<mrcal_observation_board_t> ob; // board: one per image
    std::vector<mrcal_observation_point_t> op; // points: one per observed point
    std::vector<mrcal_point3_t> points;        // points: the object, all fixed
    std::map<std::string, int> point_index;
    if (planar) {
        mrcal_point3_t absent;
        absent.x = absent.y = 0;
        absent.z = -1;
        pool.assign(size_t(m) * kGrid * kGrid, absent);
        for (int j = 0; j < m; j++) {
            mrcal_observation_board_t o;
            o.icam.intrinsics = 0;
            o.icam.extrinsics = -1;
            o.iframe = j;
            ob.push_back(o);
            for (const auto &pt : p.images[j].points) {
                const long ci = std::lround(pt.X(0) / kSpacing + 0.5 * (kGrid - 1));
                const long ri = std::lround(pt.X(1) / kSpacing + 0.5 * (kGrid - 1));
                mrcal_point3_t &q = pool[(size_t(j) * kGrid + ri) * kGrid + ci];
                q.x = pt.x(0);
                q.y = (cam.height - 1) - pt.x(1);
                q.z = pt.weight;
            }
        }
    } else {
        for (int j = 0; j < m; j++)
            for (const auto &pt : p.images[j].points) {
                auto it = point_index.find(pt.point);
                if (it == point_index.end()) {
                    it = point_index.emplace(pt.point, int(points.size())).first;
                    points.push_back(point3(pt.X));
                }
                mrcal_observation_point_t o;
                o.icam.intrinsics = 0;
                o.icam.extrinsics = j;
                o.i_point = it->second;
                o.px.x = pt.x(0);
                o.px.y = (cam.height - 1) - pt.x(1);
                o.px.z = pt.weight;
                op.push_back(o);
            }
    }

    Outcome o;
    o.ns = 1e300;
    std::vector<double> intrinsics(nparams);
    std::vector<mrcal_pose_t> poses(m);
    std::vector<mrcal_point3_t> pts;
    std::vector<mrcal_point3_t> pool_run;
    std::vector<double> opt_ns;
    for (int rep = 0; rep < repeats; rep++) {
        pts = points;
        pool_run = pool;
        double t0 = now_ns();
        const Parameters init = initial_values(p, {cam.width, cam.height});
        const OpenCvModel cv0 = to_opencv(init, p.r0, {cam.width, cam.height}, 2);
        std::fill(intrinsics.begin(), intrinsics.end(), 0.0);
        intrinsics[0] = cv0.camera_matrix(0, 0);
        intrinsics[1] = cv0.camera_matrix(1, 1);
        intrinsics[2] = cv0.camera_matrix(0, 2);
        intrinsics[3] = cv0.camera_matrix(1, 2);
        for (int j = 0; j < m; j++) {
            Eigen::Vector3d t = cv0.tvecs[j];
            if (planar) { // move the frame's origin to board point (0, 0)
                const double a = cv0.rvecs[j].norm();
                const Eigen::Matrix3d R =
                    a > 0 ? Eigen::AngleAxisd(a, cv0.rvecs[j] / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
                t += R * Eigen::Vector3d(-0.5 * (kGrid - 1) * kSpacing, -0.5 * (kGrid - 1) * kSpacing, 0);
            }
            poses[j].r = point3(cv0.rvecs[j]);
            poses[j].t = point3(t);
        }
        const double t1 = now_ns();
        mrcal_stats_t st = mrcal_optimize(
            nullptr, 0, nullptr, 0, intrinsics.data(), planar ? nullptr : poses.data(), planar ? poses.data() : nullptr,
            planar ? nullptr : pts.data(), nullptr, 1, planar ? 0 : m, planar ? m : 0, planar ? 0 : int(pts.size()),
            planar ? 0 : int(pts.size()), planar ? ob.data() : nullptr, planar ? nullptr : op.data(),
            planar ? m : 0, planar ? 0 : int(op.size()), planar ? pool_run.data() : nullptr, &model, imagersize, sel,
            &constants, kSpacing, kGrid, kGrid, false, false);
        const double t2 = now_ns();
        opt_ns.push_back(t2 - t1);
        if (t2 - t0 < o.ns) {
            o.ns = t2 - t0;
            o.init_ns = t1 - t0;
        }
        o.rms = st.rms_reproj_error__pixels;
        if (!(o.rms >= 0) || st.Noutliers != 0)
            std::fprintf(stderr, "mrcal: rms %g, %d outliers\n", o.rms, st.Noutliers);
    }
    std::sort(opt_ns.begin(), opt_ns.end());
    o.opt_median_ns = opt_ns.empty() ? 0 : opt_ns[opt_ns.size() / 2];
    // rms recomputed by cv::projectPoints from mrcal's solution: the definition is the same
    // for all three (sqrt of the mean over points of vx^2 + vy^2).
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    opencv_points(p, cam, obj, img);
    cv::Mat K = (cv::Mat_<double>(3, 3) << intrinsics[0], 0, intrinsics[2], 0, intrinsics[1], intrinsics[3], 0, 0, 1);
    cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
    for (int k = 4; k < nparams; k++)
        dist.at<double>(0, k - 4) = intrinsics[k];
    double sum = 0;
    int count = 0;
    for (int j = 0; j < m; j++) {
        cv::Vec3d rv(poses[j].r.x, poses[j].r.y, poses[j].r.z), tv(poses[j].t.x, poses[j].t.y, poses[j].t.z);
        if (planar) { // frames_toref: board (0, 0) origin back to ours
            cv::Matx33d R;
            cv::Rodrigues(rv, R);
            tv += R * cv::Vec3d(0.5 * (kGrid - 1) * kSpacing, 0.5 * (kGrid - 1) * kSpacing, 0);
        }
        std::vector<cv::Point2f> proj;
        cv::projectPoints(obj[j], rv, tv, K, dist, proj);
        for (size_t k = 0; k < proj.size(); k++) {
            const double dx = double(proj[k].x) - img[j][k].x, dy = double(proj[k].y) - img[j][k].y;
            sum += dx * dx + dy * dy;
            count++;
        }
    }
    // mrcal's own figure is per measurement: 2 per board point, 3 per point observation (x, y
    // and the range penalty, zero here), so sqrt(2) or sqrt(3) times it is the same rms.
    const double rms_check = std::sqrt(sum / count), per_point = o.rms * std::sqrt(planar ? 2.0 : 3.0);
    if (std::fabs(rms_check - per_point) > 1e-4 * rms_check)
        std::fprintf(stderr, "mrcal: its rms %.6f x sqrt(%d) but reprojection gives %.6f\n", o.rms, planar ? 2 : 3,
                     rms_check);
    o.rms = rms_check;
    o.err[0] = intrinsics[0] - cam.intrinsics(FX);
    o.err[1] = intrinsics[1] - cam.intrinsics(FY);
    o.err[2] = intrinsics[2] - cam.intrinsics(X0);
    o.err[3] = ((cam.height - 1) - intrinsics[3]) - cam.intrinsics(Y0);
    return o;
}

// `zoomcal calibrate` as a whole process (start, read OBS.csv, initial values, adjust, robust
// start, data snooping, the OpenCV re-adjustment, write RESULT.yaml) on the observations of `p`,
// written with their sigma: median wall time of `repeats` runs, ms; -1 when it fails.
static double calibrate_process_ms(const Problem &p, double sigma, int repeats, const char *zoomcal,
                                   double *best_ms = nullptr)
{
    std::vector<Observation> obs;
    for (const auto &im : p.images)
        for (const auto &pt : im.points) {
            Observation o;
            o.image = im.name;
            o.point = pt.point;
            o.X = pt.X(0), o.Y = pt.X(1), o.Z = pt.X(2);
            o.x = pt.x(0), o.y = pt.x(1);
            o.sigma = sigma;
            obs.push_back(o);
        }
    char dir[] = "/tmp/zc_bench_calibrate_XXXXXX";
    if (!mkdtemp(dir))
        return -1;
    const std::string csv = std::string(dir) + "/obs.csv", yaml = std::string(dir) + "/result.yaml";
    FILE *f = std::fopen(csv.c_str(), "w");
    if (!f)
        return -1;
    const std::string text = format_observations(obs, 700, 700);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    if (const char *keep = std::getenv("ZC_BENCH_KEEP_OBS")) { // the OBS.csv timed, for profiling
        if (FILE *k = std::fopen(keep, "w")) {
            std::fwrite(text.data(), 1, text.size(), k);
            std::fclose(k);
        }
    }
    // posix_spawn (vfork semantics), not fork: this process holds mrcal's and OpenCV's buffers
    // (hundreds of MB kept by the mallopt in main), and fork would copy their page tables on
    // every start, time that is the bench's own and not the command's.
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    std::vector<double> t;
    for (int r = 0; r < repeats; r++) {
        const char *argv[] = {zoomcal, "calibrate", "--observations", csv.c_str(), "-o", yaml.c_str(), nullptr};
        const double t0 = now_ns();
        pid_t pid = -1;
        const int e = posix_spawn(&pid, zoomcal, &fa, nullptr, const_cast<char *const *>(argv), environ);
        int status = 0;
        if (e != 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            std::fprintf(stderr, "bench_adjust: %s calibrate failed (spawn %d, status %d)\n", zoomcal, e, status);
            posix_spawn_file_actions_destroy(&fa);
            return -1;
        }
        t.push_back((now_ns() - t0) * 1e-6);
    }
    posix_spawn_file_actions_destroy(&fa);
    std::sort(t.begin(), t.end());
    if (best_ms)
        *best_ms = t.front();
    std::remove(csv.c_str());
    std::remove(yaml.c_str());
    rmdir(dir);
    return t[t.size() / 2];
}

int main(int, char **argv)
{
    // Large blocks come from the heap and stay there: without this, glibc returns mrcal's
    // per-call multi-megabyte buffers to the kernel (mmap), and each call pays the page
    // faults of fresh ones, which doubles to triples its time here. With it every peer reuses
    // warm memory from one repeat to the next (the best case for all three).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    simulate::Camera cam;
    cam.intrinsics.setZero();
    cam.intrinsics(X0) = 352;
    cam.intrinsics(Y0) = 347;
    cam.intrinsics(FX) = 1000;
    cam.intrinsics(FY) = 1002;
    cam.width = cam.height = 700;
    std::printf("times in ms (best of 5; OpenCV best of 3, once at m = 80); rms in px; "
                "d%% = (peer - zoomcal) / zoomcal; err = estimate - truth, px;\n"
                "it = zoomcal's iterations; init = zoomcal's initial values, included in zoomcal's and mrcal's time;\n"
                "mr/zc* = the same ratio without the initial values (mrcal_optimize against adjust())\n");
    std::printf("%-11s %-7s %3s %4s %6s %9s %9s %9s %6s %6s %7s %8s %8s %8s %7s %7s  %-23s %-23s %-23s\n", "target", "model",
                "m", "it", "init", "zoomcal", "opencv", "mrcal", "cv/zc", "mr/zc", "mr/zc*", "rms zc", "rms cv", "rms mr", "cv d%",
                "mr d%", "zoomcal err fx fy x0 y0", "opencv err", "mrcal err");
    for (int planar = 1; planar >= 0; planar--) {
        simulate::Target target = planar ? simulate::shifted_planes(12, 12, 40, 1, 0) : three_plane_object();
        for (int distortion = 0; distortion <= 1; distortion++) {
            double t20[3] = {0, 0, 0};
            for (int m : {5, 20, 80}) {
                adjust::Pose base;
                base << 0, 0, 1300, 0, 0, 0;
                auto poses = simulate::orbit_poses(base, Eigen::Vector3d(0, 0, planar ? 0 : 100), m,
                                                   simulate::deg(planar ? 25 : 15), simulate::deg(10));
                if (planar) // a planar board needs no fronto-parallel view: tilt the first one too
                    poses[0] = simulate::look_at(Eigen::Vector3d(300, 0, 1250), Eigen::Vector3d(0, 0, 0), 0.05);
                std::mt19937_64 rng(42 + m);
                Problem p = simulate::observe(target, cam, poses, 0.2, false, rng);
                for (const auto &im : p.images)
                    if (im.points.size() != 144)
                        std::fprintf(stderr, "warning: image %s sees %zu of the 144 points\n", im.name.c_str(),
                                     im.points.size());
                // The shared machine is noisy: best of 5 for the two fast ones; OpenCV takes
                // seconds at m = 80, so once there (its ratio is large either way).
                Outcome z = run_zoomcal(p, cam, distortion, 5);
                Outcome c = run_opencv(p, cam, distortion, planar, m >= 80 ? 1 : 3);
                Outcome r = run_mrcal(p, cam, distortion, planar, 5);
                std::printf("%-11s %-7s %3d %4d %6.2f %9.2f %9.2f %9.2f %6.1f %6.2f %6.2f %8.5f %8.5f %8.5f %7.3f %7.3f  "
                            "%5.2f %5.2f %5.2f %5.2f  %5.2f %5.2f %5.2f %5.2f  %5.2f %5.2f %5.2f %5.2f\n",
                            planar ? "board12x12" : "three-plane", distortion ? "5-term" : "pinhole", m, z.iterations,
                            z.init_ns * 1e-6, z.ns * 1e-6, c.ns * 1e-6, r.ns * 1e-6, c.ns / z.ns, r.ns / z.ns,
                            (r.ns - r.init_ns) / (z.ns - z.init_ns), z.rms, c.rms, r.rms,
                            100 * (c.rms - z.rms) / z.rms, 100 * (r.rms - z.rms) / z.rms, z.err[0], z.err[1], z.err[2],
                            z.err[3], c.err[0], c.err[1], c.err[2], c.err[3], r.err[0], r.err[1], r.err[2], r.err[3]);
                if (planar && distortion && m == 80) {
                    // The figure: the command a user runs, as a process, no slower than
                    // mrcal's optimizer alone on the same data.
                    std::string zc_bin = argv[0];
                    zc_bin = zc_bin.substr(0, zc_bin.find_last_of('/') + 1) + "../bin/zoomcal";
                    double proc_best = -1;
                    const double proc = access(zc_bin.c_str(), X_OK) == 0
                                            ? calibrate_process_ms(p, 0.2, 5, zc_bin.c_str(), &proc_best)
                                            : -1;
                    // mrcal's figure is best of 5; r.ns includes zoomcal's initial values (its
                    // seed), r.ns - r.init_ns is mrcal_optimize alone.
                    const double mr_opt = (r.ns - r.init_ns) * 1e-6, mr_all = r.ns * 1e-6;
                    if (proc > 0)
                        std::printf("%-11s %-7s %3d  zoomcal calibrate as a process (start, read, adjust, snoop, OpenCV "
                                    "re-adjustment, write): %.1f ms median of 5 (best %.1f); mrcal's optimizer alone "
                                    "%.1f ms best of 5 (median %.1f; %.1f ms with the initial values); process/mrcal "
                                    "%.2f (%.2f); median/median %.2f\n",
                                    "board12x12", "5-term", m, proc, proc_best, mr_opt, r.opt_median_ns * 1e-6, mr_all,
                                    proc / mr_opt, proc / mr_all, proc / (r.opt_median_ns * 1e-6));
                    else
                        std::printf("zoomcal calibrate process: %s not built or failed\n", zc_bin.c_str());
                }
                if (m == 20) {
                    t20[0] = z.ns;
                    t20[1] = c.ns;
                    t20[2] = r.ns;
                } else if (m == 80) {
                    std::printf("%-11s %-7s time(m=80)/time(m=20) (linear: 4): zoomcal %.1f, opencv %.1f, mrcal %.1f\n",
                                planar ? "board12x12" : "three-plane", distortion ? "5-term" : "pinhole",
                                z.ns / t20[0], c.ns / t20[1], r.ns / t20[2]);
                }
                std::fflush(stdout);
            }
        }
    }
    return 0;
}
