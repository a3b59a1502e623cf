// The paper's simulation set-ups (sections 4.2 and 6.1.3), as named scenarios.
//
//   case-I    3-plane object parallel to the image plane: fx = fy = 1000, x0 = y0 = 350,
//             T = (0, 0, 2300) mm, angles 0 (Table 2 case I, Tables 3 and 5)
//   case-II   the same object seen from T = (800, 800, 2000) mm, alpha = -29, beta = 26.5,
//             gamma = 5 deg (Table 2 case II, Table 4)
//   cube      the 3-D cube corner of section 4.3: fx = fy = 2000, x0 = y0 = 370,
//             T = (600, 700, 600) mm, alpha = -45, beta = 30, gamma = 30 deg (Table 8)
//   moving    a flat pattern moved along its normal (5 positions): fx = fy = 1000,
//             x0 = y0 = 350, T = (0, 0, 2500) mm, angles 0 (Table 9)
// The paper gives the cameras and poses but not the targets' sizes. Ours: 11 x 11 grids of
// 80 mm, planes 400 mm apart (moving: 5 positions 200 mm apart), cube faces 9 x 9 of 25 mm;
// the 3-plane size was chosen so that case I reproduces Table 3's pattern (fx-fy 0.95,
// fx-Tz 0.97, x0-beta -0.97, Tx-beta 0.24) in a 700 x 700 image (740 x 740 for the cube). Noise sigma 0.2 px as in the paper.
// Only the ten parameters of Table 2 are estimated: distortion is zero and held fixed.
#pragma once

#include <string>
#include <vector>

#include "simulate/scene.h"

namespace zc::simulate {

struct Scenario {
    std::string name;
    Target target;
    Camera camera;
    std::vector<adjust::Pose> poses; // the paper's single pose first; more by orbit_poses
    Eigen::Vector3d aim = Eigen::Vector3d::Zero(); // target centre, for extra images
    double sigma = 0.2;              // px
    adjust::FixedMask fixed;         // distortion fixed (the paper's Table 2-9 parameters)
};

// Names accepted by scenario(): "case-I", "case-II", "cube", "moving".
const std::vector<std::string> &scenario_names();

// The named scenario with `images` poses (>= 1; extra images orbit the target, tilted by
// 15 deg, rolls +-10 deg). Throws zc::UsageError for an unknown name.
Scenario scenario(const std::string &name, int images = 1);

using adjust::deg;
using adjust::to_deg;

} // namespace zc::simulate
