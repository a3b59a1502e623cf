#include "simulate/scenarios.h"

#include "cli/command.h"

namespace zc::simulate {

const std::vector<std::string> &scenario_names()
{
    static const std::vector<std::string> names = {"case-I", "case-II", "cube", "moving"};
    return names;
}

static Camera camera(double f, double c, int size)
{
    Camera cam;
    cam.intrinsics.setZero();
    cam.intrinsics(adjust::X0) = c;
    cam.intrinsics(adjust::Y0) = c;
    cam.intrinsics(adjust::FX) = f;
    cam.intrinsics(adjust::FY) = f;
    cam.r0 = 200;
    cam.width = cam.height = size;
    return cam;
}

static adjust::Pose pose(double tx, double ty, double tz, double a, double b, double g)
{
    adjust::Pose p;
    p << tx, ty, tz, deg(a), deg(b), deg(g);
    return p;
}

Scenario scenario(const std::string &name, int images)
{
    Scenario s;
    s.name = name;
    adjust::Pose base;
    if (name == "case-I" || name == "case-II") {
        s.target = shifted_planes(11, 11, 80, 3, 400);
        s.camera = camera(1000, 350, 700);
        s.aim = Eigen::Vector3d(0, 0, 400);
        base = name == "case-I" ? pose(0, 0, 2300, 0, 0, 0) : pose(800, 800, 2000, -29, 26.5, 5);
    } else if (name == "cube") {
        s.target = cube_corner(9, 25);
        s.camera = camera(2000, 370, 740);
        s.aim = Eigen::Vector3d(110, 110, 110);
        base = pose(600, 700, 600, -45, 30, 30);
    } else if (name == "moving") {
        s.target = shifted_planes(11, 11, 80, 5, 200);
        s.camera = camera(1000, 350, 700);
        s.aim = Eigen::Vector3d(0, 0, 400);
        base = pose(0, 0, 2500, 0, 0, 0);
    } else {
        throw UsageError("unknown scenario '" + name + "' (case-I, case-II, cube, moving)");
    }
    s.poses = orbit_poses(base, s.aim, images, deg(15), deg(10));
    for (int k = adjust::A1; k <= adjust::P3; k++)
        s.fixed.intrinsics(k) = true;
    return s;
}

} // namespace zc::simulate
