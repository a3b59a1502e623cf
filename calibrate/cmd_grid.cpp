// zoomcal grid: calibrate every zoom/focus setting of a capture manifest (paper section 6.2)
// and write GRID.csv for `zoomcal table build`.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/heap.h"
#include "cli/parallel.h"
#include "cli/progress.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/principal_point_file.h"
#include "io/output_file.h"
#include "zoom/zoom_grid.h"

namespace zc {
namespace {

const char *const kHelp =
    "usage: zoomcal grid --observations OBS.csv --manifest DIR/captures.csv -o GRID.csv [options]\n"
    "\n"
    "Calibrates each motor setting (zoom, focus) of the manifest on its own: every image of a\n"
    "setting (OBS.csv's image = a manifest file, or its base name) enters one multi-image\n"
    "adjustment with data snooping. Writes GRID.csv (zoom,focus,fx,fy,x0,y0,a1..p2 and\n"
    "sigma_<channel>) for `zoomcal table build --grid GRID.csv`, and prints a line per setting.\n"
    "\n"
    "options:\n"
    "  --observations FILE        observations CSV (image,point,X,Y,Z,x,y[,sigma]) (required)\n"
    "  --manifest FILE            captures.csv of zc-capture (file,zoom,focus,iris,frames,timestamp)\n"
    "  -o, --output FILE          GRID.csv (required)\n"
    "  --fix NAMES                intrinsics held fixed at every setting (default p3), or 'none'\n"
    "  --fix-principal-point X,Y  hold x0, y0 at X, Y (e.g. from zoomcal principal-point)\n"
    "  --principal-point PP.yaml  hold x0, y0 at the file's (zoomcal principal-point --output)\n"
    "  --r0 PX                    radius of zero radial distortion (default 200)\n"
    "  --image-size WxH           image size (default: OBS.csv's image_size, written by detect;\n"
    "                             else the observations' extent, with a warning)\n"
    "  --critical W               data-snooping critical value per test (default: from a\n"
    "                             family-wise rate of 0.001 over all tests of a setting)\n"
    "  -j, --jobs N               settings calibrated at once (default: every core); GRID.csv\n"
    "                             is the same for any N\n"
    "\n"
    "With the image size known, every setting is also adjusted in OpenCV's model (its own fit\n"
    "to the same observations, as `zoomcal calibrate` does) and GRID.csv gains the channels\n"
    "cv_fx, cv_fy, cv_cx, cv_cy, cv_k1, cv_k2, cv_p1, cv_p2, cv_k3 (+ cv_k4..cv_k6 for the rational\n"
    "model) and cv_rms, in OpenCV's frame (v down): `zoomcal table lookup --format opencv|ros`\n"
    "interpolates them.\n";

int run(int argc, char **argv)
{
    cli::Args args(argc, argv, {"observations", "manifest", "output", "fix", "fix-principal-point", "r0",
                                "image-size", "critical", "principal-point", "jobs"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    cli::prepare_batch_heap();
    const std::string output = args.str("output", "");
    if (output.empty())
        throw UsageError("missing -o GRID.csv");
    zoom::GridOptions opt;
    opt.r0 = args.real("r0", 200);
    if (!(opt.r0 > 0))
        throw UsageError("--r0 must be positive");
    opt.fixed.intrinsics(adjust::P3) = true;
    if (args.has("fix"))
        adjust::fix_intrinsics_by_name(opt.fixed, args.list("fix"));
    if (args.has("fix-principal-point") && args.has("principal-point"))
        throw UsageError("--fix-principal-point and --principal-point exclude each other");
    if (args.has("fix-principal-point")) {
        auto pp = args.reals("fix-principal-point");
        if (pp.size() != 2)
            throw UsageError("--fix-principal-point takes X,Y");
        opt.principal_point = Eigen::Vector2d(pp[0], pp[1]);
    }
    if (args.has("principal-point")) {
        const io::PrincipalPointFile pp = io::read_principal_point_file(args.str("principal-point"));
        opt.principal_point = Eigen::Vector2d(pp.x0, pp.y0);
    }
    if (args.has("image-size"))
        opt.size = adjust::parse_image_size(args.str("image-size"));
    if (args.has("critical")) {
        opt.snooping.critical = args.real("critical"); // finite, else UsageError
        if (!(opt.snooping.critical > 0))
            throw UsageError("--critical must be > 0 (e.g. 3.29, two-sided 0.1 % per test)");
    }

    opt.jobs = cli::jobs_option(args);

    const std::string obs_path = args.str("observations"), manifest_path = args.str("manifest");
    const ObservationSet set = read_observation_set(obs_path);
    const auto &obs = set.observations;
    if (!args.has("image-size")) {
        if (set.image_width > 0) {
            opt.size = {set.image_width, set.image_height};
        } else {
            std::fprintf(stderr,
                         "zoomcal grid: warning: %s records no image size and --image-size is not given: the "
                         "initial principal point is the centre of the observations' extent, not of the image\n",
                         obs_path.c_str());
        }
    } else if (set.image_width > 0 && (set.image_width != opt.size.width || set.image_height != opt.size.height)) {
        std::fprintf(stderr, "zoomcal grid: warning: --image-size %dx%d differs from %s's image_size %dx%d\n",
                     opt.size.width, opt.size.height, obs_path.c_str(), set.image_width, set.image_height);
    }
    const auto captures = zoom::parse_manifest(read_text_file(manifest_path), manifest_path);
    zoom::GridResult grid;
    {
        // One step per setting; the number of settings is known once the manifest is matched,
        // so the line starts at the first callback.
        std::unique_ptr<cli::Progress> progress;
        opt.progress = [&](size_t, size_t total) {
            if (!progress)
                progress = std::make_unique<cli::Progress>("zoomcal grid", "settings", total);
            progress->step();
        };
        grid = zoom::calibrate_grid(obs, obs_path, captures, manifest_path, opt);
    }

    std::printf("%-10s %-10s %6s %12s %10s %10s %10s %8s %7s\n", "zoom", "focus", "images", "fx", "sigma_fx",
                "x0", "y0", "sigma0", "removed");
    for (const auto &s : grid.settings)
        std::printf("%-10g %-10g %6zu %12.2f %10.3g %10.2f %10.2f %8.4f %7zu\n", s.zoom, s.focus, s.images.size(),
                    s.value(adjust::FX), s.sigma(adjust::FX), s.value(adjust::X0), s.value(adjust::Y0), s.sigma0,
                    s.removed);
    for (const auto &f : grid.unobserved)
        std::printf("note: %s: no observations of %s\n", manifest_path.c_str(), f.c_str());
    io::write_file_atomic(output, zoom::format_grid_csv(grid, opt), true);
    std::fprintf(stderr, "zoomcal grid: wrote %s: %zu settings\n", output.c_str(), grid.settings.size());
    return 0;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(grid, "grid", "calibrate every zoom/focus setting of a capture manifest -> GRID.csv", zc::run);
