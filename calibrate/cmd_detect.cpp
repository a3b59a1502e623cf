// zoomcal detect IMAGE... --target TARGET.yaml -o OBS.csv [--overlay DIR]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>

#include "cli/args.h"
#include "cli/command.h"
#include "detect/detect.h"
#include "detect/overlay.h"

namespace {

const char *const kHelp =
    "usage: zoomcal detect IMAGE... --target TARGET.yaml -o|--output OBS.csv [--overlay DIR]\n"
    "                      [--window N] [--no-refine] [--keep-going]\n\n"
    "Finds and identifies the target's control points in every image (paper section 5) and\n"
    "writes them as observations (image,point,X,Y,Z,x,y,sigma; pixels in o-xy: x = column,\n"
    "y = (H-1) - row). Line targets (cube, grid) are fitted with Peuchot's cross model over a\n"
    "(2N+1)^2 window (--window N, default 15: 31 x 31), chessboard corners with a saddle model,\n"
    "circle centres corrected for perspective; --no-refine keeps the raw detections.\n"
    "--overlay DIR (created when missing) writes DIR/<image>.overlay.png: the identified points\n"
    "joined in target order, row colours, ids on every n-th row, rejected (red x), missing\n"
    "(yellow squares), the counts under the image. An image without the target is an error (exit 1) unless --keep-going,\n"
    "which reports it and goes on. $ZC_DETECT_VERBOSE set: every rejected point's reason.\n"
    "OBS.csv records the images' size (\"# image_size: WxH\") for calibrate, grid and table.\n";

std::string base_name(const std::string &path)
{
    size_t s = path.find_last_of('/');
    return s == std::string::npos ? path : path.substr(s + 1);
}

int run_detect(int argc, char **argv)
{
    zc::cli::Args args(argc, argv, {"target", "output", "overlay", "window"}, {"no-refine", "keep-going"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    if (args.positional().empty())
        throw zc::UsageError("no IMAGE given");
    zc::Target target = zc::read_target(args.str("target"));
    const std::string out = args.str("output", "");
    if (out.empty())
        throw zc::UsageError("missing -o OBS.csv");
    zc::DetectOptions opt;
    opt.refine = !args.flag("no-refine");
    long n = args.integer("window", 15);
    if (n < 4 || n > 100)
        throw zc::UsageError("option --window must be in [4, 100]");
    opt.fit.half_window = static_cast<int>(n);
    std::string overlay = args.str("overlay", "");
    if (!overlay.empty())
        zc::make_directories(overlay); // created when missing
    std::vector<zc::Observation> all;
    int failed = 0;
    int width = 0, height = 0; // the images' common size; -1 once two sizes differ
    for (const std::string &path : args.positional()) {
        try {
            cv::Mat img = zc::read_image(path);
            if (width == 0) {
                width = img.cols;
                height = img.rows;
            } else if (width > 0 && (img.cols != width || img.rows != height)) {
                std::fprintf(stderr,
                             "zoomcal detect: warning: %s is %dx%d, the images before it %dx%d: OBS.csv gets no "
                             "image_size, give --image-size to calibrate/grid\n",
                             path.c_str(), img.cols, img.rows, width, height);
                width = height = -1;
            }
            zc::Detection det = zc::detect_target(img, target, path, opt);
            std::fprintf(stderr, "zoomcal detect: %s: %zu points identified, %zu rejected, %zu missing\n",
                         path.c_str(), det.points.size(), det.rejected.size(), det.missing.size());
            for (const std::string &why : det.rejected_why)
                if (why.compare(0, 5, "face ") == 0 || std::getenv("ZC_DETECT_VERBOSE"))
                    std::fprintf(stderr, "zoomcal detect: %s: %s\n", path.c_str(), why.c_str());
            all.insert(all.end(), det.points.begin(), det.points.end());
            if (!overlay.empty())
                zc::write_overlay(overlay + "/" + base_name(path) + ".overlay.png", img, det, &target);
        } catch (const zc::InputError &e) {
            if (!args.flag("keep-going"))
                throw;
            std::fprintf(stderr, "zoomcal detect: %s\n", e.what());
            failed++;
        }
    }
    if (all.empty())
        throw zc::InputError("no control point found in any image");
    zc::write_observations(out, all, std::max(width, 0), std::max(height, 0));
    std::fprintf(stderr, "zoomcal detect: wrote %s: %zu observations%s\n", out.c_str(), all.size(),
                 failed ? (" (" + std::to_string(failed) + " images without the target)").c_str() : "");
    return 0;
}

} // namespace

ZC_REGISTER_COMMAND(detect, "detect", "find and identify control points in images (OBS.csv)", run_detect);
