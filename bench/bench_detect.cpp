// Identification and accuracy of `zoomcal detect` on rendered views against the renderer's
// ground truth (cube, flat grid, chessboard, circle grids), with OpenCV's raw detections
// (findChessboardCorners + cornerSubPix, findCirclesGrid) side by side for the OpenCV kinds.
#include <cstdio>

#include "detect/detect_bench.h"

namespace {

void report(const char *what, const zc::IdentificationStats &s)
{
    std::printf("  %-34s %3d images (%d failed)  identified %5d of %5d eligible (%.2f %%)  misidentified %d  "
                "RMS %.4f px  max %.4f px  %.1f ms/image (CPU %.1f ms)\n",
                what, s.images, s.images_failed, s.identified, s.eligible,
                s.eligible ? 100.0 * s.identified / s.eligible : 0.0, s.misidentified, s.rms, s.max_error,
                s.ms_per_image, s.cpu_ms_per_image);
}

} // namespace

int main()
{
    zc::RenderOptions opt;
    opt.blur_sigma = 0.8;
    opt.noise_sigma = 2;
    opt.supersample = 3;
    zc::DetectOptions raw;
    raw.refine = false;
    std::printf("detection on rendered views (blur 0.8 px, noise 2 grey levels)\n");
    {
        zc::Target cube = zc::make_target(zc::TargetKind::cube, zc::TargetParams{});
        zc::SceneSpec spec;
        spec.width = 768;
        spec.height = 576;
        spec.at = {150, 150, 150};
        spec.axis = {0.577350269, 0.577350269, 0.577350269};
        spec.max_tilt = 0.3;
        spec.max_roll = 0.3;
        // two zoom settings x 60 poses within 0.3 rad of the diagonal (faces at 25-70 deg)
        for (double f : {700.0, 900.0}) {
            spec.f = f;
            spec.distance = 2.2 * f;
            spec.a1 = 0.02;
            report(f == 700 ? "cube 768x576, f 700 px" : "cube 768x576, f 900 px",
                   zc::run_identification(cube, spec, opt, 60));
        }
        // grazing views: within 0.45 rad (faces up to ~75 deg); an image whose junction
        // cell of an oblique face is lost with all its neighbours is dropped whole
        spec.max_tilt = 0.45;
        spec.f = 900;
        spec.distance = 2.2 * 900;
        report("cube, tilt 0.45, all faces", zc::run_identification(cube, spec, opt, 60));
        report("cube, tilt 0.45, faces <= 65 deg", zc::run_identification(cube, spec, opt, 60, {}, 65));
    }
    {
        zc::TargetParams p;
        p.rows = 9;
        p.cols = 11;
        p.spacing = 20;
        p.line_width = 1.5;
        zc::Target grid = zc::make_target(zc::TargetKind::grid, p);
        zc::SceneSpec spec;
        spec.width = 640;
        spec.height = 480;
        spec.f = 900;
        spec.at = {100, 80, 0};
        spec.up = {0, 1, 0}; // the grid upright: X to the right, Y up
        spec.distance = 700;
        spec.max_tilt = 0.4;
        spec.max_roll = 0.4;
        report("grid 640x480", zc::run_identification(grid, spec, opt, 50));
    }
    for (zc::TargetKind k : {zc::TargetKind::chessboard, zc::TargetKind::circles, zc::TargetKind::acircles}) {
        zc::Target t = zc::make_target(k, zc::TargetParams{});
        zc::SceneSpec spec;
        spec.width = 640;
        spec.height = 480;
        spec.f = 800;
        spec.at = {k == zc::TargetKind::acircles ? 70.0 : 80.0, k == zc::TargetKind::acircles ? 100.0 : 50.0, 0};
        spec.axis = {0, 0, -1}; // OpenCV's side of the board, X right and Y down in the image
        spec.up = {0, -1, 0};
        spec.distance = k == zc::TargetKind::acircles ? 650 : 500;
        spec.max_tilt = 0.5;
        spec.max_roll = 0.3;
        std::string name = zc::kind_name(k);
        report((name + " zoomcal").c_str(), zc::run_identification(t, spec, opt, 30));
        report((name + " OpenCV raw").c_str(), zc::run_identification(t, spec, opt, 30, raw));
    }
    return 0;
}
