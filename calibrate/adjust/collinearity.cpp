#include "adjust/collinearity.h"

#include <cmath>

namespace zc::adjust {

int make_pose_frame(const Pose &pose, PoseFrame *frame)
{
    if (!pose.allFinite())
        return ZC_ERR_INVAL;
    zc_pose zp = to_zc(pose);
    zc_real r[9];
    int st = zc_rotation(&zp, r);
    if (st != ZC_OK)
        return st;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            frame->R(i, j) = r[3 * i + j];
    const double ca = std::cos(pose(ALPHA)), sa = std::sin(pose(ALPHA));
    const double cb = std::cos(pose(BETA)), sb = std::sin(pose(BETA));
    const double cg = std::cos(pose(GAMMA)), sg = std::sin(pose(GAMMA));
    Eigen::Matrix3d Rx, Ry, Rz, dRx, dRy, dRz;
    Rx << 1, 0, 0, 0, ca, sa, 0, -sa, ca;
    Ry << cb, 0, -sb, 0, 1, 0, sb, 0, cb;
    Rz << cg, sg, 0, -sg, cg, 0, 0, 0, 1;
    dRx << 0, 0, 0, 0, -sa, ca, 0, -ca, -sa;
    dRy << -sb, 0, -cb, 0, 0, 0, cb, 0, -sb;
    dRz << -sg, cg, 0, -cg, -sg, 0, 0, 0, 0;
    frame->dR[0] = Rz * Ry * dRx;
    frame->dR[1] = Rz * dRy * Rx;
    frame->dR[2] = dRz * Ry * Rx;
    frame->T = pose.head<3>();
    return ZC_OK;
}

int collinearity(const zc_intrinsics &in, const PoseFrame &frame, const Eigen::Vector3d &X,
                 const Eigen::Vector2d &x_obs, Eigen::Vector2d *residual, Jacobian2x10 *Ji,
                 Jacobian2x6 *Je)
{
    if (!X.allFinite() || !x_obs.allFinite())
        return ZC_ERR_INVAL;
    zc_real d[2], J[4];
    int st = zc_distortion(&in, x_obs(0), x_obs(1), d, J);
    if (st != ZC_OK)
        return st;
    const Eigen::Vector3d D = X - frame.T;
    const Eigen::Vector3d N = frame.R * D;
    if (!(N(2) < 0))
        return ZC_ERR_BEHIND;
    const double u = N(0) / N(2), w = N(1) / N(2);
    if (residual) {
        (*residual)(0) = in.x0 + d[0] - in.fx * u - x_obs(0);
        (*residual)(1) = in.y0 + d[1] - in.fy * w - x_obs(1);
    }
    if (Ji) {
        const double xt = x_obs(0) - in.x0, yt = x_obs(1) - in.y0;
        const double r2 = xt * xt + yt * yt, q = r2 / (in.r0 * in.r0);
        const double s = 1 + in.p3 * r2;
        const double tx = in.p1 * (r2 + 2 * xt * xt) + 2 * in.p2 * xt * yt;
        const double ty = in.p2 * (r2 + 2 * yt * yt) + 2 * in.p1 * xt * yt;
        Jacobian2x10 &A = *Ji;
        A(0, X0) = 1 - J[0];
        A(0, Y0) = -J[1];
        A(1, X0) = -J[2];
        A(1, Y0) = 1 - J[3];
        double qi = q;
        for (int i = 0; i < 3; i++, qi *= q) {
            A(0, A1 + i) = xt * (qi - 1);
            A(1, A1 + i) = yt * (qi - 1);
        }
        A(0, P1) = (r2 + 2 * xt * xt) * s;
        A(0, P2) = 2 * xt * yt * s;
        A(0, P3) = tx * r2;
        A(1, P1) = 2 * xt * yt * s;
        A(1, P2) = (r2 + 2 * yt * yt) * s;
        A(1, P3) = ty * r2;
        A(0, FX) = -u;
        A(0, FY) = 0;
        A(1, FX) = 0;
        A(1, FY) = -w;
    }
    if (Je) {
        // dP/dc = -fx (dNx - u dNz) / Nz, dQ/dc = -fy (dNy - w dNz) / Nz.
        const double kx = -in.fx / N(2), ky = -in.fy / N(2);
        for (int c = 0; c < 6; c++) {
            Eigen::Vector3d dN = c < 3 ? Eigen::Vector3d(-frame.R.col(c)) : Eigen::Vector3d(frame.dR[c - 3] * D);
            (*Je)(0, c) = kx * (dN(0) - u * dN(2));
            (*Je)(1, c) = ky * (dN(1) - w * dN(2));
        }
    }
    return ZC_OK;
}

} // namespace zc::adjust
