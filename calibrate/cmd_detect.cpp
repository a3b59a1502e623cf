// zoomcal detect IMAGE... --target TARGET.yaml -o OBS.csv [--overlay DIR]
#include <algorithm>
#include <map>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/parallel.h"
#include "cli/progress.h"
#include "detect/detect.h"
#include "detect/overlay.h"

namespace {

const char *const kHelp =
    "usage: zoomcal detect IMAGE... --target TARGET.yaml -o|--output OBS.csv [--overlay DIR]\n"
    "                      [--window N] [--no-refine] [--keep-going] [-j|--jobs N]\n\n"
    "Finds and identifies the target's control points in every image (paper section 5) and\n"
    "writes them as observations (image,point,X,Y,Z,x,y,sigma; pixels in o-xy: x = column,\n"
    "y = (H-1) - row). Line targets (cube, grid) are fitted with Peuchot's cross model over a\n"
    "(2N+1)^2 window (--window N, default 15: 31 x 31), chessboard corners with a saddle model,\n"
    "circle centres corrected for perspective; --no-refine keeps the raw detections.\n"
    "--overlay DIR (created when missing) writes DIR/<image>.overlay.png: the identified points\n"
    "joined in target order, row colours, ids on every n-th row, rejected (red x), missing\n"
    "(yellow squares), the counts under the image. An image without the target is an error (exit 1) unless --keep-going,\n"
    "which reports it and goes on. $ZC_DETECT_VERBOSE set: every rejected point's reason.\n"
    "-j N: N images at a time (default: every core); the output is the same for any N. On a\n"
    "terminal, a progress line (count, rate, time left) is shown on stderr.\n"
    "OBS.csv records the images' size (\"# image_size: WxH\") for calibrate, grid and table.\n";

std::string base_name(const std::string &path)
{
    size_t s = path.find_last_of('/');
    return s == std::string::npos ? path : path.substr(s + 1);
}

int run_detect(int argc, char **argv)
{
    zc::cli::Args args(argc, argv, {"target", "output", "overlay", "window", "jobs"}, {"no-refine", "keep-going"});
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
    const std::vector<std::string> &images = args.positional();
    if (!overlay.empty()) { // one overlay per image name: two images of one name would overwrite each other's
        std::map<std::string, std::string> seen;
        for (const std::string &path : images) {
            auto [it, fresh] = seen.emplace(base_name(path), path);
            if (!fresh && it->second != path)
                throw zc::UsageError("--overlay: " + it->second + " and " + path + " have the same name; their "
                                     "overlays would overwrite each other");
        }
    }
    const int jobs = zc::cli::jobs_option(args);
    if (jobs > 1)
        cv::setNumThreads(1); // the images are the parallel work; OpenCV's own threads would only compete

    // Each image is detected on its own (in parallel with -j); what it prints and finds is kept by
    // index and printed in the order of the command line as soon as every image before it is done,
    // so the output is the same for any -j.
    struct ImageResult {
        std::vector<zc::Observation> points;
        std::string log;
        int width = 0, height = 0;
        bool failed = false, done = false;
    };
    std::vector<ImageResult> results(images.size());
    std::vector<zc::Observation> all;
    int failed = 0;
    int width = 0, height = 0; // the images' common size; -1 once two sizes differ
    std::size_t next_to_print = 0;
    std::mutex order_mutex;
    zc::cli::Progress progress("zoomcal detect", "images", images.size());
    auto flush_in_order = [&]() { // under order_mutex
        while (next_to_print < results.size() && results[next_to_print].done) {
            ImageResult &r = results[next_to_print];
            const std::string &path = images[next_to_print];
            std::string text;
            if (!r.failed) {
                if (width == 0) {
                    width = r.width;
                    height = r.height;
                } else if (width > 0 && (r.width != width || r.height != height)) {
                    text += "zoomcal detect: warning: " + path + " is " + std::to_string(r.width) + "x" +
                            std::to_string(r.height) + ", the images before it " + std::to_string(width) + "x" +
                            std::to_string(height) + ": OBS.csv gets no image_size, give --image-size to "
                            "calibrate/grid\n";
                    width = height = -1;
                }
                all.insert(all.end(), r.points.begin(), r.points.end());
            } else {
                failed++;
            }
            text += r.log;
            progress.print(text);
            r = ImageResult{};
            r.done = true;
            next_to_print++;
        }
    };
    zc::cli::parallel_for(images.size(), jobs, [&](std::size_t i) {
        const std::string &path = images[i];
        ImageResult r;
        try {
            cv::Mat img = zc::read_image(path);
            r.width = img.cols;
            r.height = img.rows;
            zc::Detection det = zc::detect_target(img, target, path, opt);
            char line[512];
            std::snprintf(line, sizeof line, "%zu points identified, %zu rejected, %zu missing\n",
                          det.points.size(), det.rejected.size(), det.missing.size());
            r.log += "zoomcal detect: " + path + ": " + line;
            for (const std::string &why : det.rejected_why)
                if (why.compare(0, 5, "face ") == 0 || std::getenv("ZC_DETECT_VERBOSE"))
                    r.log += "zoomcal detect: " + path + ": " + why + "\n";
            if (!overlay.empty())
                zc::write_overlay(overlay + "/" + base_name(path) + ".overlay.png", img, det, &target);
            r.points = std::move(det.points);
        } catch (const zc::InputError &e) {
            if (!args.flag("keep-going"))
                throw;
            r.log += std::string("zoomcal detect: ") + e.what() + "\n";
            r.failed = true;
            r.points.clear();
        }
        r.done = true;
        std::lock_guard<std::mutex> lock(order_mutex);
        results[i] = std::move(r);
        progress.step();
        flush_in_order();
    });
    progress.finish();
    if (all.empty())
        throw zc::InputError("no control point found in any image");
    zc::write_observations(out, all, std::max(width, 0), std::max(height, 0));
    std::fprintf(stderr, "zoomcal detect: wrote %s: %zu observations%s\n", out.c_str(), all.size(),
                 failed ? (" (" + std::to_string(failed) + " images without the target)").c_str() : "");
    return 0;
}

} // namespace

ZC_REGISTER_COMMAND(detect, "detect", "find and identify control points in images (OBS.csv)", run_detect);
