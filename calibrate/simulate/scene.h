// Synthetic scenes for planning a calibration (paper sections 3.4, 4.2, 4.3, 6.1.3): target
// objects with known control points, camera poses, and noisy observations projected through
// lib's zc_project (the one camera model), so the truth is known exactly.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "adjust/adjustment.h"

namespace zc::simulate {

// Control points of a target: ids and world coordinates (mm).
struct Target {
    std::vector<std::string> ids;
    std::vector<Eigen::Vector3d> X;
};

// A flat nx x ny grid of `spacing` mm in the plane Z = 0, centred on the origin, copied at
// `planes` positions shifted by `shift` mm along +Z (the paper's 3-plane object of section
// 4.2 with planes = 3; the "flat pattern moved along a line" of section 6.1.3 likewise;
// a plain planar board with planes = 1).
Target shifted_planes(int nx, int ny, double spacing, int planes, double shift);

// The three visible faces of a cube (section 4.3): faces X = 0, Y = 0 and Z = 0 of the
// corner at the origin, each an n x n grid of `spacing` mm starting one spacing off the
// shared edges (points at k*spacing, k = 1..n).
Target cube_corner(int n, double spacing);

// The camera being simulated: intrinsics (paper order), r0 and image size in pixels.
struct Camera {
    adjust::Intrinsics intrinsics = adjust::Intrinsics::Zero();
    double r0 = 200;
    int width = 700, height = 700;
};

// A pose at optical centre T (mm) looking at `aim` (its optical axis passes through it),
// rolled by `gamma` (rad): beta = asin(r31), alpha = atan2(-r32, r33) of eq. 2 from the
// viewing direction, gamma free.
adjust::Pose look_at(const Eigen::Vector3d &T, const Eigen::Vector3d &aim, double gamma);

// m poses: the first is `base`; the others look at `aim` from the base distance, their
// viewing directions tilted by `tilt` (rad) from the base one at evenly spread azimuths, with
// rolls alternating by `roll_step` (rad).
std::vector<adjust::Pose> orbit_poses(const adjust::Pose &base, const Eigen::Vector3d &aim, int m, double tilt,
                                      double roll_step);

// Observations of `target` from each pose: zc_project, points outside the image
// (0 <= x <= width-1, 0 <= y <= height-1) or not projectable dropped, then independent
// Gaussian noise of `sigma` px on x and y (none when sigma == 0). weight = 1/sigma^2 when
// `weighted`, else 1. Images are named "img1".."imgm".
adjust::Problem observe(const Target &target, const Camera &camera, const std::vector<adjust::Pose> &poses,
                        double sigma, bool weighted, std::mt19937_64 &rng);

} // namespace zc::simulate
