#include "adjust/opencv_export.h"
#include "linalg/dense.h"

#include <cfloat>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "adjust/collinearity.h"
#include "cli/parallel.h"

namespace zc::adjust {

OpenCvModel to_opencv(const Parameters &params, double r0, ImageSize size, int grid)
{
    OpenCvModel m;
    const Intrinsics &p = params.intrinsics;
    const double fx = p(FX), fy = p(FY), cx = p(X0), cy = (size.height - 1) - p(Y0);
    m.camera_matrix << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    const zc_intrinsics in = to_zc(p, r0);
    const int n = grid * grid;
    Eigen::MatrixXd A(2 * n, 5);
    Eigen::VectorXd b(2 * n);
    for (int i = 0; i < grid; i++)
        for (int j = 0; j < grid; j++) {
            const double x = (size.width - 1) * double(i) / (grid - 1);
            const double y = (size.height - 1) * double(j) / (grid - 1);
            zc_real xu, yu;
            if (zc_undistort_point(&in, x, y, &xu, &yu) != ZC_OK)
                throw InputError("OpenCV export: the distortion is not finite at pixel (" + std::to_string(x) +
                                 ", " + std::to_string(y) + ")");
            // OpenCV normalised ideal coordinates and observed pixel.
            const double xn = (xu - p(X0)) / fx, yn = (p(Y0) - yu) / fy;
            const double u = x, v = (size.height - 1) - y;
            const double r2 = xn * xn + yn * yn;
            const int k = i * grid + j;
            A.row(2 * k) << fx * xn * r2, fx * xn * r2 * r2, fx * 2 * xn * yn, fx * (r2 + 2 * xn * xn),
                fx * xn * r2 * r2 * r2;
            b(2 * k) = u - cx - fx * xn;
            A.row(2 * k + 1) << fy * yn * r2, fy * yn * r2 * r2, fy * (r2 + 2 * yn * yn), fy * 2 * xn * yn,
                fy * yn * r2 * r2 * r2;
            b(2 * k + 1) = v - cy - fy * yn;
        }
    m.distortion = linalg::least_squares(A, b);
    if (!m.distortion.allFinite())
        throw InputError("OpenCV export: the distortion fit is not finite");
    Eigen::VectorXd res = A * m.distortion - b;
    m.grid_points = n;
    double sum = 0, worst = 0;
    for (int k = 0; k < n; k++) {
        double e2 = res(2 * k) * res(2 * k) + res(2 * k + 1) * res(2 * k + 1);
        sum += e2;
        worst = std::max(worst, std::sqrt(e2));
    }
    m.fit_rms = std::sqrt(sum / n);
    m.fit_max = worst;
    for (const Pose &pose : params.poses) {
        PoseFrame f;
        if (make_pose_frame(pose, &f) != ZC_OK)
            throw InputError("OpenCV export: non-finite pose");
        Eigen::Matrix3d Rcv = Eigen::Vector3d(1, -1, -1).asDiagonal() * f.R;
        cv::Matx33d R;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                R(r, c) = Rcv(r, c);
        cv::Vec3d rv;
        cv::Rodrigues(R, rv);
        m.rvecs.emplace_back(rv[0], rv[1], rv[2]);
        m.tvecs.push_back(-Rcv * f.T);
    }
    return m;
}

namespace {

// cv::projectPoints' distortion (without thin prism or tilt) of a normalised ideal point
// (x, y): the distorted normalised point (xd, yd), the terms the coefficients' derivatives
// need, and, when asked, d(xd, yd)/d(x, y) (symmetric off-diagonal: dyd_dx = dxd_dy). One
// implementation for the projection with its Jacobian and for the inverse (opencv_rays).
struct OpenCvCoefficients {
    double k1, k2, p1, p2, k3, k4, k5, k6;
    OpenCvCoefficients(const double *D, int ncoef)
        : k1(D[0]), k2(D[1]), p1(D[2]), p2(D[3]), k3(D[4]), k4(ncoef == 8 ? D[5] : 0), k5(ncoef == 8 ? D[6] : 0),
          k6(ncoef == 8 ? D[7] : 0)
    {
    }
};

struct OpenCvDistorted {
    double r2, r4, r6, den, rad, a1, a2, a3, xd, yd;
    double dxd_dx = 0, dxd_dy = 0, dyd_dy = 0;
};

inline OpenCvDistorted opencv_distort(const OpenCvCoefficients &c, double x, double y, bool derivatives)
{
    OpenCvDistorted o;
    o.r2 = x * x + y * y, o.r4 = o.r2 * o.r2, o.r6 = o.r4 * o.r2;
    const double num = 1 + c.k1 * o.r2 + c.k2 * o.r4 + c.k3 * o.r6;
    o.den = 1 / (1 + c.k4 * o.r2 + c.k5 * o.r4 + c.k6 * o.r6);
    o.rad = num * o.den;
    o.a1 = 2 * x * y, o.a2 = o.r2 + 2 * x * x, o.a3 = o.r2 + 2 * y * y;
    o.xd = x * o.rad + c.p1 * o.a1 + c.p2 * o.a2;
    o.yd = y * o.rad + c.p1 * o.a3 + c.p2 * o.a1;
    if (derivatives) {
        // d rad / d r2
        const double dnum = c.k1 + 2 * c.k2 * o.r2 + 3 * c.k3 * o.r4, dden = c.k4 + 2 * c.k5 * o.r2 + 3 * c.k6 * o.r4;
        const double drad = (dnum - o.rad * dden) * o.den;
        o.dxd_dx = o.rad + 2 * x * x * drad + 2 * c.p1 * y + 6 * c.p2 * x;
        o.dxd_dy = 2 * x * y * drad + 2 * c.p1 * x + 2 * c.p2 * y;
        o.dyd_dy = o.rad + 2 * y * y * drad + 6 * c.p1 * y + 2 * c.p2 * x;
    }
    return o;
}

} // namespace

void project_opencv(const double *X, std::size_t n, const double rvec[3], const double tvec[3], const double K4[4],
                    const double *D, int ncoef, double *uv, double *J)
{
    // R and dR/drvec from OpenCV's own Rodrigues (3 x 9: row k is d vec(R)/d r_k, R row-major).
    cv::Matx33d R;
    cv::Matx<double, 3, 9> dR;
    cv::Rodrigues(cv::Vec3d(rvec[0], rvec[1], rvec[2]), R, dR);
    const double fx = K4[0], fy = K4[1], cx = K4[2], cy = K4[3];
    const OpenCvCoefficients co(D, ncoef);
    const int cols = 10 + ncoef;
    for (std::size_t i = 0; i < n; i++) {
        const double *w = X + 3 * i;
        const double Xc = R(0, 0) * w[0] + R(0, 1) * w[1] + R(0, 2) * w[2] + tvec[0];
        const double Yc = R(1, 0) * w[0] + R(1, 1) * w[1] + R(1, 2) * w[2] + tvec[1];
        const double Zc = R(2, 0) * w[0] + R(2, 1) * w[1] + R(2, 2) * w[2] + tvec[2];
        const double iz = Zc != 0 ? 1 / Zc : 1; // as cv::projectPoints
        const double x = Xc * iz, y = Yc * iz;
        const OpenCvDistorted o = opencv_distort(co, x, y, J != nullptr);
        const double r2 = o.r2, r4 = o.r4, r6 = o.r6, den = o.den, rad = o.rad, a1 = o.a1, a2 = o.a2, a3 = o.a3;
        const double xd = o.xd, yd = o.yd;
        uv[2 * i] = fx * xd + cx;
        uv[2 * i + 1] = fy * yd + cy;
        if (!J)
            continue;
        double *ju = J + (2 * i) * cols, *jv = ju + cols;
        const double dxd_dx = o.dxd_dx, dxd_dy = o.dxd_dy, dyd_dx = o.dxd_dy, dyd_dy = o.dyd_dy;
        // d(u, v) / d(Xc, Yc, Zc): through x = Xc/Zc, y = Yc/Zc
        const double dx[3] = {iz, 0, -x * iz}, dy[3] = {0, iz, -y * iz};
        double du[3], dv[3];
        for (int c = 0; c < 3; c++) {
            du[c] = fx * (dxd_dx * dx[c] + dxd_dy * dy[c]);
            dv[c] = fy * (dyd_dx * dx[c] + dyd_dy * dy[c]);
        }
        for (int k = 0; k < 3; k++) { // rvec
            double dXc[3];
            for (int r = 0; r < 3; r++)
                dXc[r] = dR(k, 3 * r) * w[0] + dR(k, 3 * r + 1) * w[1] + dR(k, 3 * r + 2) * w[2];
            ju[k] = du[0] * dXc[0] + du[1] * dXc[1] + du[2] * dXc[2];
            jv[k] = dv[0] * dXc[0] + dv[1] * dXc[1] + dv[2] * dXc[2];
        }
        for (int k = 0; k < 3; k++) { // tvec
            ju[3 + k] = du[k];
            jv[3 + k] = dv[k];
        }
        ju[6] = xd, ju[7] = 0, ju[8] = 1, ju[9] = 0;
        jv[6] = 0, jv[7] = yd, jv[8] = 0, jv[9] = 1;
        // k1 k2 p1 p2 k3 [k4 k5 k6]
        const double xr = x * den, yr = y * den;
        ju[10] = fx * xr * r2, jv[10] = fy * yr * r2;
        ju[11] = fx * xr * r4, jv[11] = fy * yr * r4;
        ju[12] = fx * a1, jv[12] = fy * a3;
        ju[13] = fx * a2, jv[13] = fy * a1;
        ju[14] = fx * xr * r6, jv[14] = fy * yr * r6;
        if (ncoef == 8) {
            const double xq = -x * rad * den, yq = -y * rad * den;
            ju[15] = fx * xq * r2, jv[15] = fy * yq * r2;
            ju[16] = fx * xq * r4, jv[16] = fy * yq * r4;
            ju[17] = fx * xq * r6, jv[17] = fy * yq * r6;
        }
    }
}

namespace {

cv::Matx33d to_cv(const Eigen::Matrix3d &K)
{
    cv::Matx33d out;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            out(r, c) = K(r, c);
    return out;
}

std::vector<double> to_vec(const Eigen::VectorXd &v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// The views in OpenCV's frame: world points and observed (u, v).
struct CvViews {
    std::vector<std::vector<cv::Point3d>> X;
    std::vector<std::vector<cv::Point2d>> uv;
};

CvViews views_of(const Problem &problem, ImageSize size)
{
    CvViews v;
    for (const Image &im : problem.images) {
        v.X.emplace_back();
        v.uv.emplace_back();
        for (const ImagePoint &p : im.points) {
            v.X.back().emplace_back(p.X(0), p.X(1), p.X(2));
            v.uv.back().emplace_back(p.x(0), (size.height - 1) - p.x(1));
        }
    }
    return v;
}

// rms and per-view rms of `m` over the views, with cv::projectPoints in double.
void measure(const CvViews &v, OpenCvModel &m)
{
    const cv::Matx33d K = to_cv(m.camera_matrix);
    const std::vector<double> D = to_vec(m.distortion);
    double sum = 0;
    int n = 0;
    m.rms_view.clear();
    for (size_t j = 0; j < v.X.size(); j++) {
        std::vector<cv::Point2d> proj;
        cv::Vec3d rv(m.rvecs[j](0), m.rvecs[j](1), m.rvecs[j](2)), tv(m.tvecs[j](0), m.tvecs[j](1), m.tvecs[j](2));
        cv::projectPoints(v.X[j], rv, tv, K, D, proj);
        double s = 0;
        for (size_t k = 0; k < proj.size(); k++) {
            const cv::Point2d e = proj[k] - v.uv[j][k];
            s += e.dot(e);
        }
        m.rms_view.push_back(proj.empty() ? 0 : std::sqrt(s / double(proj.size())));
        sum += s;
        n += int(proj.size());
    }
    m.points = n;
    m.rms = n ? std::sqrt(sum / n) : 0;
}

} // namespace

// OpenCV's ray (normalised ideal coordinates) of each pixel under `m`'s K and D: the inverse
// of cv::projectPoints' distortion, by Newton's method from the distorted point (the Jacobian
// as in project_opencv), to 1e-15 in normalised units within 30 steps. A pixel where Newton
// does not converge (a model that folds over there) is left to cv::undistortPoints' fixed-point
// iteration (100 steps), which is what it was before: on converging points the two agree to
// double precision, and Newton takes 3-5 steps where the fixed point took up to 100 (6 ms for
// a 33 x 33 grid).
std::vector<cv::Point2d> opencv_rays(const std::vector<cv::Point2d> &pixels, const OpenCvModel &m)
{
    const double fx = m.camera_matrix(0, 0), fy = m.camera_matrix(1, 1);
    const double cx = m.camera_matrix(0, 2), cy = m.camera_matrix(1, 2);
    const OpenCvCoefficients co(m.distortion.data(), int(m.distortion.size()));
    std::vector<cv::Point2d> rays(pixels.size());
    std::vector<cv::Point2d> left; // pixels Newton did not converge on
    std::vector<size_t> left_index;
    for (size_t i = 0; i < pixels.size(); i++) {
        const double xd = (pixels[i].x - cx) / fx, yd = (pixels[i].y - cy) / fy;
        double x = xd, y = yd;
        bool converged = false;
        for (int it = 0; it < 30 && !converged; it++) {
            const OpenCvDistorted o = opencv_distort(co, x, y, true);
            const double fu = o.xd - xd, fv = o.yd - yd;
            const double a = o.dxd_dx, b = o.dxd_dy, d = o.dyd_dy;
            const double det = a * d - b * b;
            if (!(det > 0) || !std::isfinite(det))
                break; // folded (or not finite) here
            const double dx = (d * fu - b * fv) / det, dy = (a * fv - b * fu) / det;
            x -= dx;
            y -= dy;
            converged = std::fabs(dx) + std::fabs(dy) <= 1e-15 * (1 + std::fabs(x) + std::fabs(y));
        }
        if (converged && std::isfinite(x) && std::isfinite(y)) {
            rays[i] = cv::Point2d(x, y);
        } else {
            left.push_back(pixels[i]);
            left_index.push_back(i);
        }
    }
    if (!left.empty()) {
        std::vector<cv::Point2d> fixed_point;
        cv::undistortPoints(left, fixed_point, to_cv(m.camera_matrix), to_vec(m.distortion), cv::noArray(),
                            cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14));
        for (size_t k = 0; k < left.size(); k++)
            rays[left_index[k]] = fixed_point[k];
    }
    return rays;
}

namespace {

// zoomcal's own fit, what every candidate export is compared with: its projection of each
// observed point (OpenCV's pixel frame; `valid` false where zc_project fails) and its ray of
// each node of a 33 x 33 grid of pixels over the image. The same for every candidate, so
// computed once.
struct ZoomcalReference {
    std::vector<std::vector<cv::Point2d>> proj; // per view, per point
    std::vector<std::vector<char>> valid;
    std::vector<cv::Point3d> rays;   // normalised, z = 1
    std::vector<cv::Point2d> pixels; // the grid nodes, OpenCV's pixel frame
};

ZoomcalReference reference_of(const Problem &problem, const Parameters &params, const CvViews &v, ImageSize size)
{
    ZoomcalReference z;
    const zc_intrinsics in = to_zc(params.intrinsics, problem.r0);
    const size_t m_views = v.X.size();
    size_t points = 0;
    for (const auto &X : v.X)
        points += X.size();
    z.proj.resize(m_views);
    z.valid.resize(m_views);
    cli::parallel_for(m_views, cli::jobs_for_points(points), [&](size_t j) {
        const zc_pose pose = to_zc(params.poses[j]);
        z.proj[j].resize(v.X[j].size());
        z.valid[j].assign(v.X[j].size(), 0);
        for (size_t k = 0; k < v.X[j].size(); k++) {
            zc_real X[3] = {v.X[j][k].x, v.X[j][k].y, v.X[j][k].z}, x, y;
            if (zc_project(&in, &pose, X, &x, &y) != ZC_OK)
                continue;
            z.proj[j][k] = cv::Point2d(x, (size.height - 1) - y);
            z.valid[j][k] = 1;
        }
    });
    const int grid = 33;
    const Intrinsics &p = params.intrinsics;
    for (int i = 0; i < grid; i++)
        for (int k = 0; k < grid; k++) {
            const double x = (size.width - 1) * double(i) / (grid - 1);
            const double y = (size.height - 1) * double(k) / (grid - 1);
            zc_real xu, yu;
            if (zc_undistort_point(&in, x, y, &xu, &yu) != ZC_OK)
                continue;
            z.rays.emplace_back((xu - p(X0)) / p(FX), (p(Y0) - yu) / p(FY), 1.0);
            z.pixels.emplace_back(x, (size.height - 1) - y);
        }
    return z;
}

// The export against zoomcal's own fit: at the observed points (each with its own poses) and
// over the image (zoomcal's rays of a grid of pixels through the export's K and D).
void compare(const ZoomcalReference &z, const CvViews &v, OpenCvModel &m)
{
    const cv::Matx33d K = to_cv(m.camera_matrix);
    const std::vector<double> D = to_vec(m.distortion);
    // Per view on every core for a large problem, summed in view order (as one thread does).
    const size_t m_views = v.X.size();
    std::vector<double> view_sum(m_views, 0), view_worst(m_views, 0);
    std::vector<int> view_n(m_views, 0);
    size_t points = 0;
    for (const auto &X : v.X)
        points += X.size();
    cli::parallel_for(m_views, cli::jobs_for_points(points), [&](size_t j) {
        std::vector<cv::Point2d> proj;
        cv::Vec3d rv(m.rvecs[j](0), m.rvecs[j](1), m.rvecs[j](2)), tv(m.tvecs[j](0), m.tvecs[j](1), m.tvecs[j](2));
        cv::projectPoints(v.X[j], rv, tv, K, D, proj);
        for (size_t k = 0; k < proj.size(); k++) {
            if (!z.valid[j][k])
                continue;
            const double e = cv::norm(proj[k] - z.proj[j][k]);
            view_sum[j] += e * e;
            view_worst[j] = std::max(view_worst[j], e);
            view_n[j]++;
        }
    });
    double sum = 0, worst = 0;
    int n = 0;
    for (size_t j = 0; j < m_views; j++) {
        sum += view_sum[j];
        worst = std::max(worst, view_worst[j]);
        n += view_n[j];
    }
    m.vs_zoomcal_rms = n ? std::sqrt(sum / n) : 0;
    m.vs_zoomcal_max = worst;
    const std::vector<cv::Point3d> &rays = z.rays;
    const std::vector<cv::Point2d> &pixels = z.pixels;
    std::vector<cv::Point2d> proj;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, proj);
    sum = worst = 0;
    for (size_t k = 0; k < proj.size(); k++) {
        const double e = cv::norm(proj[k] - pixels[k]);
        sum += e * e;
        worst = std::max(worst, e);
    }
    m.raw_image_rms = proj.empty() ? 0 : std::sqrt(sum / double(proj.size()));
    m.raw_image_max = worst;
    // The same with the export's K re-aligned to zoomcal's rays (the lens's shape alone): the
    // export's ray of each pixel (its undistortion) against zoomcal's, after the per-axis
    // scale and offset (a change of fx, fy, cx, cy) that fits them best; residual in px.
    const std::vector<cv::Point2d> cv_rays = opencv_rays(pixels, m);
    const size_t n_r = rays.size();
    Eigen::MatrixXd Ax(n_r, 2), Ay(n_r, 2);
    Eigen::VectorXd bx(n_r), by(n_r);
    for (size_t k = 0; k < n_r; k++) {
        Ax.row(long(k)) << rays[k].x, 1;
        Ay.row(long(k)) << rays[k].y, 1;
        bx(long(k)) = cv_rays[k].x;
        by(long(k)) = cv_rays[k].y;
    }
    const Eigen::Vector2d sx = linalg::least_squares(Ax, bx), sy = linalg::least_squares(Ay, by);
    const Eigen::VectorXd ex = (Ax * sx - bx) * m.camera_matrix(0, 0), ey = (Ay * sy - by) * m.camera_matrix(1, 1);
    sum = worst = 0;
    for (size_t k = 0; k < n_r; k++) {
        const double e = std::hypot(ex(long(k)), ey(long(k)));
        if (!std::isfinite(e)) {
            worst = HUGE_VAL;
            continue;
        }
        sum += e * e;
        worst = std::max(worst, e);
    }
    m.image_rms = n_r ? std::sqrt(sum / double(n_r)) : 0;
    m.image_max = worst;
}

// OpenCV's model adjusted to the views from `start` (its K, D and poses) with `flags`'
// meaning (cv::calibrateCamera's CALIB_FIX_PRINCIPAL_POINT, CALIB_FIX_FOCAL_LENGTH,
// CALIB_FIX_K1..K3, CALIB_ZERO_TANGENT_DIST, CALIB_RATIONAL_MODEL): the same least squares as
// cv::calibrateCamera (unweighted reprojection error, the Jacobians of cv::projectPoints), by
// Levenberg-Marquardt with the poses eliminated per view (Schur complement), so a step costs
// O(points) and one small solve instead of an SVD of every parameter at once.
//
// NC coefficients (5 or 8), NI = 4 + NC intrinsics (fx fy cx cy, then D). Per view the rows
// of [J_pose J_intrinsics e] (2n x (11 + NC), project_opencv's column order with the residual
// last) are stacked and one symmetric rank-2n update gives the view's blocks V_j, W_j, its
// share of U and both gradients; nothing of the size of all parameters is ever formed.
// `abandon_above` > 0: the fit stops as soon as an accepted step takes a distortion
// coefficient beyond it in magnitude (see adjust_opencv: such a rational fit is not taken).
template <int NC>
OpenCvModel run_calibrate(const CvViews &v, const OpenCvModel &start, int flags, double abandon_above)
{
    constexpr int NI = 4 + NC;    // intrinsics
    constexpr int NB = 6 + NI;    // one view's unknowns: rvec, tvec, then the intrinsics
    using VecI = Eigen::Matrix<double, NI, 1>;
    using MatI = Eigen::Matrix<double, NI, NI>;
    using MatIx6 = Eigen::Matrix<double, NI, 6>;
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    OpenCvModel m = start;
    m.distortion = Eigen::VectorXd::Zero(NC);
    for (int k = 0; k < std::min<int>(NC, int(start.distortion.size())); k++)
        m.distortion(k) = start.distortion(k);
    bool fixed[NI] = {};
    if (flags & cv::CALIB_FIX_FOCAL_LENGTH)
        fixed[0] = fixed[1] = true;
    if (flags & cv::CALIB_FIX_PRINCIPAL_POINT)
        fixed[2] = fixed[3] = true;
    if (flags & cv::CALIB_FIX_K1)
        fixed[4] = true;
    if (flags & cv::CALIB_FIX_K2)
        fixed[5] = true;
    if (flags & cv::CALIB_ZERO_TANGENT_DIST)
        fixed[6] = fixed[7] = true;
    if (flags & cv::CALIB_FIX_K3)
        fixed[8] = true;
    if (NC == 8 && (flags & cv::CALIB_FIX_K1) && (flags & cv::CALIB_FIX_K2) && (flags & cv::CALIB_FIX_K3))
        for (int k = 9; k < NI; k++)
            fixed[k] = true;
    for (int k = 4; k < NI; k++)
        if (fixed[k])
            m.distortion(k - 4) = 0;
    // The parameters: the intrinsics, then rvec, tvec per view.
    VecI in;
    in << m.camera_matrix(0, 0), m.camera_matrix(1, 1), m.camera_matrix(0, 2), m.camera_matrix(1, 2), m.distortion;
    const size_t m_views = v.X.size();
    std::vector<Vec6> pose(m_views);
    for (size_t j = 0; j < m_views; j++)
        pose[j] << m.rvecs[j], m.tvecs[j];
    size_t points = 0;
    for (const auto &X : v.X)
        points += X.size();
    const int jobs = cli::jobs_for_points(points);
    // Converged, as zoomcal's adjustment (Options::sigma_tolerance), once a step lowers the cost
    // by less than 1e-6 sigma0^2: a Gauss-Newton step's gain is d'N d, so every parameter then
    // moved by less than 1e-3 of its standard deviation, and further steps change nothing a
    // user could measure. (Or by 1e-14 of the cost, double precision, on exact data.)
    int free_params = 6 * int(m_views);
    for (int k = 0; k < NI; k++)
        free_params += !fixed[k];
    const double redundancy = std::max(1.0, 2.0 * double(points) - free_params);
    static_assert(sizeof(cv::Point3d) == 3 * sizeof(double), "cv::Point3d is x, y, z");
    static_assert(sizeof(cv::Point2d) == 2 * sizeof(double), "cv::Point2d is x, y");
    // The residuals (projection - observed) of view j at (p, ps) into uv (2n); with `jac`, its
    // Jacobian rows as well (row-major, NB columns). Returns the view's sum of squares.
    auto view = [&](size_t j, const VecI &p, const Vec6 &ps, double *uv, double *jac) {
        const std::vector<cv::Point3d> &X = v.X[j];
        const size_t n = X.size();
        const double K4[4] = {p(0), p(1), p(2), p(3)};
        const double rv[3] = {ps(0), ps(1), ps(2)}, tv[3] = {ps(3), ps(4), ps(5)};
        project_opencv(n ? &X[0].x : nullptr, n, rv, tv, K4, p.data() + 4, NC, uv, jac);
        const double *obs = n ? &v.uv[j][0].x : nullptr;
        double c = 0;
        for (size_t k = 0; k < 2 * n; k++) {
            uv[k] -= obs[k];
            c += uv[k] * uv[k];
        }
        return c;
    };
    // The views on every core (cli::parallel_for), summed in view order: the same sums as one
    // thread's.
    std::vector<double> view_cost(m_views);
    auto cost_of = [&](const VecI &p, const std::vector<Vec6> &ps) {
        cli::parallel_for(m_views, jobs, [&](size_t j) {
            std::vector<double> uv(2 * v.X[j].size());
            view_cost[j] = view(j, p, ps[j], uv.data(), nullptr);
        });
        double c = 0;
        for (size_t j = 0; j < m_views; j++)
            c += view_cost[j];
        return c;
    };
    // Lower triangle of [J e]'[J e] of each view: J'J in the top-left NB x NB, e'J in row NB.
    std::vector<Eigen::Matrix<double, NB + 1, NB + 1>> L(m_views);
    auto normal_of = [&](size_t j) {
        const size_t n = v.X[j].size();
        const Eigen::Index rows = Eigen::Index(2 * n);
        std::vector<double> uv(2 * n), jac(2 * n * NB);
        view(j, in, pose[j], uv.data(), jac.data());
        Eigen::Matrix<double, Eigen::Dynamic, NB + 1> stack(rows, NB + 1);
        stack.leftCols(NB) = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, NB, Eigen::RowMajor>>(jac.data(), rows, NB);
        stack.col(NB) = Eigen::Map<const Eigen::VectorXd>(uv.data(), rows);
        L[j].setZero();
        linalg::add_gram_lower(L[j], stack);
    };
    // The 5 coefficients start as Gauss-Newton (lambda 0, damped only when a step fails, as
    // zoomcal's own adjustment): from the conversion of a converged fit it takes 2-3 steps where
    // a damping of 1e-3 shrinking by 10 a step took 5 (the damping holds back the strongly
    // correlated k1, k2, k3). The rational model keeps the damped start: undamped, its steps run
    // into the valley where numerator and denominator cancel and creep along it.
    double cost = cost_of(in, pose), lambda = NC == 5 ? 0 : 1e-3;
    std::vector<double> history; // the cost after each accepted step
    std::vector<Mat6> V(m_views), Vinv(m_views);
    std::vector<MatIx6> W(m_views);
    std::vector<Vec6> be(m_views);
    std::vector<Vec6> pose2(m_views);
    for (int it = 0; it < 200 && std::isfinite(cost); it++) {
        MatI U = MatI::Zero();
        VecI bi = VecI::Zero();
        cli::parallel_for(m_views, jobs, normal_of);
        for (size_t j = 0; j < m_views; j++) {
            const Eigen::Matrix<double, NB, NB> H =
                L[j].template topLeftCorner<NB, NB>().template selfadjointView<Eigen::Lower>();
            V[j] = H.template topLeftCorner<6, 6>();
            W[j] = H.template bottomLeftCorner<NI, 6>();
            U += H.template bottomRightCorner<NI, NI>();
            be[j] = -L[j].template block<1, 6>(NB, 0).transpose();
            bi -= L[j].template block<1, NI>(NB, 6).transpose();
        }
        // A fixed parameter has a zero column: no row or column in U, W and the gradient.
        for (int k = 0; k < NI; k++)
            if (fixed[k]) {
                U.row(k).setZero();
                U.col(k).setZero();
                U(k, k) = 1;
                bi(k) = 0;
                for (auto &Wj : W)
                    Wj.row(k).setZero();
            }
        bool accepted = false;
        for (int tries = 0; tries < 20 && !accepted; tries++) {
            MatI S = U;
            S.diagonal() *= 1 + lambda;
            VecI rhs = bi;
            for (size_t j = 0; j < m_views; j++) {
                Mat6 Vd = V[j];
                Vd.diagonal() *= 1 + lambda;
                Vd.diagonal().array() += 1e-12;
                Vinv[j] = linalg::symmetric_inverse(Vd);
                const MatIx6 WV = W[j] * Vinv[j];
                S.noalias() -= WV * W[j].transpose();
                rhs.noalias() -= WV * be[j];
            }
            const VecI di = linalg::symmetric_solve(S, rhs);
            const VecI in2 = in + di;
            for (size_t j = 0; j < m_views; j++)
                pose2[j] = pose[j] + Vinv[j] * (be[j] - W[j].transpose() * di);
            const double c2 = di.allFinite() ? cost_of(in2, pose2) : HUGE_VAL;
            if (c2 < cost) {
                const double gain = cost - c2;
                in = in2;
                pose.swap(pose2);
                cost = c2;
                lambda = NC == 5 && lambda < 1e-7 ? 0 : std::max(lambda / 10, 1e-12);
                accepted = true;
                if (gain <= 1e-14 * cost + 1e-300 || gain <= 1e-6 * cost / redundancy)
                    it = 1 << 20; // converged
            } else {
                lambda = lambda == 0 ? 1e-4 : lambda * 10;
            }
        }
        if (!accepted)
            break; // no step reduces the cost: at the minimum to double precision
        if (abandon_above > 0 && !(in.template tail<NC>().cwiseAbs().maxCoeff() <= abandon_above))
            break;
        // Stalled: the rational model's numerator and denominator nearly cancel, and LM then creeps
        // along a curved valley for hundreds of steps that change the rms in its 7th digit. Ten
        // steps that together lower the cost by less than 1e-7 of it (the rms by 5e-8) end it.
        history.push_back(cost);
        if (history.size() > 10 && history[history.size() - 11] - cost < 1e-7 * cost)
            break;
    }
    m.camera_matrix << in(0), 0, in(2), 0, in(1), in(3), 0, 0, 1;
    m.distortion = in.template tail<NC>();
    for (size_t j = 0; j < m_views; j++) {
        m.rvecs[j] = pose[j].template head<3>();
        m.tvecs[j] = pose[j].template tail<3>();
    }
    if (!m.camera_matrix.allFinite() || !m.distortion.allFinite())
        throw InputError("OpenCV export: the adjustment of OpenCV's model did not give finite values");
    m.adjusted = true;
    m.flags = flags | (NC == 8 ? cv::CALIB_RATIONAL_MODEL : 0);
    measure(v, m);
    return m;
}

} // namespace

