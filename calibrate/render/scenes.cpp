#include "render/scenes.h"

#include <cmath>
#include <random>

namespace zc {

std::vector<Scene> render_scenes(const Target &target, const SceneSpec &spec, const RenderOptions &opt, int count)
{
    std::mt19937 rng(spec.seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    // Two unit vectors perpendicular to the axis.
    Vec3 a = spec.axis;
    Vec3 p = std::fabs(a[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 e1 = {a[1] * p[2] - a[2] * p[1], a[2] * p[0] - a[0] * p[2], a[0] * p[1] - a[1] * p[0]};
    double n1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (double &v : e1)
        v /= n1;
    Vec3 e2 = {a[1] * e1[2] - a[2] * e1[1], a[2] * e1[0] - a[0] * e1[2], a[0] * e1[1] - a[1] * e1[0]};
    std::vector<Scene> out;
    for (int i = 0; i < count; i++) {
        double tilt = spec.max_tilt * std::sqrt(std::fabs(uni(rng))), az = M_PI * uni(rng);
        double roll = spec.max_roll * uni(rng);
        Vec3 dir;
        for (int k = 0; k < 3; k++)
            dir[k] = std::cos(tilt) * a[k] + std::sin(tilt) * (std::cos(az) * e1[k] + std::sin(az) * e2[k]);
        Vec3 eye = {spec.at[0] + spec.distance * dir[0], spec.at[1] + spec.distance * dir[1],
                    spec.at[2] + spec.distance * dir[2]};
        Scene s;
        s.camera.width = spec.width;
        s.camera.height = spec.height;
        s.camera.in = zc_intrinsics{(spec.width - 1) / 2.0, (spec.height - 1) / 2.0, spec.f, spec.f, 200, spec.a1, 0, 0, 0, 0, 0};
        s.camera.pose = pose_looking_at(eye, spec.at, roll, spec.up);
        RenderOptions o = opt;
        o.seed = opt.seed + static_cast<uint64_t>(i);
        s.image = render(target, s.camera, o);
        s.truth = ground_truth(target, s.camera, "scene" + std::to_string(i));
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<Observation> inside_windows(const std::vector<Observation> &truth, const Camera &cam, int n)
{
    std::vector<Observation> out;
    for (const Observation &o : truth)
        if (o.x >= n + 1 && o.y >= n + 1 && o.x <= cam.width - 2 - n && o.y <= cam.height - 2 - n)
            out.push_back(o);
    return out;
}

} // namespace zc
