#include "adjust/parameters.h"
#include "cli/command.h"

#include <cassert>

namespace zc::adjust {

static const char *const kIntrinsicNames[kIntrinsics] = {"x0", "y0", "a1", "a2", "a3",
                                                         "p1", "p2", "p3", "fx", "fy"};
static const char *const kExtrinsicNames[kExtrinsics] = {"Tx", "Ty", "Tz", "alpha", "beta", "gamma"};

const char *intrinsic_name(int index)
{
    assert(index >= 0 && index < kIntrinsics);
    return kIntrinsicNames[index];
}

const char *extrinsic_name(int index)
{
    assert(index >= 0 && index < kExtrinsics);
    return kExtrinsicNames[index];
}

int intrinsic_index(const std::string &name)
{
    for (int i = 0; i < kIntrinsics; i++)
        if (name == kIntrinsicNames[i])
            return i;
    return -1;
}

zc_intrinsics to_zc(const Intrinsics &p, double r0)
{
    zc_intrinsics in;
    in.x0 = p(X0);
    in.y0 = p(Y0);
    in.a1 = p(A1);
    in.a2 = p(A2);
    in.a3 = p(A3);
    in.p1 = p(P1);
    in.p2 = p(P2);
    in.p3 = p(P3);
    in.fx = p(FX);
    in.fy = p(FY);
    in.r0 = r0;
    return in;
}

zc_pose to_zc(const Pose &p)
{
    zc_pose pose;
    pose.tx = p(TX);
    pose.ty = p(TY);
    pose.tz = p(TZ);
    pose.alpha = p(ALPHA);
    pose.beta = p(BETA);
    pose.gamma = p(GAMMA);
    return pose;
}

Intrinsics from_zc(const zc_intrinsics &in)
{
    Intrinsics p;
    p << in.x0, in.y0, in.a1, in.a2, in.a3, in.p1, in.p2, in.p3, in.fx, in.fy;
    return p;
}

Pose from_zc(const zc_pose &pose)
{
    Pose p;
    p << pose.tx, pose.ty, pose.tz, pose.alpha, pose.beta, pose.gamma;
    return p;
}

} // namespace zc::adjust

namespace zc::adjust {

void fix_intrinsics_by_name(FixedMask &mask, const std::vector<std::string> &names)
{
    mask.intrinsics.setConstant(false);
    for (const auto &name : names) {
        if (name == "none" || name.empty())
            continue;
        const int k = intrinsic_index(name);
        if (k < 0)
            throw UsageError("--fix: unknown parameter '" + name + "' (x0,y0,a1,a2,a3,p1,p2,p3,fx,fy)");
        mask.intrinsics(k) = true;
    }
}

} // namespace zc::adjust
