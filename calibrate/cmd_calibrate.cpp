// zoomcal calibrate: the multi-image least-squares adjustment of OBS.csv (paper section 3)
// with data snooping, statistics and an OpenCV-convention export, written to RESULT.yaml.
#include <cmath>
#include <cstdio>

#include "adjust/from_observations.h"
#include "adjust/initial.h"
#include "adjust/opencv_export.h"
#include "adjust/snooping.h"
#include "cli/args.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/result_yaml.h"

namespace zc {
namespace {

const char *const kHelp =
    "usage: zoomcal calibrate --observations OBS.csv [options] -o RESULT.yaml\n"
    "\n"
    "Least-squares calibration (Li & Lavest 1995, section 3) of the ten intrinsics\n"
    "[x0,y0,a1,a2,a3,p1,p2,p3,fx,fy] and one pose per image from OBS.csv\n"
    "(image,point,X,Y,Z,x,y[,sigma]; pixels in o-xy: origin lower-left, y up).\n"
    "\n"
    "options:\n"
    "  --observations FILE        the observations CSV (required)\n"
    "  -o, --output FILE          RESULT.yaml (OpenCV FileStorage) (required)\n"
    "  --fix NAMES                intrinsics held fixed, comma-separated, or 'none'\n"
    "                             (default: p3, which only matters with strong decentring)\n"
    "  --fix-principal-point X,Y  hold x0, y0 fixed at X, Y (e.g. from principal-point)\n"
    "  --r0 PX                    radius of zero radial distortion (default 200)\n"
    "  --image-size WxH           image size in px (default: the observations' extent);\n"
    "                             used for the initial principal point and the OpenCV export\n"
    "  --critical W               data-snooping critical value (default 3.29)\n"
    "  --no-snooping              keep every observation\n"
    "\n"
    "Refuses (exit 1) non-finite or inconsistent observations, fewer equations than\n"
    "unknowns, and geometry that does not separate the parameters (naming them).\n";

int run(int argc, char **argv)
{
    cli::Args args(argc, argv, {"observations", "output", "fix", "fix-principal-point", "r0", "image-size", "critical"},
                   {"no-snooping"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    const std::string output = args.str("output", "");
    if (output.empty())
        throw UsageError("missing -o RESULT.yaml");
    const std::string obs_path = args.str("observations");
    const double r0 = args.real("r0", 200);
    if (!(r0 > 0))
        throw UsageError("--r0 must be positive");

    adjust::Options opt;
    opt.full_covariance = true; // RESULT.yaml holds the full correlation matrix
    opt.fixed.intrinsics(adjust::P3) = true;
    if (args.has("fix"))
        adjust::fix_intrinsics_by_name(opt.fixed, args.list("fix"));
    std::vector<double> pp;
    if (args.has("fix-principal-point")) {
        pp = args.reals("fix-principal-point");
        if (pp.size() != 2)
            throw UsageError("--fix-principal-point takes X,Y");
        opt.fixed.intrinsics(adjust::X0) = opt.fixed.intrinsics(adjust::Y0) = true;
    }
    adjust::ImageSize size;
    if (args.has("image-size"))
        size = adjust::parse_image_size(args.str("image-size"));

    const auto obs = read_observations(obs_path);
    adjust::Problem problem = adjust::problem_from_observations(obs, obs_path, r0);
    adjust::validate(problem, opt);
    size = adjust::image_size_or_extent(problem, size);
    adjust::Parameters init = adjust::initial_values(problem, size);
    if (!pp.empty()) {
        init.intrinsics(adjust::X0) = pp[0];
        init.intrinsics(adjust::Y0) = pp[1];
    }
    adjust::SnoopingOptions snoop;
    snoop.critical = args.real("critical", 3.29);
    if (args.flag("no-snooping"))
        snoop.max_fraction = 0;
    adjust::SnoopingResult sr = adjust::adjust_with_data_snooping(problem, init, opt, snoop);

    CalibrationReport rep;
    rep.source = obs_path;
    rep.problem = sr.cleaned;
    rep.result = sr.result;
    rep.removed = sr.removed;
    rep.fixed = opt.fixed;
    rep.size = size;
    rep.opencv = adjust::to_opencv(sr.result.parameters, r0, size);
    write_result_yaml(output, rep);

    const auto &st = sr.result.statistics;
    std::printf("%s: %zu images, %d equations, %d unknowns, redundancy %d (q = %.3f)\n", obs_path.c_str(),
                problem.images.size(), st.equations, st.unknowns, st.redundancy, st.relative_redundancy);
    std::printf("%s after %d iterations; sigma0 = %.4f, rms = %.4f px; %zu blunder(s) removed\n",
                sr.result.converged ? "converged" : "NOT converged", sr.result.iterations, st.sigma0, st.rms,
                sr.removed.size());
    for (int k = 0; k < adjust::kIntrinsics; k++)
        std::printf("  %-3s %14.6g  +- %-10.3g%s\n", adjust::intrinsic_name(k), sr.result.parameters.intrinsics(k),
                    st.sigma_intrinsics(k), opt.fixed.intrinsics(k) ? " (fixed)" : "");
    for (const auto &b : sr.removed)
        std::printf("  removed %s/%s (line %d): w = %.2f\n", b.image.c_str(), b.point.c_str(), b.line, b.w);
    std::printf("OpenCV export: distortion fit rms %.3g px, max %.3g px over the %dx%d image\n", rep.opencv.fit_rms,
                rep.opencv.fit_max, size.width, size.height);
    std::printf("wrote %s\n", output.c_str());
    return sr.result.converged ? 0 : 1;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(calibrate, "calibrate", "least-squares calibration of OBS.csv with statistics -> RESULT.yaml",
                    zc::run);
