// zoomcal target KIND [--rows R --cols C --spacing MM ...] -o TARGET.yaml
#include <cstdio>

#include "cli/args.h"
#include "cli/command.h"
#include "target/target.h"

namespace {

const char *const kHelp =
    "usage: zoomcal target KIND [--rows R] [--cols C] [--spacing MM] [--line-width MM]\n"
    "                     [--radius MM] [--size MM] -o TARGET.yaml\n\n"
    "Writes a calibration target model: its parameters and every control point's world\n"
    "coordinates (mm). KIND is one of\n"
    "  cube        inside corner of a cube, white lines on black (paper section 4.3);\n"
    "              --size (400) edge length, --spacing (50), --line-width (4)\n"
    "  grid        flat white line grid with a centre dot (section 6.1.2); R x C crossings\n"
    "              (9 x 11), --spacing (20), --line-width (2), --radius dot radius (spacing/4)\n"
    "  chessboard  R x C inner corners (6 x 9), --spacing square size (20)\n"
    "  circles     R x C black circles on white (4 x 5), --spacing (20), --radius (0.3 spacing)\n"
    "  acircles    OpenCV's asymmetric grid, patternSize (C, R) (11 x 4), --spacing (20),\n"
    "              --radius (0.35 spacing)\n"
    "Points are numbered as OpenCV numbers them (id \"i_j\", index i*C + j); cube ids are\n"
    "\"FACE_k_l\" with FACE one of XY, YZ, ZX.\n";

int run_target(int argc, char **argv)
{
    zc::cli::Args args(argc, argv, {"rows", "cols", "spacing", "line-width", "radius", "size", "o", "output"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    if (args.positional().size() != 1)
        throw zc::UsageError("expected exactly one KIND");
    zc::TargetKind kind = zc::kind_from_name(args.positional()[0]);
    zc::TargetParams p;
    auto positive = [&](const char *name) {
        double v = args.real(name, 0);
        if (args.has(name) && v <= 0)
            throw zc::UsageError(std::string("option --") + name + " must be > 0");
        return v;
    };
    auto count = [&](const char *name) {
        long v = args.integer(name, 0);
        if (args.has(name) && (v < 2 || v > 1000))
            throw zc::UsageError(std::string("option --") + name + " must be in [2, 1000]");
        return static_cast<int>(v);
    };
    p.rows = count("rows");
    p.cols = count("cols");
    p.spacing = positive("spacing");
    p.line_width = positive("line-width");
    p.feature = positive("radius");
    p.size = positive("size");
    std::string out = args.has("o") ? args.str("o") : args.str("output");
    zc::Target t = zc::make_target(kind, p);
    zc::write_target(out, t);
    std::fprintf(stderr, "zoomcal target: wrote %s: %s with %zu control points\n", out.c_str(), zc::kind_name(kind),
                 t.points.size());
    return 0;
}

} // namespace

ZC_REGISTER_COMMAND(target, "target", "write a calibration target model (TARGET.yaml)", run_target);
