#include "adjust/initial.h"
#include "linalg/dense.h"
#include "adjust/collinearity.h"
#include "cli/args.h"
#include "cli/parallel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace zc::adjust {

namespace {

std::string src(const Problem &p) { return p.source.empty() ? std::string("observations") : p.source; }

// Threads for the per-image closed forms: every core for a large problem.
int initial_jobs(const Problem &problem)
{
    size_t points = 0;
    for (const auto &im : problem.images)
        points += im.points.size();
    return cli::jobs_for_points(points);
}

// Unique world points (by id) as rows.
Eigen::MatrixXd world_points(const Problem &problem)
{
    std::map<std::string, Eigen::Vector3d> uniq;
    for (const auto &im : problem.images)
        for (const auto &pt : im.points)
            uniq.try_emplace(pt.point, pt.X); // no node made for a point already seen
    Eigen::MatrixXd M(uniq.size(), 3);
    int r = 0;
    for (const auto &u : uniq)
        M.row(r++) = u.second.transpose();
    return M;
}

// Plane frame of a point set: centroid and orthonormal basis (rows: e1, e2, normal), and
// the ratio of the smallest to the largest singular value of the centred points.
struct PlaneFit {
    Eigen::Vector3d centroid;
    Eigen::Matrix3d basis;
    double flatness;
};

PlaneFit fit_plane(const Eigen::MatrixXd &pts)
{
    PlaneFit f;
    f.centroid = pts.colwise().mean().transpose();
    Eigen::MatrixXd c = pts.rowwise() - f.centroid.transpose();
    Eigen::VectorXd s;
    Eigen::MatrixXd V;
    linalg::singular_values_and_v(c, &s, &V);
    f.basis = V.transpose();
    f.flatness = s(0) > 0 ? s(2) / s(0) : 1;
    return f;
}

cv::Point2d to_cv_pixel(const Eigen::Vector2d &x, int height) { return {x(0), (height - 1) - x(1)}; }

// 3x4 projective camera by the normalised DLT; false when the points are degenerate.
bool dlt(const std::vector<Eigen::Vector3d> &X, const std::vector<cv::Point2d> &u, Eigen::Matrix<double, 3, 4> *P)
{
    const int n = int(X.size());
    if (n < 6)
        return false;
    Eigen::Vector3d cX = Eigen::Vector3d::Zero();
    Eigen::Vector2d cu = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; i++) {
        cX += X[i];
        cu += Eigen::Vector2d(u[i].x, u[i].y);
    }
    cX /= n;
    cu /= n;
    double sX = 0, su = 0;
    for (int i = 0; i < n; i++) {
        sX += (X[i] - cX).norm();
        su += (Eigen::Vector2d(u[i].x, u[i].y) - cu).norm();
    }
    sX = std::sqrt(3.0) * n / sX;
    su = std::sqrt(2.0) * n / su;
    Eigen::MatrixXd A(2 * n, 12);
    for (int i = 0; i < n; i++) {
        Eigen::Vector4d Xh;
        Xh << sX * (X[i] - cX), 1;
        const double x = su * (u[i].x - cu(0)), y = su * (u[i].y - cu(1));
        A.row(2 * i) << Xh.transpose(), Eigen::RowVector4d::Zero(), -x * Xh.transpose();
        A.row(2 * i + 1) << Eigen::RowVector4d::Zero(), Xh.transpose(), -y * Xh.transpose();
    }
    Eigen::VectorXd s;
    Eigen::MatrixXd V;
    linalg::singular_values_and_v(A, &s, &V);
    if (!(s(10) > 1e-8 * s(0)))
        return false; // a one-parameter family: coplanar or too few independent points
    Eigen::VectorXd p = V.col(11);
    Eigen::Matrix<double, 3, 4> Pn;
    Pn << p.segment<4>(0).transpose(), p.segment<4>(4).transpose(), p.segment<4>(8).transpose();
    Eigen::Matrix3d Tu;
    Tu << 1 / su, 0, cu(0), 0, 1 / su, cu(1), 0, 0, 1;
    Eigen::Matrix4d TX = Eigen::Matrix4d::Identity();
    TX.topLeftCorner<3, 3>() *= sX;
    TX.topRightCorner<3, 1>() = -sX * cX;
    *P = Tu * Pn * TX;
    return P->allFinite();
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Consensus threshold of the robust start, px: far above the detector's noise and the
// deviation of a real lens from a homography or a pinhole (a few px at the corners), far
// below a mislabelled cross or a reflection (tens of px and more).
constexpr double kConsensusPx = 8;

// The homography of a plane's points `obj` to their pixels `img` by the normalised DLT
// (Hartley's scaling; the right singular vector of A's smallest singular value). False when the
// points give none (fewer than 4, all at one place).
bool dlt_homography(const std::vector<cv::Point2f> &obj, const std::vector<cv::Point2f> &img, Eigen::Matrix3d *H)
{
    const size_t n = obj.size();
    if (n < 4)
        return false;
    auto normaliser = [n](const std::vector<cv::Point2f> &q, double *cx, double *cy) {
        double mx = 0, my = 0;
        for (const auto &p : q)
            mx += p.x, my += p.y;
        mx /= double(n), my /= double(n);
        double d = 0;
        for (const auto &p : q)
            d += std::hypot(p.x - mx, p.y - my);
        *cx = mx, *cy = my;
        return d > 0 ? std::sqrt(2.0) * double(n) / d : 0.0;
    };
    double ox, oy, ix, iy;
    const double so = normaliser(obj, &ox, &oy), si = normaliser(img, &ix, &iy);
    if (!(so > 0) || !(si > 0) || !std::isfinite(so) || !std::isfinite(si))
        return false;
    Eigen::MatrixXd A(2 * n, 9);
    for (size_t i = 0; i < n; i++) {
        const double X = so * (obj[i].x - ox), Y = so * (obj[i].y - oy);
        const double u = si * (img[i].x - ix), v = si * (img[i].y - iy);
        A.row(long(2 * i)) << X, Y, 1, 0, 0, 0, -u * X, -u * Y, -u;
        A.row(long(2 * i + 1)) << 0, 0, 0, X, Y, 1, -v * X, -v * Y, -v;
    }
    Eigen::MatrixXd V;
    linalg::singular_values_and_v(A, nullptr, &V);
    const Eigen::VectorXd h = V.col(8); // the smallest singular value's
    Eigen::Matrix3d Hn, To, Ti;
    Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
    To << so, 0, -so * ox, 0, so, -so * oy, 0, 0, 1;
    Ti << 1 / si, 0, ix, 0, 1 / si, iy, 0, 0, 1;
    *H = Ti * Hn * To;
    return H->allFinite();
}

// True when `H` maps every `obj` point within kConsensusPx of its `img` point.
bool all_agree_with(const Eigen::Matrix3d &H, const std::vector<cv::Point2f> &obj, const std::vector<cv::Point2f> &img)
{
    for (size_t i = 0; i < obj.size(); i++) {
        const Eigen::Vector3d q = H * Eigen::Vector3d(obj[i].x, obj[i].y, 1);
        const double dx = q(0) / q(2) - img[i].x, dy = q(1) / q(2) - img[i].y;
        if (!(dx * dx + dy * dy <= kConsensusPx * kConsensusPx)) // also false when not finite
            return false;
    }
    return true;
}

// The focal length of Zhang's closed form from the homographies of a plane (the vanishing
// points of its two axes and of its diagonals are orthogonal directions), with the principal
// point at (cx, cy) and fx = fy, as cv::initCameraMatrix2D with aspect ratio 1 computes it:
// per view two equations in 1/fx^2, 1/fy^2 from the columns h1, h2 and the diagonals
// (h1 +- h2) / 2 of T H (T moves the principal point to the origin), each normalised; their
// least squares; then fx = fy = the mean. False when the views do not determine it.
bool focal_from_homographies(const std::vector<Eigen::Matrix3d> &Hs, double cx, double cy, double *f)
{
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0; // normal equations of the 2 unknowns
    for (const Eigen::Matrix3d &H : Hs) {
        Eigen::Matrix3d T;
        T << 1, 0, -cx, 0, 1, -cy, 0, 0, 1;
        const Eigen::Matrix3d G = T * H;
        Eigen::Vector3d c[4] = {G.col(0), G.col(1), 0.5 * (G.col(0) + G.col(1)), 0.5 * (G.col(0) - G.col(1))};
        for (auto &v : c) {
            const double n = v.norm();
            if (!(n > 0))
                return false;
            v /= n;
        }
        for (int e = 0; e < 2; e++) {
            const Eigen::Vector3d &p = c[2 * e], &q = c[2 * e + 1];
            const double x = p(0) * q(0), y = p(1) * q(1), rhs = -p(2) * q(2);
            a11 += x * x, a12 += x * y, a22 += y * y, b1 += x * rhs, b2 += y * rhs;
        }
    }
    const double det = a11 * a22 - a12 * a12;
    if (!(std::fabs(det) > 1e-12 * (a11 * a22)) || !std::isfinite(det))
        return false;
    const double w1 = (a22 * b1 - a12 * b2) / det, w2 = (a11 * b2 - a12 * b1) / det;
    const double fx = std::sqrt(std::fabs(1 / w1)), fy = std::sqrt(std::fabs(1 / w2));
    *f = 0.5 * (fx + fy);
    return std::isfinite(*f) && *f > 0;
}

// Per point of image `im`: true when it agrees with a homography of the plane found by
// RANSAC (planar targets). All true when the image has too few points or RANSAC fails. With
// it, the homography of the points kept (dlt_homography) into `H`, and whether there is one
// into `has_H`.
std::vector<char> homography_inliers(const std::vector<cv::Point2f> &obj, const std::vector<cv::Point2f> &img,
                                     Eigen::Matrix3d *H, char *has_H)
{
    std::vector<char> keep(obj.size(), 1);
    // The homography of all the points first (normalised DLT): when every point agrees with
    // it, that is the consensus (the usual case, clean data) and RANSAC's trials are not needed.
    *has_H = dlt_homography(obj, img, H);
    if (obj.size() < 8 || (*has_H && all_agree_with(*H, obj, img)))
        return keep;
    cv::Mat mask;
    try {
        cv::Mat R = cv::findHomography(obj, img, cv::RANSAC, kConsensusPx, mask, 2000, 0.999);
        if (R.empty() || mask.total() != obj.size())
            return keep;
    } catch (const cv::Exception &) {
        return keep;
    }
    size_t n = 0;
    for (size_t i = 0; i < obj.size(); i++)
        n += mask.at<uchar>(int(i)) != 0;
    if (n < std::max<size_t>(6, obj.size() / 2))
        return keep; // no consensus: leave the decision to the adjustment
    std::vector<cv::Point2f> kept_obj, kept_img;
    for (size_t i = 0; i < obj.size(); i++) {
        keep[i] = mask.at<uchar>(int(i)) != 0;
        if (keep[i]) {
            kept_obj.push_back(obj[i]);
            kept_img.push_back(img[i]);
        }
    }
    *has_H = dlt_homography(kept_obj, kept_img, H);
    return keep;
}

// The robust first pass (see initial.h): iteratively reweighted adjustments with Cauchy
// weights from `p`, distortion held at zero, returning the estimate. `inlier` marks the points
// of the consensus step (the others start with a negligible weight).
Parameters robust_first_pass(const Problem &problem, const Parameters &start,
                             const std::vector<std::vector<char>> &inlier);
bool any_set_aside(const std::vector<std::vector<char>> &inlier);

} // namespace

