#include "adjust/opencv_export.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "adjust/collinearity.h"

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
    m.distortion = A.colPivHouseholderQr().solve(b);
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

} // namespace zc::adjust
