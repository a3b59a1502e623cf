#include "simulate/scene.h"

#include <cmath>

namespace zc::simulate {

Target shifted_planes(int nx, int ny, double spacing, int planes, double shift)
{
    Target t;
    for (int k = 0; k < planes; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                t.ids.push_back("p" + std::to_string(k) + "_" + std::to_string(j) + "_" + std::to_string(i));
                t.X.emplace_back((i - 0.5 * (nx - 1)) * spacing, (j - 0.5 * (ny - 1)) * spacing, k * shift);
            }
    return t;
}

Target cube_corner(int n, double spacing)
{
    Target t;
    static const char *const faces[3] = {"yz", "xz", "xy"};
    for (int f = 0; f < 3; f++)
        for (int a = 1; a <= n; a++)
            for (int b = 1; b <= n; b++) {
                Eigen::Vector3d X = Eigen::Vector3d::Zero();
                X((f + 1) % 3) = a * spacing;
                X((f + 2) % 3) = b * spacing;
                t.ids.push_back(std::string(faces[f]) + "_" + std::to_string(a) + "_" + std::to_string(b));
                t.X.push_back(X);
            }
    return t;
}

adjust::Pose look_at(const Eigen::Vector3d &T, const Eigen::Vector3d &aim, double gamma)
{
    // The camera looks along -r3 (docs/model.md), so r3 = (T - aim)/|T - aim|.
    Eigen::Vector3d r3 = (T - aim).normalized();
    adjust::Pose p;
    p << T, std::atan2(-r3(1), r3(2)), std::asin(std::max(-1.0, std::min(1.0, r3(0)))), gamma;
    return p;
}

std::vector<adjust::Pose> orbit_poses(const adjust::Pose &base, const Eigen::Vector3d &aim, int m, double tilt,
                                      double roll_step)
{
    std::vector<adjust::Pose> poses;
    if (m <= 0)
        return poses;
    poses.push_back(base);
    const Eigen::Vector3d T0 = base.head<3>();
    const double dist = (T0 - aim).norm();
    const Eigen::Vector3d d0 = (T0 - aim) / dist;
    Eigen::Vector3d e1 = d0.unitOrthogonal(), e2 = d0.cross(e1);
    for (int j = 1; j < m; j++) {
        const double phi = 2 * M_PI * (j - 1) / (m - 1);
        Eigen::Vector3d d = std::cos(tilt) * d0 + std::sin(tilt) * (std::cos(phi) * e1 + std::sin(phi) * e2);
        const double roll = base(adjust::GAMMA) + roll_step * ((j % 3) - 1);
        poses.push_back(look_at(aim + dist * d, aim, roll));
    }
    return poses;
}

adjust::Problem observe(const Target &target, const Camera &camera, const std::vector<adjust::Pose> &poses,
                        double sigma, bool weighted, std::mt19937_64 &rng)
{
    adjust::Problem p;
    p.r0 = camera.r0;
    p.source = "simulation";
    const zc_intrinsics in = adjust::to_zc(camera.intrinsics, camera.r0);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (size_t j = 0; j < poses.size(); j++) {
        adjust::Image im;
        im.name = "img" + std::to_string(j + 1);
        const zc_pose pose = adjust::to_zc(poses[j]);
        for (size_t k = 0; k < target.X.size(); k++) {
            zc_real X[3] = {target.X[k](0), target.X[k](1), target.X[k](2)}, x, y;
            if (zc_project(&in, &pose, X, &x, &y) != ZC_OK)
                continue;
            if (x < 0 || y < 0 || x > camera.width - 1 || y > camera.height - 1)
                continue;
            adjust::ImagePoint pt;
            pt.X = target.X[k];
            pt.x << x, y;
            if (sigma > 0)
                pt.x += sigma * Eigen::Vector2d(noise(rng), noise(rng));
            pt.weight = weighted && sigma > 0 ? 1 / (sigma * sigma) : 1;
            pt.point = target.ids[k];
            im.points.push_back(pt);
        }
        p.images.push_back(im);
    }
    return p;
}

} // namespace zc::simulate
