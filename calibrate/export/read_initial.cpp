#include "export/read_initial.h"
#include "linalg/dense.h"
#include "io/yaml_read.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "adjust/collinearity.h"
#include "cli/command.h"
#include "io/observations.h"

namespace zc::exporting {
namespace {

// A ROS {rows, cols, data} node or an OpenCV opencv-matrix, as doubles.
std::vector<double> read_values(const cv::FileNode &node, const std::string &where, int *rows, int *cols)
{
    if (node.empty())
        throw InputError(where + ": missing");
    std::vector<double> v;
    if (node.isMap() && !node["data"].empty() && node["dt"].empty()) { // ROS
        const cv::FileNode data = node["data"];
        if (!data.isSeq())
            throw InputError(where + "/data: not a list");
        for (const auto &x : data) {
            if (!x.isReal() && !x.isInt())
                throw InputError(where + "/data: not a number");
            v.push_back(double(x));
        }
        *rows = node["rows"].empty() ? 1 : int(node["rows"]);
        *cols = node["cols"].empty() ? int(v.size()) : int(node["cols"]);
    } else {
        const cv::Mat d = io::read_opencv_matrix(node, where); // io/yaml_read.h
        if (d.empty())
            throw InputError(where + ": not a matrix");
        *rows = d.rows;
        *cols = d.cols;
        for (int k = 0; k < int(d.total()); k++)
            v.push_back(d.at<double>(k));
    }
    if (size_t(*rows) * size_t(*cols) != v.size())
        throw InputError(where + ": rows x cols does not match the number of values");
    for (double x : v)
        if (!std::isfinite(x))
            throw InputError(where + ": not a finite number");
    return v;
}

} // namespace

InitialCamera read_initial_camera(const std::string &path)
{
    cv::FileStorage fs = io::open_yaml_text(read_text_file(path), path, true); // io/yaml_read.h
    InitialCamera c;
    try {
        const cv::FileNode km = fs["camera_matrix"];
        c.format = (!km.empty() && km.isMap() && !km["data"].empty() && km["dt"].empty()) ? "ros" : "opencv";
        int r = 0, k = 0;
        std::vector<double> K = read_values(km, path + ": camera_matrix", &r, &k);
        if (r != 3 || k != 3)
            throw InputError(path + ": camera_matrix is not 3 x 3");
        for (int i = 0; i < 9; i++)
            c.K(i / 3, i % 3) = K[size_t(i)];
        if (!(c.K(0, 0) > 0) || !(c.K(1, 1) > 0))
            throw InputError(path + ": camera_matrix: fx and fy must be > 0");
        if (!fs["distortion_coefficients"].empty()) {
            std::vector<double> D = read_values(fs["distortion_coefficients"], path + ": distortion_coefficients", &r, &k);
            if (D.size() != 4 && D.size() != 5 && D.size() != 8 && !D.empty())
                throw InputError(path + ": distortion_coefficients has " + std::to_string(D.size()) +
                                 " values, expected 4, 5 or 8");
            c.D = Eigen::Map<Eigen::VectorXd>(D.data(), long(D.size()));
        }
        if (!fs["image_width"].empty() && !fs["image_height"].empty()) {
            c.size.width = int(fs["image_width"]);
            c.size.height = int(fs["image_height"]);
            if (c.size.width < 2 || c.size.height < 2)
                throw InputError(path + ": image_width, image_height must be >= 2");
        }
    } catch (const cv::Exception &e) {
        throw InputError(path + ": " + e.msg);
    }
    return c;
}

adjust::Intrinsics initial_intrinsics(const InitialCamera &cam, adjust::ImageSize size, double r0)
{
    using namespace adjust;
    Intrinsics p = Intrinsics::Zero();
    const double fx = cam.K(0, 0), fy = cam.K(1, 1), cx = cam.K(0, 2), cy = cam.K(1, 2);
    p(X0) = cx;
    p(Y0) = (size.height - 1) - cy;
    p(FX) = fx;
    p(FY) = fy;
    if (cam.D.size() == 0 || cam.D.cwiseAbs().maxCoeff() == 0)
        return p;
    const int grid = 31;
    std::vector<cv::Point2d> obs, ideal;
    for (int i = 0; i < grid; i++)
        for (int j = 0; j < grid; j++)
            obs.emplace_back((size.width - 1) * double(i) / (grid - 1), (size.height - 1) * double(j) / (grid - 1));
    cv::Matx33d K;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            K(r, c) = cam.K(r, c);
    std::vector<double> D(cam.D.data(), cam.D.data() + cam.D.size());
    cv::undistortPoints(obs, ideal, K, D, cv::noArray(), K,
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    // d(observed) = observed - ideal in o-xy (y up): linear in a1 a2 a3 p1 p2.
    Eigen::MatrixXd A(2 * obs.size(), 5);
    Eigen::VectorXd b(2 * obs.size());
    const double r02 = r0 * r0;
    for (size_t k = 0; k < obs.size(); k++) {
        const double x = obs[k].x, y = (size.height - 1) - obs[k].y;
        const double xi = ideal[k].x, yi = (size.height - 1) - ideal[k].y;
        if (!std::isfinite(xi) || !std::isfinite(yi))
            throw InputError("--initial: OpenCV's distortion cannot be undone at pixel (" + std::to_string(x) + ", " +
                             std::to_string(y) + ")");
        const double xt = x - p(X0), yt = y - p(Y0), r2 = xt * xt + yt * yt, q = r2 / r02;
        const double br[3] = {q - 1, q * q - 1, q * q * q - 1};
        A.row(2 * long(k)) << xt * br[0], xt * br[1], xt * br[2], r2 + 2 * xt * xt, 2 * xt * yt;
        A.row(2 * long(k) + 1) << yt * br[0], yt * br[1], yt * br[2], 2 * xt * yt, r2 + 2 * yt * yt;
        b(2 * long(k)) = x - xi;
        b(2 * long(k) + 1) = y - yi;
    }
    const Eigen::VectorXd s = linalg::least_squares(A, b);
    if (!s.allFinite())
        throw InputError("--initial: the distortion conversion is not finite");
    p(A1) = s(0);
    p(A2) = s(1);
    p(A3) = s(2);
    p(P1) = s(3);
    p(P2) = s(4);
    return p;
}

adjust::Parameters initial_poses(const adjust::Problem &problem, const InitialCamera &cam, adjust::ImageSize size,
                                 const adjust::Parameters &start)
{
    using namespace adjust;
    Parameters out = start;
    cv::Matx33d K;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            K(r, c) = cam.K(r, c);
    std::vector<double> D(cam.D.data(), cam.D.data() + cam.D.size());
    for (size_t j = 0; j < problem.images.size(); j++) {
        std::vector<cv::Point3d> X;
        std::vector<cv::Point2d> uv;
        for (const auto &pt : problem.images[j].points) {
            X.emplace_back(pt.X(0), pt.X(1), pt.X(2));
            uv.emplace_back(pt.x(0), (size.height - 1) - pt.x(1));
        }
        cv::Vec3d rv, tv;
        bool ok = false;
        try {
            ok = cv::solvePnP(X, uv, K, D, rv, tv, false, cv::SOLVEPNP_SQPNP) &&
                 cv::solvePnP(X, uv, K, D, rv, tv, true, cv::SOLVEPNP_ITERATIVE);
        } catch (const cv::Exception &) {
            ok = false;
        }
        if (!ok)
            throw InputError("--initial: no pose for image " + problem.images[j].name + " with the given intrinsics");
        cv::Matx33d Rcv;
        cv::Rodrigues(rv, Rcv);
        Eigen::Matrix3d Rc;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                Rc(r, c) = Rcv(r, c);
        const Eigen::Matrix3d R = Eigen::Vector3d(1, -1, -1).asDiagonal() * Rc;
        const Eigen::Vector3d T = -Rc.transpose() * Eigen::Vector3d(tv[0], tv[1], tv[2]);
        zc_real Rr[9], a, b, g;
        for (int k = 0; k < 9; k++)
            Rr[k] = R(k / 3, k % 3);
        if (zc_rotation_angles(Rr, &a, &b, &g) != ZC_OK)
            throw InputError("--initial: no pose for image " + problem.images[j].name);
        Pose p;
        p << T(0), T(1), T(2), a, b, g;
        out.poses[j] = p;
    }
    return out;
}

} // namespace zc::exporting
