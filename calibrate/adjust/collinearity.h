// The collinearity equations written on the observed point (paper eq. 8) and their
// analytic derivatives with respect to every parameter (the seed's Appendix A, re-derived).
//
// For an observed pixel (x, y) (o-xy, y up) of world point X (mm), the residual is
//   v = P(Phi) - x,   P = x0 + dx(x, y) - fx Nx/Nz
//   w = Q(Phi) - y,   Q = y0 + dy(x, y) - fy Ny/Nz,     N = R (X - T)
// with the distortion d evaluated at the OBSERVED point (lib's zc_distortion), so P and Q are
// closed form. The least-squares adjustment minimises sum weight (v^2 + w^2).
//
// Derivatives (x~ = x - x0, y~ = y - y0, r^2 = x~^2 + y~^2, q = r^2/r0^2, s = 1 + p3 r^2,
// J = dd/d(x, y) from zc_distortion, t_x = p1 (r^2 + 2x~^2) + 2 p2 x~y~, t_y likewise):
//   dP/dx0 = 1 - J_xx    dP/dy0 = -J_xy      (d depends on x0, y0 through x~ = x - x0 only)
//   dQ/dx0 = -J_yx       dQ/dy0 = 1 - J_yy
//   dP/da_i = x~ (q^i - 1)                    dQ/da_i = y~ (q^i - 1)
//   dP/dp1 = (r^2 + 2x~^2) s   dP/dp2 = 2x~y~ s   dP/dp3 = t_x r^2
//   dQ/dp1 = 2x~y~ s           dQ/dp2 = (r^2 + 2y~^2) s   dQ/dp3 = t_y r^2
//   dP/dfx = -Nx/Nz            dQ/dfy = -Ny/Nz
//   dP/dc = -fx (dNx Nz - Nx dNz) / Nz^2 for c in {T, alpha, beta, gamma}, likewise Q with fy,
//   dN/dT = -R,  dN/dangle = (dR/dangle)(X - T)
// and R (eq. 2) factors as R = Rz(gamma) Ry(beta) Rx(alpha) with
//   Rx = [1 0 0; 0 ca sa; 0 -sa ca], Ry = [cb 0 -sb; 0 1 0; sb 0 cb], Rz = [cg sg 0; -sg cg 0; 0 0 1].
#pragma once

#include "adjust/eigen.h"

#include "adjust/parameters.h"

namespace zc::adjust {

using Jacobian2x10 = Eigen::Matrix<double, 2, kIntrinsics>;
using Jacobian2x6 = Eigen::Matrix<double, 2, kExtrinsics>;

// A pose prepared for many points: R from lib's zc_rotation, its angle derivatives, T.
struct PoseFrame {
    Eigen::Matrix3d R;
    Eigen::Matrix3d dR[3]; // d R / d alpha, d beta, d gamma
    Eigen::Vector3d T;     // optical centre, world mm
};

// Fills `frame` for `pose`. Returns ZC_OK or ZC_ERR_INVAL (non-finite angles or position).
int make_pose_frame(const Pose &pose, PoseFrame *frame);

// Residual (v, w) of eq. 8 at observed pixel `x_obs` of world point `X`, and when Ji / Je are
// not null its Jacobians with respect to the intrinsics (parameter order of parameters.h)
// and the pose. `in` holds the intrinsics with r0.
// Returns ZC_OK; ZC_ERR_BEHIND when the point is on or behind the camera plane (N.z >= 0);
// ZC_ERR_INVAL for invalid intrinsics or non-finite input. Outputs are untouched on error.
int collinearity(const zc_intrinsics &in, const PoseFrame &frame, const Eigen::Vector3d &X,
                 const Eigen::Vector2d &x_obs, Eigen::Vector2d *residual, Jacobian2x10 *Ji,
                 Jacobian2x6 *Je);

} // namespace zc::adjust
