// Synthetic captures of a calibration target through lib's camera model (eq. 1-8, called
// through "zoomcal/zoomcal.h", never re-implemented), with the degradations of a 1995
// analogue capture chain (paper section 2): anti-aliasing by supersampling, optical blur,
// the frame grabber's low-pass filter with its ringing, line jitter, sensor noise, 8-bit
// quantization, and averaging of N frames.
//
// Pipeline, per image:
//   1. sensor integration: every pixel is the mean of s x s samples over its area (an
//      N-rooks pattern with a per-pixel pseudo-random phase: no aliasing bias); a
//      sample's observed pixel (o-xy) is undistorted by zc_undistort_point, mapped to each
//      face through the face's plane homography (built from zc_project_ideal of four face
//      points, scaled by zc_world_to_camera's depth), and the nearest face hit in front of
//      the camera gives the reflectance (target.h) -> grey = black + (white-black) * refl;
//      no hit -> background grey.
//   2. optical blur: Gaussian, sigma in pixels.
//   3. grabber low-pass along rows: Hann-windowed sinc, cutoff as a fraction of Nyquist;
//      its side lobes ring next to edges as an analogue video filter does.
//   per frame (static scene):
//   4. line jitter: row r resampled at x + delta_r (bicubic), delta_r ~ N(0, jitter^2).
//   5. noise: + N(0, noise^2) grey levels per pixel; 6. 8-bit quantization (round, clamp).
//   7. N frames averaged; N > 1 is returned as 16-bit (mean * 256).
// Images are stored top row first: row j is y = (H-1) - j, column i is x = i.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/observations.h"
#include "target/target.h"
#include "zoomcal/zoomcal.h"

namespace zc {

struct Camera {
    int width = 0, height = 0; // pixels
    zc_intrinsics in{};
    zc_pose pose{};
};

struct RenderOptions {
    int supersample = 4;     // s: s x s samples per pixel, >= 1
    double blur_sigma = 0;   // px, Gaussian optical blur; 0 = none
    double lpf_cutoff = 0;   // fraction of Nyquist in (0, 1]; 0 = no grabber filter
    double jitter_sigma = 0; // px, horizontal shift per row and frame
    double noise_sigma = 0;  // grey levels per frame
    double black = 20, white = 220, background = 110; // grey levels
    int frames = 1;          // frames averaged, >= 1
    uint64_t seed = 1;       // random stream of jitter and noise
};

// Camera pose with the optical centre at `eye` looking at `at` (world mm), the image's up
// direction as close as possible to the world direction `up`, then rolled by `roll` radians
// (counter-clockwise in the image) about the viewing axis. Throws zc::UsageError when
// eye == at or `up` is (nearly) along the viewing direction.
zc_pose pose_looking_at(const Vec3 &eye, const Vec3 &at, double roll, const Vec3 &up = {0, 0, 1});

// Throws zc::UsageError for an unusable camera (size < 8 px or > 16384, invalid intrinsics)
// or options (supersample < 1 or > 16, frames < 1 or > 1024, negative sigma, cutoff > 1).
void check_render_setup(const Camera &cam, const RenderOptions &opt);

// Steps 1-3: the noise- and jitter-free image, CV_64F, grey levels.
cv::Mat render_analog(const Target &target, const Camera &cam, const RenderOptions &opt);

// Steps 4-7 on an analog image: CV_8U when opt.frames == 1, else CV_16U (mean * 256).
cv::Mat capture_frames(const cv::Mat &analog, const RenderOptions &opt);

// The whole pipeline.
cv::Mat render(const Target &target, const Camera &cam, const RenderOptions &opt);

// Ground truth: the observed pixel (o-xy, zc_project) of every control point that projects
// in front of the camera and inside the image ([0, W-1] x [0, H-1]), as observations of
// image `image_name`, in the target's point order. sigma is left 0 (exact).
std::vector<Observation> ground_truth(const Target &target, const Camera &cam, const std::string &image_name);

// Area centroid (o-xy) of the image of a disc of `radius` mm centred at C in the plane
// spanned by the unit vectors U, V: the polygon of `n` boundary points through zc_project.
// This is where a blob detector finds a circle, which is not the image of C (perspective and
// distortion). Throws zc::InputError when a boundary point does not project.
std::array<double, 2> disc_image_centroid(const Camera &cam, const Vec3 &C, const Vec3 &U, const Vec3 &V,
                                          double radius, int n = 256);

} // namespace zc
