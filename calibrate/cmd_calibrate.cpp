// zoomcal calibrate: the multi-image least-squares adjustment of OBS.csv (paper section 3)
// with data snooping, statistics and an OpenCV export, written to RESULT.yaml.
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <future>
#include <system_error>
#include <utility>

#include "adjust/from_observations.h"
#include "adjust/initial.h"
#include "adjust/opencv_export.h"
#include "adjust/robust.h"
#include "adjust/snooping.h"
#include "cli/args.h"
#include "cli/command.h"
#include "cli/heap.h"
#include "cli/parallel.h"
#include "export/read_initial.h"
#include "io/observations.h"
#include "io/output_file.h"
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
    "  --image-size WxH           image size in px (default: the size detect recorded in\n"
    "                             OBS.csv); needed for the OpenCV export (without it\n"
    "                             RESULT.yaml has none, with a warning) and used for the\n"
    "                             initial principal point (else the observations' extent)\n"
    "  --initial FILE             initial intrinsics from an OpenCV calibration (the\n"
    "                             sample's YAML/XML: camera_matrix, distortion_coefficients,\n"
    "                             image_width, image_height; or `zoomcal export --format\n"
    "                             opencv`) or a ROS camera_info YAML; its image size is used\n"
    "                             when --image-size is not given\n"
    "  --alpha A                  data snooping's family-wise error rate over all the\n"
    "                             tests (2 per point), 0 < A < 1 (default 0.001): clean\n"
    "                             data loses a point with probability A\n"
    "  --critical W               a per-test critical value instead (finite, > 0; 3.29 is\n"
    "                             0.1 % per coordinate, which removes good points from\n"
    "                             large data sets)\n"
    "  --no-snooping              keep every observation\n"
    "  --max-iterations N         of each adjustment (default 100, 1 .. 100000)\n"
    "  --full-covariance          also the dense correlation matrix of every free\n"
    "                             parameter (poses too: O(images^2) in size)\n"
    "  --strict                   warnings (below) are errors: exit 1, and RESULT.yaml is\n"
    "                             not replaced (the result goes to RESULT.rejected.yaml)\n"
    "\n"
    "Data snooping (Baarda's w-test with the a-posteriori sigma0) removes, in rounds, the\n"
    "worst point of every image whose |w| exceeds the critical value, re-adjusting and\n"
    "re-testing after each round. The critical value is printed and recorded.\n"
    "\n"
    "Warnings, for fits not to be believed (printed, recorded in RESULT.yaml):\n"
    "  sigma0 outside [0.5, 2] with the observations' own sigmas (they are wrong by\n"
    "  that factor; the reported sigmas are scaled by sigma0), more than 1 % of the\n"
    "  observations removed, a principal point outside the image, fx or fy not positive\n"
    "  or fx/fy outside [0.5, 2].\n"
    "\n"
    "The OpenCV export in RESULT.yaml (key opencv) is OpenCV's own model adjusted to the\n"
    "same observations (cv::calibrateCamera's least squares, from the converted values; 5\n"
    "coefficients, or\n"
    "the rational model's 8 where the 5 do not follow zoomcal's fit to 0.02 px), with its\n"
    "rms and its distance from zoomcal's fit. `zoomcal export` writes it for OpenCV, ROS\n"
    "and mrcal.\n"
    "\n"
    "Output: RESULT.yaml is replaced atomically (written to a temporary beside it, then\n"
    "renamed) and only by a converged result; a result that did not converge is written\n"
    "beside it as RESULT.unconverged.yaml (the previous RESULT.yaml is left as it was) and\n"
    "the exit status is 1. A write error (disk full, file-size limit) is exit 1 naming the\n"
    "file, with the previous file left byte-identical.\n"
    "\n"
    "Refuses (exit 1) non-finite or inconsistent observations, fewer equations than\n"
    "unknowns, and geometry that does not separate the parameters (naming them).\n";

std::string fmt(const char *f, double a, double b = 0, double c = 0)
{
    char buf[256];
    std::snprintf(buf, sizeof buf, f, a, b, c);
    return buf;
}

