// zoomcal principal-point: the principal point by zooming (paper section 6.1) from an
// observations CSV whose images are the steps of a zoom sequence.
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "adjust/from_observations.h"
#include "adjust/principal_point.h"
#include "cli/args.h"
#include "cli/heap.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/output_file.h"
#include "io/result_yaml.h"

namespace zc {
namespace {

const char *const kHelp =
    "usage: zoomcal principal-point --observations OBS.csv [--min-extent PX] [--output PP.yaml]\n"
    "\n"
    "Principal point by zooming (Li & Lavest 1995, section 6.1): the images of OBS.csv are\n"
    "the steps of a zoom sequence of a still target; each point id traced across them gives\n"
    "a line, and the principal point is the least-squares intersection of all lines, with\n"
    "its covariance. World coordinates are not used. Pixels in o-xy (origin lower-left, y up).\n"
    "Use the result with: zoomcal calibrate --fix-principal-point X0,Y0\n"
    "\n"
    "  --min-extent PX   ignore tracks moving less than this (default 5 px)\n"
    "  --output FILE     also write x0, y0, sigma, covariance and the lines (YAML)\n";

int run(int argc, char **argv)
{
    cli::Args args(argc, argv, {"observations", "min-extent", "output"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    cli::prepare_batch_heap();
    const std::string path = args.str("observations");
    const double min_extent = args.real("min-extent", 5.0);
    if (!(min_extent >= 0))
        throw UsageError("--min-extent must be >= 0");
    adjust::Problem p = adjust::problem_from_observations(read_observations(path), path, 200);
    adjust::PrincipalPoint pp = adjust::principal_point_by_zooming(p, min_extent);
    const double sx = std::sqrt(pp.covariance(0, 0)), sy = std::sqrt(pp.covariance(1, 1));
    std::printf("%s: %zu zoom steps, %zu lines (%d tracks skipped)\n", path.c_str(), p.images.size(), pp.lines.size(),
                pp.skipped);
    std::printf("x0 = %.4f +- %.4f px\ny0 = %.4f +- %.4f px\ncorrelation %.3f, rms line distance %.4f px\n", pp.xy(0),
                sx, pp.xy(1), sy, pp.covariance(0, 1) / (sx * sy), pp.sigma0);
    if (args.has("output")) {
        const std::string out = args.str("output");
        // Written in memory, then atomically: a failed write leaves a previous file alone.
        cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
        cv::Mat cov = (cv::Mat_<double>(2, 2) << pp.covariance(0, 0), pp.covariance(0, 1), pp.covariance(1, 0),
                       pp.covariance(1, 1));
        fs << "source" << file_storage_string(path) << "x0" << pp.xy(0) << "y0" << pp.xy(1) << "sigma_x0" << sx
           << "sigma_y0" << sy << "covariance" << cov << "sigma0" << pp.sigma0 << "lines" << "[";
        for (const auto &l : pp.lines)
            fs << "{:" << "point" << file_storage_string(l.point) << "samples" << l.samples << "extent" << l.extent
               << "distance" << l.distance << "}";
        fs << "]";
        io::write_file_atomic(out, fs.releaseAndGetString());
        std::fprintf(stderr, "zoomcal principal-point: wrote %s\n", out.c_str());
    }
    return 0;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(principal_point, "principal-point", "principal point by zooming (section 6.1) from OBS.csv",
                    zc::run);
