// Identification experiment shared by tests/calibrate/test_detect.cpp and
// bench/bench_detect.cpp: detect a target in rendered views and score every identified
// point against the renderer's ground truth.
#pragma once

#include <string>

#include "detect/detect.h"
#include "render/scenes.h"

namespace zc {

struct IdentificationStats {
    int images = 0, images_failed = 0; // failed: detect_target threw ("no target found")
    int eligible = 0;     // truth points whose (2n+1)^2 window (n = 15) lies inside the image
    int identified = 0;   // eligible points identified within 0.5 px of their truth
    int extra = 0;        // identified, correct, but not eligible (near the border)
    int misidentified = 0; // identified with an id whose truth is > 0.5 px away, or not in view
    double rms = 0, max_error = 0; // px, over the correct identifications
    double ms_per_image = 0;       // detection time
    std::string first_failure;     // message of the first failed image
};

// Renders `count` views (render_scenes) and detects in each.
IdentificationStats run_identification(const Target &target, const SceneSpec &spec, const RenderOptions &opt,
                                       int count, const DetectOptions &dopt = {});

} // namespace zc
