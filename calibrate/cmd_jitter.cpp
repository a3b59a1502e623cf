// zoomcal jitter FRAMES... --target TARGET.yaml [--average N]
#include <cstdio>

#include "cli/args.h"
#include "cli/command.h"
#include "detect/detect.h"
#include "jitter/jitter.h"

namespace {

const char *const kHelp =
    "usage: zoomcal jitter FRAME... --target TARGET.yaml [--average N] [--window N]\n\n"
    "Line-jitter experiment of the paper's section 2.3 (Table 1): detects the target's\n"
    "crosses in consecutive frames of a still scene and prints the mean, sigma and max |.|\n"
    "of the differences of their coordinates between consecutive frames, in x and y (px),\n"
    "for single frames and, with --average N, for averages of N consecutive frames (the\n"
    "frames are grouped N by N; at least 2N frames are needed).\n";

zc::JitterStats analyse(const std::vector<cv::Mat> &imgs, const std::vector<std::string> &names,
                        const zc::Target &t, const zc::DetectOptions &opt)
{
    std::vector<std::vector<zc::Observation>> frames;
    for (size_t k = 0; k < imgs.size(); k++)
        frames.push_back(zc::detect_target(imgs[k], t, names[k], opt).points);
    return zc::frame_differences(frames);
}

int run_jitter(int argc, char **argv)
{
    zc::cli::Args args(argc, argv, {"target", "average", "window"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    const std::vector<std::string> &paths = args.positional();
    if (paths.size() < 2)
        throw zc::UsageError("need at least two FRAMEs");
    zc::Target t = zc::read_target(args.str("target"));
    zc::DetectOptions opt;
    long w = args.integer("window", 15);
    if (w < 4 || w > 100)
        throw zc::UsageError("option --window must be in [4, 100]");
    opt.fit.half_window = static_cast<int>(w);
    long n = args.integer("average", 1);
    if (n < 1 || (n > 1 && static_cast<size_t>(2 * n) > paths.size()))
        throw zc::UsageError("option --average N needs N >= 1 and at least 2N frames");
    std::vector<cv::Mat> imgs;
    for (const std::string &p : paths)
        imgs.push_back(zc::read_image(p));
    std::vector<std::pair<std::string, zc::JitterStats>> cols;
    cols.push_back({"single frame", analyse(imgs, paths, t, opt)});
    if (n > 1) {
        std::vector<cv::Mat> avg;
        std::vector<std::string> names;
        for (size_t k = 0; k + n <= imgs.size(); k += n) {
            std::vector<cv::Mat> group(imgs.begin() + k, imgs.begin() + k + n);
            std::vector<std::string> gnames(paths.begin() + k, paths.begin() + k + n);
            avg.push_back(zc::average_frames(group, gnames));
            names.push_back("average of " + gnames.front() + "..." + gnames.back());
        }
        cols.push_back({std::to_string(n) + "-frame averaged", analyse(avg, names, t, opt)});
    }
    std::printf("differences of cross coordinates between consecutive images (px)\n%-6s", "");
    for (const auto &c : cols)
        std::printf("  %-22s", c.first.c_str());
    std::printf("\n%-6s", "");
    for (size_t k = 0; k < cols.size(); k++)
        std::printf("  %-10s %-11s", "x", "y");
    const char *rows[3] = {"mean", "sigma", "max"};
    for (int r = 0; r < 3; r++) {
        std::printf("\n%-6s", rows[r]);
        for (const auto &c : cols) {
            const zc::AxisStats &x = c.second.x, &y = c.second.y;
            double vx = r == 0 ? x.mean : r == 1 ? x.sigma : x.max, vy = r == 0 ? y.mean : r == 1 ? y.sigma : y.max;
            std::printf("  %-10.4f %-11.4f", vx, vy);
        }
    }
    std::printf("\n%-6s", "n");
    for (const auto &c : cols)
        std::printf("  %-22s", (std::to_string(c.second.count) + " in " + std::to_string(c.second.pairs) + " pairs").c_str());
    std::printf("\n");
    return 0;
}

} // namespace

ZC_REGISTER_COMMAND(jitter, "jitter", "line-jitter statistics of consecutive frames (Table 1)", run_jitter);
