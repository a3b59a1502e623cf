// `zoomcal table build|lookup|info|check`: the command-line side of the table builder
// (file I/O and printing); the math is in table/builder.cpp, the lookup in lib.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/output_file.h"
#include "export/camera_export.h"
#include "table/builder.h"
#include "table/emit_c.h"
#include "table/export_table.h"
#include "table/grid.h"
#include "table/import_lensfun.h"
#include "table/opencv_channels.h"
#include "table/table_image.h"
#include "table/table_cmd.h"
#include "zoomcal/zoomcal.h"

namespace zc::table {
namespace {

const char *const kUsage =
    "usage: zoomcal table build --grid GRID.csv -o OUT.zct [--emit-c OUT.c] [options]\n"
    "       zoomcal table lookup TABLE.zct --zoom Z --focus F [--json | --format opencv|ros]\n"
    "       zoomcal table info TABLE.zct\n"
    "       zoomcal table check TABLE.zct --grid HELD_OUT.csv\n"
    "       zoomcal table export TABLE.zct --format ulens|lensfun -o FILE (--sensor-width MM |\n"
    "         --pixel-pitch UM)   (Unreal lens file, lensfun XML; --help for more)\n"
    "       zoomcal table import-lensfun --maker M --model L --image-size WxH [--crop-factor C]\n"
    "         [--r0 PX] -o GRID.csv   (a lens of lensfun's database; --help for more)\n"
    "\n"
    "Zoom/focus tables (tables/FORMAT.md): calibrated parameters at a grid of zoom x focus\n"
    "motor settings, interpolated by bicubic Hermite patches (lib: zc_table_lookup).\n"
    "\n"
    "build: GRID.csv has the header zoom,focus,<channel>...[,sigma_<channel>...], one row per\n"
    "  calibrated setting, forming a rectilinear grid. Per channel the builder measures the\n"
    "  leave-one-out error of each derivative scheme (natural, parabolic, akima, pchip, damped) in the\n"
    "  value and log spaces and keeps the best; the figures go to stdout and into the table.\n"
    "    --emit-c OUT.c     also write C source (OUT.c and OUT.h) with the image as an array\n"
    "    --symbol NAME      its C name (default zc_table_<OUT stem>)\n"
    "    --space S          auto (default), value or log for every channel\n"
    "    --method M         auto (default), natural, parabolic, akima, pchip or damped\n"
    "    --zoom-axis A      motor (default: motor units) or focal (the zoom values are focal\n"
    "                       lengths, > 0, e.g. mm: each channel may then be interpolated over\n"
    "                       1/zoom or log zoom, chosen by leave-one-out, on a refined axis)\n"
    "    --r0 PX            radius of zero radial distortion, pixels (default 200, the paper's)\n"
    "    --image-size WxH   image size in pixels (default: GRID.csv's image_size, which `zoomcal grid`\n"
    "                       records; else unknown, 0x0)\n"
    "    --quiet            do not print the leave-one-out report\n"
    "    SOURCE_DATE_EPOCH  (environment) build date to record, for reproducible tables\n"
    "lookup: every channel's value (its calibration sigma, and the builder's estimate of the\n"
    "  interpolation error, both in the channel's units) at a setting; outside the grid the setting is\n"
    "  clamped to the edge, with a warning on stderr (and \"clamped\": true in --json). With OpenCV's\n"
    "  channels, --json also gives \"opencv\": fx, fy, cx, cy and D (k1 k2 p1 p2 k3 [k4 k5 k6]) in\n"
    "  OpenCV's units and frame.\n"
    "  --format opencv|ros: K and D at the setting in OpenCV's model and frame (v down), as an\n"
    "  OpenCV calibration-sample YAML or a ROS camera_info YAML (--camera-name NAME), from the\n"
    "  table's cv_* channels (OpenCV's model re-adjusted per setting by `zoomcal grid\n"
    "  --image-size`; the terms stored in pixel units, k1 / fx^2 .., and interpolated alike):\n"
    "  no conversion of zoomcal's model at run time.\n"
    "info: sizes, axes, channels and the provenance text.\n"
    "check: error per channel at held-out settings (any CSV of the GRID format, not\n"
    "  necessarily rectilinear): median and max, absolute and relative.\n";

std::string build_date()
{
    std::time_t t = std::time(nullptr);
    if (const char *e = std::getenv("SOURCE_DATE_EPOCH")) {
        const auto v = cli::parse_integer(e);
        if (!v || *v < 0)
            throw UsageError(std::string("SOURCE_DATE_EPOCH='") + e + "' is not a count of seconds");
        t = std::time_t(*v);
    }
    char b[32];
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return b;
}

std::string num(double v)
{
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
}

int cmd_build(int argc, char **argv)
{
    cli::Args a(argc, argv, {"grid", "o", "emit-c", "symbol", "space", "method", "r0", "image-size", "zoom-axis"},
                {"quiet"});
    if (a.help()) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    a.no_positional();
    if (!a.has("o"))
        throw UsageError("missing required option -o OUT.zct");
    const std::string grid_path = a.str("grid"), out_path = a.str("o");
    BuildOptions opt;
    const std::string space = a.str("space", "auto"), method = a.str("method", "auto");
    if (space == "value")
        opt.space = Space::value;
    else if (space == "log")
        opt.space = Space::log;
    else if (space != "auto")
        throw UsageError("option --space: '" + space + "' is not auto, value or log");
    if (method != "auto") {
        Scheme s;
        if (!parse_scheme(method, &s))
            throw UsageError("option --method: '" + method +
                             "' is not auto, natural, parabolic, akima, pchip or damped");
        opt.scheme = s;
    }
    const std::string zoom_axis = a.str("zoom-axis", "motor");
    if (zoom_axis == "focal")
        opt.zoom_is_focal = true;
    else if (zoom_axis != "motor")
        throw UsageError("option --zoom-axis: '" + zoom_axis + "' is not motor or focal");
    opt.r0 = a.real("r0", 200);
    if (!(opt.r0 > 0))
        throw UsageError("option --r0: must be > 0 pixels");
    if (a.has("image-size")) {
        const std::string s = a.str("image-size");
        const auto size = cli::parse_size(s); // the same rule as every --image-size and OBS.csv's
        if (!size)
            throw UsageError("option --image-size: '" + s + "' is not WIDTHxHEIGHT in pixels");
        opt.image_width = size->first;
        opt.image_height = size->second;
    }
    // Every option is checked before anything is built or written (a bad --symbol or an
    // --emit-c folder that does not exist leaves every previous output alone).
    std::string c_path, h_path, symbol;
    if (a.has("emit-c")) {
        c_path = a.str("emit-c");
        h_path = header_path_for(c_path);
        symbol = a.str("symbol", default_symbol(c_path));
        if (!valid_symbol(symbol))
            throw UsageError("option --symbol: '" + symbol + "' is not a C identifier");
    } else if (a.has("symbol")) {
        throw UsageError("option --symbol needs --emit-c OUT.c");
    }
    // The temporaries are created now, in the targets' folders: a folder that does not exist or
    // cannot be written is refused before the build.
    io::StagedOutput zct(out_path);
    std::optional<io::StagedOutput> c_out, h_out;
    if (!c_path.empty()) {
        c_out.emplace(c_path);
        h_out.emplace(h_path);
    }
    const std::string text = read_text_file(grid_path);
    const GridCsv csv = parse_grid_csv(text, grid_path);
    // The image size: --image-size, else GRID.csv's (`zoomcal grid` records it); both given
    // and different is refused (OpenCV's cy and the table's image depend on it).
    if (csv.image_width > 0) {
        if (!a.has("image-size")) {
            opt.image_width = csv.image_width;
            opt.image_height = csv.image_height;
        } else if (opt.image_width != csv.image_width || opt.image_height != csv.image_height) {
            throw InputError(grid_path + ": image_size " + std::to_string(csv.image_width) + "x" +
                             std::to_string(csv.image_height) + " differs from --image-size " + a.str("image-size"));
        }
    }
    Grid grid = to_grid(csv);
    prepare_opencv_channels(grid, opt); // table/opencv_channels.h: OpenCV's terms in pixel units
    char crc[16];
    std::snprintf(crc, sizeof crc, "0x%08x", unsigned(zc_crc32(0, text.data(), text.size())));
    opt.input_description = grid_path + " (crc32 " + crc + ", " + std::to_string(csv.rows.size()) +
                            " rows)";
    opt.date = build_date();

    const BuiltTable t = build_table(grid, opt);
    zct.write(std::string_view(reinterpret_cast<const char *>(t.image.data()), t.image.size()));
    if (c_out) {
        EmittedC c;
        try {
            c = emit_c(t.image, symbol, h_path.substr(h_path.find_last_of('/') + 1), t.provenance);
        } catch (const std::invalid_argument &e) {
            throw UsageError(std::string("option --symbol: ") + e.what());
        }
        c_out->write(c.source);
        h_out->write(c.header);
    }
    // All written: now every output goes into place together.
    zct.commit();
    if (c_out) {
        c_out->commit();
        h_out->commit();
    }
    if (!a.flag("quiet"))
        std::printf("%s%s: %zu bytes\n", t.provenance.c_str(), out_path.c_str(), t.image.size());
    return 0;
}

std::string table_arg(const cli::Args &a)
{
    if (a.positional().size() != 1)
        throw UsageError("expected exactly one TABLE.zct argument");
    return a.positional()[0];
}

// K and D of OpenCV's model at a setting from the table's cv_* channels (zoom/zoom_grid.h),
// in OpenCV's pixel frame; the image size from the table. InputError naming the table and the
// missing channels (a table built from a GRID.csv without them), an unknown image size, or a
// lookup that fails; clamping as zc_table_eval (*clamped set).
exporting::CameraExport opencv_at(const zc_table &t, const std::string &path, double zoom, double focus,
                                  bool *clamped)
{
    double v[12];
    const int n = opencv_channels_at(t, path, zoom, focus, v, clamped);
    if (!(t.image_width > 0 && t.image_height > 0))
        throw InputError(path + ": the table has no image size: OpenCV's cy cannot be placed");
    exporting::CameraExport cam;
    cam.width = int(t.image_width);
    cam.height = int(t.image_height);
    cam.K << v[0], 0, v[2], 0, v[1], v[3], 0, 0, 1;
    cam.D = Eigen::VectorXd::Zero(n == 12 ? 8 : 5);
    for (int k = 0; k < int(cam.D.size()); k++)
        cam.D(k) = v[4 + k];
    cam.source = path + " at zoom " + num(zoom) + ", focus " + num(focus);
    exporting::validate(cam);
    return cam;
}

int cmd_lookup(int argc, char **argv)
{
    cli::Args a(argc, argv, {"zoom", "focus", "format", "camera-name"}, {"json"});
    if (a.help()) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    const std::string path = table_arg(a);
    const double zoom = a.real("zoom"), focus = a.real("focus");
    const std::string format = a.str("format", "");
    if (a.has("format") && format != "opencv" && format != "ros")
        throw UsageError("--format '" + format + "': expected opencv or ros");
    if (a.has("format") && a.flag("json"))
        throw UsageError("--json and --format exclude each other");
    if (a.has("camera-name") && format != "ros")
        throw UsageError("--camera-name is for --format ros");
    const TableImage image = TableImage::read(path);
    const zc_table &t = image.table();
    if (!format.empty()) {
        bool clamped = false;
        const exporting::CameraExport cam = opencv_at(t, path, zoom, focus, &clamped);
        if (clamped)
            std::fprintf(stderr,
                         "zoomcal table lookup: warning: zoom %s, focus %s is outside the table: clamped to the "
                         "edge\n",
                         num(zoom).c_str(), num(focus).c_str());
        const std::string text = format == "opencv" ? exporting::format_opencv(cam)
                                                    : exporting::format_ros(cam, a.str("camera-name", "camera"));
        std::fputs(text.c_str(), stdout);
        return 0;
    }
    std::vector<zc_real> v(t.n_channels);
    const int rc = zc_table_eval_all(&t, zc_real(zoom), zc_real(focus), v.data(), v.size());
    if (rc < 0)
        throw InputError(path + ": lookup at zoom " + num(zoom) + ", focus " + num(focus) +
                         " failed: " + zc_status_str(rc));
    const bool clamped = rc == ZC_WARN_CLAMPED;
    if (clamped)
        std::fprintf(stderr,
                     "zoomcal table lookup: warning: zoom %s, focus %s is outside the table "
                     "(zoom %s .. %s, focus %s .. %s): clamped to the edge\n",
                     num(zoom).c_str(), num(focus).c_str(), num(t.zoom[0]).c_str(),
                     num(t.zoom[t.n_zoom - 1]).c_str(), num(t.focus[0]).c_str(),
                     num(t.focus[t.n_focus - 1]).c_str());
    std::ostringstream js, sig, ie;
    if (a.flag("json"))
        js << "{\"zoom\": " << num(zoom) << ", \"focus\": " << num(focus)
           << ", \"clamped\": " << (clamped ? "true" : "false") << ", \"channels\": {";
    bool any_sigma = false;
    for (uint32_t c = 0; c < t.n_channels; c++) {
        const char *name;
        int has_sigma = 0;
        zc_table_channel_info(&t, int(c), &name, nullptr, &has_sigma);
        zc_real s = 0, e = 0;
        if (has_sigma && zc_table_sigma(&t, int(c), zc_real(zoom), zc_real(focus), &s) < 0)
            has_sigma = 0;
        const bool has_ie = zc_table_interp_error(&t, int(c), zc_real(zoom), zc_real(focus), &e) >= 0;
        if (a.flag("json")) {
            js << (c ? ", " : "") << "\"" << name << "\": " << num(double(v[c]));
            if (has_sigma)
                sig << (any_sigma ? ", " : "") << "\"" << name << "\": " << num(double(s));
            if (has_ie)
                ie << (ie.tellp() > 0 ? ", " : "") << "\"" << name << "\": " << num(double(e));
        } else {
            std::printf("%-15s %s", name, num(double(v[c])).c_str());
            if (has_sigma)
                std::printf("  (sigma %s)", num(double(s)).c_str());
            if (has_ie)
                std::printf("  (interpolation error ~%s)", num(double(e)).c_str());
            std::printf("\n");
        }
        any_sigma = any_sigma || has_sigma;
    }
    if (a.flag("json")) {
        // OpenCV's model at the setting in OpenCV's units (the channels hold its terms in pixel
        // units, table/opencv_channels.h), when the table has it.
        std::string cv;
        int probe;
        if (zc_table_channel(&t, "cv_fx", &probe) == ZC_OK && zc_table_channel(&t, "cv_k1_px", &probe) == ZC_OK) {
            double m[12];
            bool cl = false;
            const int n = opencv_channels_at(t, path, zoom, focus, m, &cl);
            cv = ", \"opencv\": {\"fx\": " + num(m[0]) + ", \"fy\": " + num(m[1]) + ", \"cx\": " + num(m[2]) +
                 ", \"cy\": " + num(m[3]) + ", \"D\": [";
            for (int k = 4; k < n; k++)
                cv += (k > 4 ? ", " : "") + num(m[k]);
            cv += "]}";
        }
        std::printf("%s}, \"sigma\": {%s}, \"interp_error\": {%s}%s}\n", js.str().c_str(), sig.str().c_str(),
                    ie.str().c_str(), cv.c_str());
    }
    return 0;
}

int cmd_info(int argc, char **argv)
{
    cli::Args a(argc, argv, {});
    if (a.help()) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    // A reader that stops early (`table info T.zct | head`, under pipefail) is not an error:
    // without SIGPIPE the remaining writes fail quietly and the command still exits 0.
    std::signal(SIGPIPE, SIG_IGN);
    const std::string path = table_arg(a);
    const TableImage image = TableImage::read(path);
    const zc_table &t = image.table();
    std::printf("%s: zoomcal table v%u, %zu bytes, crc32 0x%08x\n", path.c_str(),
                unsigned(t.n_interp ? 2 : 1),
                t.size, unsigned(zc_crc32(0, t.image, t.size - 8)));
    std::printf("grid: %u zoom x %u focus nodes; r0 %s px; image %s x %s px\n", t.n_zoom, t.n_focus,
                num(double(t.r0)).c_str(), num(double(t.image_width)).c_str(),
                num(double(t.image_height)).c_str());
    std::printf("zoom: ");
    for (uint32_t i = 0; i < t.n_zoom; i++)
        std::printf("%s%s", i ? " " : "", num(t.zoom[i]).c_str());
    std::printf("\nfocus: ");
    for (uint32_t j = 0; j < t.n_focus; j++)
        std::printf("%s%s", j ? " " : "", num(t.focus[j]).c_str());
    std::printf("\nchannels:\n");
    unsigned mask = 0;
    zc_table_lookup_fields(&t, &mask);
    for (uint32_t c = 0; c < t.n_channels; c++) {
        const char *name;
        zc_table_space space;
        int has_sigma;
        zc_table_channel_info(&t, int(c), &name, &space, &has_sigma);
        std::printf("  %-15s space %-5s%s\n", name, space == ZC_TABLE_SPACE_LOG ? "log" : "value",
                    has_sigma ? "  with sigma" : "");
    }
    std::printf("zc_table_lookup takes from channels:");
    const char *fields[] = {"x0", "y0", "fx", "fy", "a1", "a2", "a3", "p1", "p2", "p3"};
    for (int f = 0; f < ZC_TABLE_N_FIELDS; f++)
        if (mask & ZC_TABLE_FIELD_BIT(f))
            std::printf(" %s", fields[f]);
    std::printf("%s (others: defaults, see table.h)\n", mask ? "" : " nothing");
    const char *prov;
    zc_table_provenance(&t, &prov, nullptr);
    std::printf("provenance:\n%s", prov);
    return 0;
}

int cmd_check(int argc, char **argv)
{
    cli::Args a(argc, argv, {"grid"});
    if (a.help()) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    const std::string path = table_arg(a), grid_path = a.str("grid");
    const TableImage image = TableImage::read(path);
    const zc_table &t = image.table();
    const GridCsv csv = parse_grid_csv(read_text_file(grid_path), grid_path);
    size_t clamped = 0;
    std::printf("%s at %zu held-out settings of %s\n", path.c_str(), csv.rows.size(),
                grid_path.c_str());
    std::printf("%-15s %5s %14s %14s %12s %12s\n", "channel", "n", "median |err|", "max |err|",
                "median rel", "max rel");
    for (size_t k = 0; k < csv.channels.size(); k++) {
        int c = -1;
        // OpenCV's terms as GRID.csv has them (cv_k1 ..) against the table's, converted back
        // from its pixel units (table/opencv_channels.h).
        const int term = opencv_term_index(csv.channels[k]);
        int px = -1;
        const bool via_px = zc_table_channel(&t, csv.channels[k].c_str(), &c) != ZC_OK && term >= 0 &&
                            zc_table_channel(&t, (csv.channels[k] + "_px").c_str(), &px) == ZC_OK;
        if (c < 0 && !via_px)
            throw InputError(grid_path + ": column " + std::to_string(csv.value_column[k]) + " (" +
                             csv.channels[k] + "): " + path + " has no such channel");
        std::vector<double> abs_err, rel_err;
        for (const GridRow &row : csv.rows) {
            zc_real v;
            int rc;
            if (via_px) {
                double m[12];
                bool cl = false;
                const int n = opencv_channels_at(t, path, row.zoom, row.focus, m, &cl);
                if (term >= n)
                    throw InputError(grid_path + ": column " + csv.channels[k] + ": " + path +
                                     " has the 5-term OpenCV model only");
                v = zc_real(m[term]);
                rc = cl ? ZC_WARN_CLAMPED : ZC_OK;
            } else {
                rc = zc_table_eval(&t, c, zc_real(row.zoom), zc_real(row.focus), &v);
            }
            if (rc < 0)
                throw InputError(grid_path + ":" + std::to_string(row.line) + ": lookup failed: " +
                                 zc_status_str(rc));
            clamped += (rc == ZC_WARN_CLAMPED && k == 0);
            const double e = std::fabs(double(v) - row.values[k]);
            abs_err.push_back(e);
            if (row.values[k] != 0)
                rel_err.push_back(e / std::fabs(row.values[k]));
        }
        const ErrorStats ab = error_stats(abs_err), rel = error_stats(rel_err);
        std::printf("%-15s %5zu %14.6g %14.6g", csv.channels[k].c_str(), ab.n, ab.median, ab.max);
        // A relative error is defined only where the held-out value is not 0: "n/a" when it
        // is 0 everywhere, the count of settings it covers when only some are.
        if (rel.n == 0)
            std::printf(" %12s %12s", "n/a", "n/a");
        else
            std::printf(" %11.3f%% %11.3f%%", 100 * rel.median, 100 * rel.max);
        if (rel.n < ab.n)
            std::printf("  (relative: %zu of %zu settings; held-out value 0 at the others)",
                        rel.n, ab.n);
        std::printf("\n");
    }
    if (clamped)
        std::printf("warning: %zu setting(s) outside the table were clamped to its edge\n", clamped);
    return 0;
}

} // namespace

int run_table_command(int argc, char **argv)
{
    if (argc < 2) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    const std::string action = argv[1];
    if (action == "--help" || action == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (action == "build")
        return cmd_build(argc - 1, argv + 1);
    if (action == "lookup")
        return cmd_lookup(argc - 1, argv + 1);
    if (action == "info")
        return cmd_info(argc - 1, argv + 1);
    if (action == "check")
        return cmd_check(argc - 1, argv + 1);
    if (action == "export")
        return run_table_export(argc - 1, argv + 1);
    if (action == "import-lensfun")
        return run_import_lensfun(argc - 1, argv + 1);
    throw UsageError("unknown action '" + action +
                     "' (build, lookup, info, check, export or import-lensfun)");
}

ZC_REGISTER_COMMAND(table, "table", "build, look up, describe and check zoom/focus tables",
                    run_table_command);

} // namespace zc::table
