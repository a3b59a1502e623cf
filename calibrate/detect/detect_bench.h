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
    int eligible = 0;     // truth points whose (2n+1)^2 window (n = 15) lies inside the image, on a
                          // face seen within max_face_angle of its normal
    int identified = 0;   // eligible points identified within 0.5 px of their truth
    int extra = 0;        // identified, correct, but not eligible (near the border)
    int misidentified = 0; // identified with an id whose truth is > 0.5 px away, or not in view
    double rms = 0, max_error = 0; // px, over the correct identifications
    double ms_per_image = 0;       // detection time, wall clock
    double cpu_ms_per_image = 0;   // detection time, CPU of the process (all threads): what the
                                   // detection costs when the machine is shared
    std::string first_failure;     // message of the first failed image
};

// Renders `count` views (render_scenes) and detects in each. `max_face_angle` (degrees):
// points whose face is seen more obliquely than this (angle between the face's normal and
// the ray from the point to the camera) are not counted as eligible; they still count as
// misidentified if given a wrong id.
IdentificationStats run_identification(const Target &target, const SceneSpec &spec, const RenderOptions &opt,
                                       int count, const DetectOptions &dopt = {}, double max_face_angle = 180);

// Angle (degrees, 0-180) between the normal U x V of `face` and the ray from X to the
// camera's optical centre.
double face_view_angle(const Target &target, int face, const Vec3 &X, const Camera &cam);

} // namespace zc
