// Rendered scenes with ground truth for the accuracy tests and benchmarks of the detectors
// (tests/calibrate, bench/): one definition, so a test and its benchmark measure the same
// thing.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "render/render.h"

namespace zc {

struct Scene {
    Camera camera;
    cv::Mat image;                   // as rendered (CV_8U)
    std::vector<Observation> truth;  // true observed pixels (o-xy) of the control points in view
};

// `count` views of `target` from random poses: the camera at distance `distance` (mm) from
// the target's centre `at`, inside a cone of `max_tilt` radians around the direction `axis`
// (unit), image up along `up`, rolled by up to +-`max_roll`, through a camera of the given size, focal length and
// radial coefficient a1 (r0 = 200, principal point at the centre); rendered with `opt` and
// opt.seed + index. Deterministic for a given seed.
struct SceneSpec {
    int width = 320, height = 240;
    double f = 800, a1 = 0;
    double distance = 400, max_tilt = 0.5, max_roll = 0.3;
    Vec3 at{}, axis{0, 0, 1};
    Vec3 up{0, 0, 1}; // world direction shown up in the image (pose_looking_at)
    unsigned seed = 1;
};
std::vector<Scene> render_scenes(const Target &target, const SceneSpec &spec, const RenderOptions &opt, int count);

// Truth points whose (2n+1)^2 window lies inside the image with a margin of one pixel.
std::vector<Observation> inside_windows(const std::vector<Observation> &truth, const Camera &cam, int n);

} // namespace zc