ImageSize image_size_or_extent(const Problem &problem, ImageSize given)
{
    double mx = 0, my = 0;
    for (const auto &im : problem.images)
        for (const auto &pt : im.points) {
            mx = std::max(mx, pt.x(0));
            my = std::max(my, pt.x(1));
        }
    ImageSize s = given;
    if (s.width <= 0)
        s.width = int(std::ceil(mx)) + 1;
    if (s.height <= 0)
        s.height = int(std::ceil(my)) + 1;
    return s;
}

namespace {

bool is_planar(const Eigen::MatrixXd &pts) { return pts.rows() < 4 || fit_plane(pts).flatness < 1e-6; }

} // namespace

bool target_is_planar(const Problem &problem) { return is_planar(world_points(problem)); }

Parameters initial_values(const Problem &problem, ImageSize size)
{
    size = image_size_or_extent(problem, size);
    const int H = size.height;
    const size_t m = problem.images.size();
    double fx, fy, cx, cy;
    Eigen::MatrixXd pts = world_points(problem);
    std::vector<std::vector<char>> inlier(m);
    for (size_t j = 0; j < m; j++)
        inlier[j].assign(problem.images[j].points.size(), 1);
    const bool planar = is_planar(pts);
    if (planar) {
        PlaneFit plane = fit_plane(pts);
        std::vector<std::vector<cv::Point3f>> obj(m);
        std::vector<std::vector<cv::Point2f>> img(m);
        std::vector<Eigen::Matrix3d> hom(m);
        std::vector<char> has_hom(m, 0);
        // Per image, on every core (results stored by index: the same as one thread's).
        cli::parallel_for(m, initial_jobs(problem), [&](size_t j) {
            std::vector<cv::Point2f> plane2, pix;
            for (const auto &pt : problem.images[j].points) {
                Eigen::Vector3d q = plane.basis * (pt.X - plane.centroid);
                plane2.emplace_back(float(q(0)), float(q(1)));
                cv::Point2d u = to_cv_pixel(pt.x, H);
                pix.emplace_back(float(u.x), float(u.y));
            }
            // The closed form from the consensus of each image only: a gross blunder enters
            // neither the focal length nor the pose.
            inlier[j] = homography_inliers(plane2, pix, &hom[j], &has_hom[j]);
            for (size_t i = 0; i < plane2.size(); i++)
                if (inlier[j][i]) {
                    obj[j].emplace_back(plane2[i].x, plane2[i].y, 0.f);
                    img[j].push_back(pix[i]);
                }
        });
        // The closed form from the consensus's homographies; cv::initCameraMatrix2D (which
        // computes and refines every homography again) where some image has none or they do
        // not determine the focal length.
        cx = (size.width - 1) * 0.5;
        cy = (size.height - 1) * 0.5;
        double f = 0;
        const bool all_hom = std::all_of(has_hom.begin(), has_hom.end(), [](char c) { return c != 0; });
        if (all_hom && focal_from_homographies(hom, cx, cy, &f)) {
            fx = fy = f;
        } else {
            cv::Mat K;
            try {
                K = cv::initCameraMatrix2D(obj, img, cv::Size(size.width, size.height), 1.0);
            } catch (const cv::Exception &e) {
                throw InputError(src(problem) + ": no initial focal length from the planar target's homographies (" +
                                 e.msg + ")");
            }
            fx = K.at<double>(0, 0);
            fy = K.at<double>(1, 1);
            cx = K.at<double>(0, 2);
            cy = K.at<double>(1, 2);
        }
    } else {
        std::vector<double> vfx, vfy, vcx, vcy;
        for (const auto &im : problem.images) {
            std::vector<Eigen::Vector3d> X;
            std::vector<cv::Point2d> u;
            for (const auto &pt : im.points) {
                X.push_back(pt.X);
                u.push_back(to_cv_pixel(pt.x, H));
            }
            Eigen::Matrix<double, 3, 4> P;
            if (!dlt(X, u, &P))
                continue;
            cv::Mat Pcv, K, R, C;
            cv::eigen2cv(P, Pcv);
            cv::decomposeProjectionMatrix(Pcv, K, R, C);
            K /= K.at<double>(2, 2);
            double kfx = std::fabs(K.at<double>(0, 0)), kfy = std::fabs(K.at<double>(1, 1));
            if (!std::isfinite(kfx) || !std::isfinite(kfy) || kfx <= 0 || kfy <= 0)
                continue;
            vfx.push_back(kfx);
            vfy.push_back(kfy);
            vcx.push_back(K.at<double>(0, 2));
            vcy.push_back(K.at<double>(1, 2));
        }
        if (vfx.empty())
            throw InputError(src(problem) + ": no image has 6 or more non-coplanar points for the DLT initial values");
        fx = median(vfx);
        fy = median(vfy);
        cx = median(vcx);
        cy = median(vcy);
    }
    if (!(fx > 0 && fy > 0) || !std::isfinite(cx) || !std::isfinite(cy))
        throw InputError(src(problem) + ": initial values failed (focal length " + std::to_string(fx) + ")");
    Parameters p;
    p.intrinsics.setZero();
    p.intrinsics(X0) = cx;
    p.intrinsics(Y0) = (H - 1) - cy;
    p.intrinsics(FX) = fx;
    p.intrinsics(FY) = fy;
    cv::Matx33d K(fx, 0, cx, 0, fy, cy, 0, 0, 1);
    p.poses.assign(m, Pose::Zero());
    // Per image, on every core; a failure is reported for the first failing image.
    cli::parallel_for(m, initial_jobs(problem), [&](size_t j) {
        const Image &im = problem.images[j];
        std::vector<cv::Point3d> X;
        std::vector<cv::Point2d> u;
        for (size_t i = 0; i < im.points.size(); i++)
            if (inlier[j][i]) {
                const auto &pt = im.points[i];
                X.emplace_back(pt.X(0), pt.X(1), pt.X(2));
                u.push_back(to_cv_pixel(pt.x, H));
            }
        cv::Vec3d rvec, tvec;
        bool ok = false;
        // A planar target: IPPE (the analytic pose of a plane, the better of its two solutions),
        // a tenth of SQPnP's time; SQPnP (globally optimal for any shape) where IPPE fails.
        if (planar && X.size() >= 4) {
            try {
                ok = cv::solvePnP(X, u, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE) &&
                     std::isfinite(rvec[0] + rvec[1] + rvec[2] + tvec[0] + tvec[1] + tvec[2]) && tvec[2] > 0;
            } catch (const cv::Exception &) {
                ok = false;
            }
        }
        if (!ok) {
            try {
                ok = cv::solvePnP(X, u, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP);
            } catch (const cv::Exception &) {
                ok = false;
            }
        }
        if (!ok)
            throw InputError(src(problem) + ": image '" + im.name + "': no initial pose (solvePnP failed)");
        cv::Matx33d Rcv;
        cv::Rodrigues(rvec, Rcv);
        const cv::Matx33d flip(1, 0, 0, 0, -1, 0, 0, 0, -1);
        cv::Matx33d R = flip * Rcv;
        cv::Vec3d T = -(Rcv.t() * tvec);
        zc_real r[9];
        for (int i = 0; i < 9; i++)
            r[i] = R.val[i];
        zc_real a, b, g;
        if (zc_rotation_angles(r, &a, &b, &g) != ZC_OK)
            throw InputError(src(problem) + ": image '" + im.name + "': initial rotation not finite");
        p.poses[j] << T(0), T(1), T(2), a, b, g;
    });
    // A planar target whose every point agrees with its image's homography (the consensus set
    // none aside) has no gross blunder in the closed form, which is then the start (as the
    // robust pass would conclude); the robust pass of adjust_robustly() still follows.
    if (planar && !any_set_aside(inlier))
        return p;
    return robust_first_pass(problem, p, inlier);
}