// Largest |k1..k6| of a rational model taken (normalised coordinates; real wide-angle lenses
// need tens at most).
constexpr double kRationalMaxCoefficient = 1000;

OpenCvModel adjust_opencv(const Problem &problem, const Parameters &params, const FixedMask &fixed, ImageSize size)
{
    if (size.width <= 0 || size.height <= 0)
        throw InputError("OpenCV export: the image size is unknown");
    OpenCvModel start = to_opencv(params, problem.r0, size);
    const CvViews v = views_of(problem, size);
    measure(v, start);
    const double start_rms = start.rms;
    const Intrinsics &p = params.intrinsics;
    int flags = cv::CALIB_USE_INTRINSIC_GUESS;
    if (fixed.intrinsics(X0) && fixed.intrinsics(Y0))
        flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
    if (fixed.intrinsics(FX) && fixed.intrinsics(FY))
        flags |= cv::CALIB_FIX_FOCAL_LENGTH;
    bool no_radial = true, no_tangential = true;
    for (int k : {A1, A2, A3})
        no_radial = no_radial && fixed.intrinsics(k) && p(k) == 0;
    for (int k : {P1, P2})
        no_tangential = no_tangential && fixed.intrinsics(k) && p(k) == 0;
    if (no_radial) {
        flags |= cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3;
        start.distortion(0) = start.distortion(1) = start.distortion(4) = 0;
    }
    if (no_tangential) {
        flags |= cv::CALIB_ZERO_TANGENT_DIST;
        start.distortion(2) = start.distortion(3) = 0;
    }
    OpenCvModel m = run_calibrate<5>(v, start, flags, 0);
    m.start_rms = start_rms;
    const ZoomcalReference zref = reference_of(problem, params, v, size);
    compare(zref, v, m);
    // How far a model is from zoomcal's fit: at the observed points, and over the whole image
    // (where outside the observed region both models extrapolate).
    auto distance = [](const OpenCvModel &c) { return std::max(c.vs_zoomcal_rms, c.image_rms); };
    char buf[400];
    if (distance(m) > OpenCvModel::kFollowPx && !no_radial) {
        OpenCvModel r = run_calibrate<8>(v, m, flags | cv::CALIB_RATIONAL_MODEL, kRationalMaxCoefficient);
        r.start_rms = start_rms;
        compare(zref, v, r);
        // The rational model's numerator and denominator can nearly cancel (k1 ~ k4, k2 ~ k5, ...,
        // coefficients of 1e3-1e6): such a fit follows the lens only where the points are, and
        // its coefficients mean nothing between two settings of a table. It is also not taken
        // where it follows zoomcal's fit worse at the observed points than the 5 coefficients,
        // only better in the corners both models extrapolate to. Once a step of the fit takes a
        // coefficient beyond kRationalMaxCoefficient, the fit is in that valley (each accepted
        // step lowers the cost, and the cost keeps falling along the cancellation, by 1e-4 of it
        // over a hundred more steps that take the coefficients to 1e6): it stops there.
        double largest = 0;
        for (int k = 0; k < 8; k++)
            largest = std::max(largest, std::fabs(r.distortion(k)));
        const bool degenerate = !(largest <= kRationalMaxCoefficient);
        const bool worse_at_points = r.vs_zoomcal_rms > 1.1 * m.vs_zoomcal_rms + 1e-4;
        if (degenerate || worse_at_points) {
            std::snprintf(buf, sizeof buf,
                          "the rational model (8) was fitted and not taken: %s (%.3g px rms at the points against "
                          "%.3g for the 5 coefficients; largest coefficient %.3g): the 5 coefficients are exported",
                          degenerate ? "its numerator and denominator cancel" : "it follows the points worse",
                          r.vs_zoomcal_rms, m.vs_zoomcal_rms, largest);
            m.note = buf;
        } else if (distance(r) < 0.9 * distance(m)) {
            std::snprintf(buf, sizeof buf,
                          "OpenCV's 5 coefficients follow zoomcal's fit to %.3g px rms at the points, %.3g px over "
                          "the image (K aligned); the rational model (8) to %.3g and %.3g px: exported",
                          m.vs_zoomcal_rms, m.image_rms, r.vs_zoomcal_rms, r.image_rms);
            r.note = buf;
            m = r;
        } else {
            std::snprintf(buf, sizeof buf,
                          "the rational model (8) follows no better (%.3g px rms at the points, %.3g over the image) "
                          "than the 5 coefficients: they are exported",
                          r.vs_zoomcal_rms, r.image_rms);
            m.note = buf;
        }
    }
    m.follows = distance(m) <= OpenCvModel::kFollowPx;
    if (!m.follows) {
        std::snprintf(buf, sizeof buf,
                      "%s%sOpenCV's model cannot represent this lens as zoomcal's fit does to %.2g px: %.3g px rms "
                      "(max %.3g) at the observed points, %.3g px rms (max %.3g) over the image (K aligned)",
                      m.note.c_str(), m.note.empty() ? "" : "; ", OpenCvModel::kFollowPx, m.vs_zoomcal_rms,
                      m.vs_zoomcal_max, m.image_rms, m.image_max);
        m.note = buf;
    }
    return m;
}

} // namespace zc::adjust