int run(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {"observations", "output", "fix", "fix-principal-point", "r0", "image-size", "critical", "alpha",
                    "max-iterations", "initial"},
                   {"no-snooping", "full-covariance", "strict"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    // Past a file-size limit a write then fails with EFBIG (reported, exit 1) instead of the
    // signal killing the process.
    std::signal(SIGXFSZ, SIG_IGN);
    const std::string output = args.str("output", "");
    if (output.empty())
        throw UsageError("missing -o RESULT.yaml");
    const std::string obs_path = args.str("observations");
    const double r0 = args.real("r0", 200);
    if (!(r0 > 0))
        throw UsageError("--r0 must be positive");

    adjust::Options opt;
    const long max_iterations = args.integer("max-iterations", 100);
    if (max_iterations < 1 || max_iterations > 100000)
        throw UsageError("--max-iterations must be 1 .. 100000");
    opt.max_iterations = int(max_iterations);
    opt.full_covariance = args.flag("full-covariance");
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
    bool size_known = args.has("image-size");
    if (size_known)
        size = adjust::parse_image_size(args.str("image-size"));
    exporting::InitialCamera initial;
    const bool has_initial = args.has("initial");
    if (has_initial) {
        const std::string ip = args.str("initial");
        initial = exporting::read_initial_camera(ip);
        if (initial.size.width > 0) {
            if (size_known && (size.width != initial.size.width || size.height != initial.size.height))
                throw InputError(ip + ": image size " + std::to_string(initial.size.width) + "x" +
                                 std::to_string(initial.size.height) + " differs from --image-size " +
                                 std::to_string(size.width) + "x" + std::to_string(size.height));
            size = initial.size;
            size_known = true;
        } else if (!size_known) {
            throw UsageError("--initial " + ip + " gives no image size (its cy needs the height): add --image-size WxH");
        }
    }
    adjust::SnoopingOptions snoop;
    if (args.has("critical") && args.has("alpha"))
        throw UsageError("--critical and --alpha exclude each other");
    if (args.has("critical")) {
        snoop.critical = args.real("critical"); // finite, else UsageError
        if (!(snoop.critical > 0))
            throw UsageError("--critical must be > 0 (e.g. 3.29, two-sided 0.1 % per test)");
    }
    if (args.has("alpha")) {
        snoop.alpha = args.real("alpha");
        if (!(snoop.alpha > 0 && snoop.alpha < 1))
            throw UsageError("--alpha must be between 0 and 1 (e.g. 0.001)");
    }
    const bool snooping = !args.flag("no-snooping");
    if (!snooping)
        snoop.max_fraction = 0;
    const bool strict = args.flag("strict");

    cli::prepare_batch_heap();
    // The loops' threads start now and prepare their heaps while this one reads OBS.csv.
    cli::start_pool(cli::jobs_for_points(SIZE_MAX));
    ObservationSet obs_set = read_observation_set(obs_path);
    const auto &obs = obs_set.observations;
    if (obs_set.image_width > 0) {
        // detect records the images' size in OBS.csv; it is the size unless the user says otherwise.
        if (!size_known) {
            size.width = obs_set.image_width;
            size.height = obs_set.image_height;
            size_known = true;
        } else if (size.width != obs_set.image_width || size.height != obs_set.image_height) {
            std::fprintf(stderr,
                         "zoomcal calibrate: WARNING: %s records image size %dx%d, --image-size says %dx%d; "
                         "using --image-size\n",
                         obs_path.c_str(), obs_set.image_width, obs_set.image_height, size.width, size.height);
        }
    }
    bool sigmas_given = false;
    for (const auto &o : obs)
        sigmas_given = sigmas_given || o.sigma > 0;
    adjust::Problem problem = adjust::problem_from_observations(obs, obs_path, r0);
    // The observations are in the problem now: their memory goes back to the heap for the
    // adjustment to use (fresh memory is the dearer kind: cli/heap.h).
    std::vector<Observation>().swap(obs_set.observations);
    adjust::validate(problem, opt);
    size = adjust::image_size_or_extent(problem, size);
    adjust::Parameters init;
    if (has_initial) {
        // The file's intrinsics, and every pose re-solved with them (the closed form is not needed).
        init.poses.assign(problem.images.size(), adjust::Pose::Zero());
        init.intrinsics = exporting::initial_intrinsics(initial, size, r0);
        init = exporting::initial_poses(problem, initial, size, init);
    } else {
        init = adjust::initial_values(problem, size);
    }
    if (!pp.empty()) {
        init.intrinsics(adjust::X0) = pp[0];
        init.intrinsics(adjust::Y0) = pp[1];
    }
    // Robust against gross blunders (adjust/robust.h): a robust first pass sets them aside, then
    // the least squares and the data snooping run as usual.
    adjust::SnoopingResult sr = adjust::adjust_robustly(problem, init, opt, snoop);

    // The report takes the cleaned problem and the result over (no copy: a megabyte each at 80
    // images); from here on they are rep.problem and rep.result.
    CalibrationReport rep;
    rep.source = obs_path;
    rep.problem = std::move(sr.cleaned);
    rep.result = std::move(sr.result);
    const auto &st = rep.result.statistics;
    const auto &P = rep.result.parameters.intrinsics;
    rep.removed = sr.removed;
    rep.fixed = opt.fixed;
    rep.size = size;
    rep.size_known = size_known;
    rep.sigmas_given = sigmas_given;
    rep.snooping_enabled = snooping;
    rep.family_wise = sr.family_wise;
    rep.alpha = sr.alpha;
    rep.critical = sr.critical;
    rep.tests = sr.tests;
    rep.rounds = sr.rounds;
    for (int k = 0; k < adjust::kIntrinsics; k++)
        if (!opt.fixed.intrinsics(k) && st.sigma_intrinsics(k) > 0)
            rep.moved_in_sigmas(k) = (P(k) - sr.first.parameters.intrinsics(k)) / st.sigma_intrinsics(k);

    // Warnings: fits not to be believed.
    size_t total = 0;
    for (const auto &im : problem.images)
        total += im.points.size();
    if (sigmas_given && (st.sigma0 > 2 || st.sigma0 < 0.5))
        rep.warnings.push_back(fmt("sigma0 = %.3g with the observations' own sigmas: they are %.3g times too ",
                                   st.sigma0, st.sigma0 > 1 ? st.sigma0 : 1 / st.sigma0) +
                               (st.sigma0 > 1 ? "small" : "large") +
                               " to describe these residuals (the reported sigmas are scaled by sigma0; the snooping "
                               "test uses it)");
    if (double(sr.removed.size()) > 0.01 * double(total))
        rep.warnings.push_back(fmt("data snooping removed %.0f of %.0f observations (%.2g %%, more than 1 %%): "
                                   "a model error or a mixed data set rather than blunders?",
                                   double(sr.removed.size()), double(total),
                                   100.0 * double(sr.removed.size()) / double(total)));
    if (P(adjust::X0) < 0 || P(adjust::X0) > size.width - 1 || P(adjust::Y0) < 0 || P(adjust::Y0) > size.height - 1)
        rep.warnings.push_back(fmt("the principal point (%.6g, %.6g) is outside the image", P(adjust::X0),
                                   P(adjust::Y0)) +
                               (size_known ? "" : " (the observations' extent; no --image-size)"));
    if (!(P(adjust::FX) > 0 && P(adjust::FY) > 0) || !(P(adjust::FX) / P(adjust::FY) >= 0.5) ||
        !(P(adjust::FX) / P(adjust::FY) <= 2))
        rep.warnings.push_back(fmt("fx = %.6g, fy = %.6g: not a physical camera", P(adjust::FX), P(adjust::FY)));

    const bool rejected = strict && !rep.warnings.empty();
    const std::string written = !rep.result.converged ? beside_path(output, "unconverged")
                                : rejected           ? beside_path(output, "rejected")
                                                     : output;
    // The OpenCV re-adjustment on a thread of its own while this one formats RESULT.yaml's head
    // and residuals, which do not depend on it, writes them to the staged file and flushes them
    // to the disk (each is about a fifth of the command's time at 10,000 points); then the tail
    // with OpenCV's model. The file is renamed into place only when complete and synced
    // (io/output_file.h), and removed when anything fails before: the same file as one step
    // after the other. A device or pipe (-o /dev/stdout) is written once, at the end.
    std::future<adjust::OpenCvModel> opencv;
    auto adjust_opencv = [&] {
        cli::prepare_thread_heap(); // its own arena, as the main heap (cli/heap.h)
        return adjust::adjust_opencv(rep.problem, rep.result.parameters, opt.fixed, size);
    };
    bool opencv_inline = false;
    if (size_known && rep.result.converged) {
        try {
            opencv = std::async(std::launch::async, adjust_opencv);
        } catch (const std::system_error &) {
            opencv_inline = true; // no thread to be had: one after the other
        }
    }
    {
        io::StagedOutput out(written);
        std::string text = result_yaml_head(rep);
        if (!out.direct()) { // a device or a pipe gets nothing before the whole is known
            // Part by part: the residuals (3 MB at 80 images) are never copied into one string.
            out.write(text);
            text.clear();
            for (std::string &part : result_yaml_residual_parts(rep)) {
                out.write(part);
                std::string().swap(part);
            }
            out.sync();
        } else {
            text += result_yaml_residuals(rep);
        }
        if (opencv.valid())
            rep.opencv = opencv.get(); // rethrows what the re-adjustment threw
        else if (opencv_inline)
            rep.opencv = adjust_opencv();
        text += result_yaml_tail(rep);
        out.write(text);
        out.commit(true);
    }

    std::printf("%s: %zu images, %d equations, %d unknowns, redundancy %d (q = %.3f)\n", obs_path.c_str(),
                problem.images.size(), st.equations, st.unknowns, st.redundancy, st.relative_redundancy);
    std::printf("%s after %d iteration%s; sigma0 = %.4f, rms = %.4f px; %zu blunder(s) removed\n",
                rep.result.converged ? "converged" : "NOT converged", rep.result.iterations,
                rep.result.iterations == 1 ? "" : "s", st.sigma0, st.rms,
                sr.removed.size());
    if (snooping) {
        if (sr.family_wise)
            std::printf("data snooping: critical value %.3f (family-wise alpha %.3g over %d tests), %d round(s)\n",
                        sr.critical, sr.alpha, sr.tests, sr.rounds);
        else
            std::printf("data snooping: critical value %.3f per test (given), %d round(s)\n", sr.critical,
                        sr.rounds);
    }
    for (int k = 0; k < adjust::kIntrinsics; k++) {
        std::printf("  %-3s %14.6g  +- %-10.3g", adjust::intrinsic_name(k), P(k), st.sigma_intrinsics(k));
        if (opt.fixed.intrinsics(k))
            std::printf(" (fixed)");
        else if (!sr.removed.empty())
            std::printf(" moved %+.2f sigma by the removals", rep.moved_in_sigmas(k));
        std::printf("\n");
    }
    for (const auto &b : sr.removed)
        std::printf("  removed %s/%s (line %d): w = %.2f\n", b.image.c_str(), b.point.c_str(), b.line, b.w);
    if (rep.opencv.adjusted) {
        const auto &c = rep.opencv;
        std::printf("OpenCV export (%s, re-adjusted to the same %d points): rms %.4g px (from %.4g px converted); "
                    "%.3g px rms (max %.3g) from zoomcal's projections; over the %dx%d image %.3g px rms (max %.3g) "
                    "with K aligned, %.3g px rms (max %.3g) without\n",
                    c.rational() ? "rational, 8 coefficients" : "5 coefficients", c.points, c.rms, c.start_rms,
                    c.vs_zoomcal_rms, c.vs_zoomcal_max, size.width, size.height, c.image_rms, c.image_max,
                    c.raw_image_rms, c.raw_image_max);
        if (!c.note.empty())
            std::fprintf(stderr, "zoomcal calibrate: %s: %s\n", c.follows ? "note" : "warning", c.note.c_str());
    } else if (!size_known) {
        std::fprintf(stderr,
                     "zoomcal calibrate: WARNING: no --image-size: the image size is unknown, so RESULT.yaml has no "
                     "OpenCV export (its cy = (H - 1) - y0 needs the height) and `zoomcal export` will refuse it; "
                     "the initial principal point was taken from the observations' extent %dx%d\n",
                     size.width, size.height);
    }
    for (const auto &w : rep.warnings)
        std::fprintf(stderr, "zoomcal calibrate: warning: %s\n", w.c_str());
    if (!rep.result.converged) {
        std::fprintf(stderr, "zoomcal calibrate: the adjustment did not converge: wrote %s, %s left as it was\n",
                     written.c_str(), output.c_str());
        return 1;
    }
    if (rejected) {
        std::fprintf(stderr, "zoomcal calibrate: --strict: %zu warning(s): wrote %s, %s left as it was\n",
                     rep.warnings.size(), written.c_str(), output.c_str());
        return 1;
    }
    std::printf("wrote %s\n", written.c_str());
    return 0;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(calibrate, "calibrate", "least-squares calibration of OBS.csv with statistics -> RESULT.yaml",
                    zc::run);