namespace {

bool any_set_aside(const std::vector<std::vector<char>> &inlier)
{
    for (const auto &im : inlier)
        for (char k : im)
            if (!k)
                return true;
    return false;
}

Parameters robust_first_pass(const Problem &problem, const Parameters &start,
                             const std::vector<std::vector<char>> &inlier)
{
    // Cauchy weights w_k = 1 / (1 + (e_k / (c s))^2) of each point's normalised residual
    // e_k = |v_k| sqrt(weight_k), c = 2.385 (95 % efficiency at the normal), s the robust scale
    // 1.4826 median(e) / sqrt(2) per coordinate. A blunder hundreds of s away keeps a weight
    // below 1e-4 and cannot pull the estimate; the clean points keep about their own weight.
    // Distortion is held at zero here (as in the closed form): the pass only needs to bring
    // focal length, principal point and poses near the minimum so the least squares that
    // follows (with all of the caller's free parameters) starts inside its basin.
    constexpr double kCauchy = 2.385, kFloor = 1e-8;
    Problem w = problem;
    for (size_t j = 0; j < w.images.size(); j++)
        for (size_t i = 0; i < w.images[j].points.size(); i++)
            if (!inlier[j][i])
                w.images[j].points[i].weight *= kFloor;
    // Free sets tried in turn, the first the geometry determines wins: focal lengths and
    // principal point, then the focal lengths, then the poses only (one image of a plane).
    std::vector<std::vector<int>> free_sets = {{X0, Y0, FX, FY}, {FX, FY}, {}};
    for (const auto &free : free_sets) {
        Options opt;
        for (int k = 0; k < kIntrinsics; k++)
            opt.fixed.intrinsics(k) = std::find(free.begin(), free.end(), k) == free.end();
        opt.statistics = false;
        opt.max_iterations = 30;
        Parameters p = start;
        double least_weight = 1; // the smallest Cauchy factor of the last reweighting
        try {
            for (int round = 0; round < 6; round++) {
                // The first round checks the problem; the others adjust the same points reweighted.
                Result r = round == 0 ? adjust(w, p, opt) : adjust_known_ids(w, p, opt);
                if (!r.parameters.intrinsics.allFinite() || !(r.parameters.intrinsics(FX) > 0) ||
                    !(r.parameters.intrinsics(FY) > 0))
                    break;
                p = r.parameters;
                // Normalised residuals at the new estimate, the robust scale, the new weights.
                std::vector<double> e;
                std::vector<std::vector<double>> ek(problem.images.size());
                const zc_intrinsics in = to_zc(p.intrinsics, problem.r0);
                for (size_t j = 0; j < problem.images.size(); j++) {
                    PoseFrame frame;
                    if (make_pose_frame(p.poses[j], &frame) != ZC_OK)
                        throw InputError("pose not finite");
                    for (const auto &pt : problem.images[j].points) {
                        Eigen::Vector2d v;
                        double n = INFINITY; // behind the camera: the worst residual
                        if (collinearity(in, frame, pt.X, pt.x, &v, nullptr, nullptr) == ZC_OK)
                            n = v.norm() * std::sqrt(pt.weight);
                        ek[j].push_back(n);
                        e.push_back(n);
                    }
                }
                double s = 1.4826 * median(e) / std::sqrt(2.0);
                if (!(s > 0) || !std::isfinite(s))
                    break; // exact data: nothing to reweight
                least_weight = 1;
                for (size_t j = 0; j < problem.images.size(); j++)
                    for (size_t i = 0; i < problem.images[j].points.size(); i++) {
                        double t = ek[j][i] / (kCauchy * s);
                        double f = std::isfinite(t) ? 1 / (1 + t * t) : 0;
                        least_weight = std::min(least_weight, f);
                        w.images[j].points[i].weight = problem.images[j].points[i].weight * std::max(f, kFloor);
                    }
                // After the first round (least squares on the consensus) every point within
                // about 7 robust sigmas and none set aside: the data show no gross blunder (a
                // least-squares fit of thousands of points leaves nearly all of a blunder in its
                // own residual), and the closed form is the start (below). The other rounds
                // would only refine an estimate that is then not used.
                if (round == 0 && least_weight > 0.1 && !any_set_aside(inlier))
                    return start;
            }
            // No point was found far out (every point within about 7 robust sigmas, weight
            // > 0.1) and the consensus step set none aside: the data show no gross blunder, and
            // the closed form is the better start. The reweighted estimate, with distortion held
            // at zero, can sit far along a weakly determined direction (one image at the tele
            // end: x0 correlated 0.99 with beta), where the least squares needs many more
            // iterations to come back.
            if (least_weight > 0.1 && !any_set_aside(inlier))
                return start;
            return p;
        } catch (const InputError &) {
            continue; // not determined with this free set (or a point behind the camera): next
        }
    }
    return start;
}

} // namespace

ImageSize parse_image_size(const std::string &text)
{
    if (const auto s = cli::parse_size(text))
        return {s->first, s->second};
    throw UsageError("--image-size: '" + text + "' is not WIDTHxHEIGHT in pixels");
}

} // namespace zc::adjust
