// Parameter vector of the adjustment (paper section 3.1, 3.3; docs/model.md).
//
// Ten intrinsics shared by all images, then six extrinsics per image:
//   [x0, y0, a1, a2, a3, p1, p2, p3, fx, fy] [Tx, Ty, Tz, alpha, beta, gamma] x m
// Units: pixels for x0, y0, fx, fy; a_i dimensionless (the paper's a_i'); p1, p2 1/px;
// p3 1/px^2; T in world mm; angles in radians (reports convert to degrees).
// r0 is not a parameter: a per-camera constant (the paper's 200 px).
#pragma once

#include "adjust/eigen.h"
#include <string>
#include <vector>

#include "zoomcal/zoomcal.h"

namespace zc::adjust {

constexpr int kIntrinsics = 10;
constexpr int kExtrinsics = 6;

enum IntrinsicIndex { X0 = 0, Y0, A1, A2, A3, P1, P2, P3, FX, FY };
enum ExtrinsicIndex { TX = 0, TY, TZ, ALPHA, BETA, GAMMA };

using Intrinsics = Eigen::Matrix<double, kIntrinsics, 1>;
using Pose = Eigen::Matrix<double, kExtrinsics, 1>;

// Degrees to radians and back (reports are in degrees, APIs in radians).
constexpr double deg(double d) { return d * 3.14159265358979323846 / 180.0; }
constexpr double to_deg(double r) { return r * 180.0 / 3.14159265358979323846; }

// "x0" ... "fy", in parameter order; index out of range is a programming error (asserts).
const char *intrinsic_name(int index);
// "Tx" ... "gamma".
const char *extrinsic_name(int index);
// Index of an intrinsic by name (as above), or -1.
int intrinsic_index(const std::string &name);

// Conversions to lib's structs. r0 in pixels.
zc_intrinsics to_zc(const Intrinsics &p, double r0);
zc_pose to_zc(const Pose &p);
Intrinsics from_zc(const zc_intrinsics &in);
Pose from_zc(const zc_pose &pose);

// All parameters of a multi-image adjustment.
struct Parameters {
    Intrinsics intrinsics = Intrinsics::Zero();
    std::vector<Pose> poses; // one per image, in the problem's image order
};

// Which parameters are held fixed (true = fixed at its current value).
struct FixedMask {
    Eigen::Matrix<bool, kIntrinsics, 1> intrinsics = Eigen::Matrix<bool, kIntrinsics, 1>::Constant(false);
    std::vector<Eigen::Matrix<bool, kExtrinsics, 1>> poses; // empty = every pose free
    bool pose_fixed(size_t image, int k) const { return image < poses.size() && poses[image](k); }
};

// Sets mask.intrinsics from a list of names ("x0" ... "fy"; "none" fixes nothing): exactly the
// named intrinsics are fixed afterwards (the --fix option). Throws zc::UsageError naming an
// unknown name.
void fix_intrinsics_by_name(FixedMask &mask, const std::vector<std::string> &names);

} // namespace zc::adjust
