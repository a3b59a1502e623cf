// zoomcal report: a calibration report in the browser, one self-contained HTML file.
#include <chrono>
#include <cstdio>

#include "cli/args.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/output_file.h"
#include "report/html.h"

namespace zc {
namespace {

const char *const kHelp =
    "usage: zoomcal report [--result RESULT.yaml [--observations OBS.csv]]\n"
    "                      [--grid GRID.csv] [--table LENS.zct] [--principal-point PP.yaml]\n"
    "                      [--zoom-observations ZOOM.csv] [--title TEXT] -o REPORT.html\n"
    "\n"
    "One HTML file (inline SVG figures drawn by gnuplot; no scripts, no network, no other files;\n"
    "printable) for judging a calibration by looking at it:\n"
    "  one setting (--result of `zoomcal calibrate`, --observations it was computed from):\n"
    "    residual vectors on the image per image, rms per image, the residual distribution\n"
    "    against the normal law of sigma0 with the removed blunders, the distortion (magnitude\n"
    "    contours and vectors, radial and decentring parts, radial profile), the correlation\n"
    "    matrix of the intrinsics, sigma per parameter, the camera positions around the target;\n"
    "  a zoom lens (--grid of `zoomcal grid`, --table of `zoomcal table build`,\n"
    "    --principal-point and --zoom-observations of `zoomcal principal-point`):\n"
    "    fx, fy, x0, y0 and the distortion terms against zoom per focus with sigma bars, the\n"
    "    table's surface per channel with the leave-one-out errors at the nodes, the principal\n"
    "    point by zooming (the tracks' lines and the error ellipse).\n"
    "What an input does not allow is listed under 'Not shown'. Needs gnuplot (gnuplot-nox).\n"
    "\n"
    "  -o, --output FILE   the HTML report (written atomically)\n"
    "  --title TEXT        the page's title (default: zoomcal calibration report)\n";

int run(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {"o", "result", "observations", "grid", "table", "principal-point", "zoom-observations", "title"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    const auto start = std::chrono::steady_clock::now();
    const std::string out = args.str("o");
    report::ReportInputs in;
    if (args.has("result"))
        in.result = report::read_result(args.str("result"));
    if (args.has("observations")) {
        if (!in.result)
            throw UsageError("--observations goes with --result (the observations the result was computed from)");
        in.observations_path = args.str("observations");
        in.observations = read_observations(in.observations_path);
    }
    if (args.has("grid"))
        in.grid = report::read_grid(args.str("grid"));
    if (args.has("table"))
        in.table = report::read_table(args.str("table"));
    if (args.has("principal-point"))
        in.pp = report::read_principal_point(args.str("principal-point"));
    if (args.has("zoom-observations")) {
        in.zoom_observations_path = args.str("zoom-observations");
        in.zoom_observations = read_observations(in.zoom_observations_path);
    }
    in.title = args.str("title", "");
    if (!in.result && !in.grid && !in.zoom_observations)
        throw UsageError("nothing to report: give --result RESULT.yaml, --grid GRID.csv or --zoom-observations "
                         "ZOOM.csv");
    const report::Report rep = report::build_report(in);
    io::write_file_atomic(out, rep.html);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("wrote %s: %d figures", out.c_str(), rep.figures);
    if (!rep.notes.empty())
        std::printf(", %zu not shown (listed in the report)", rep.notes.size());
    std::printf(", %.1f s\n", seconds);
    return 0;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(report, "report", "a calibration report in the browser (HTML, figures by gnuplot)", zc::run);
