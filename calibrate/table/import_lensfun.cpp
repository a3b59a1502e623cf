#include "table/import_lensfun.h"
#include "linalg/dense.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>

#include <Eigen/Dense>
#include <lensfun/lensfun.h>

#include "cli/args.h"
#include "cli/command.h"
#include "io/output_file.h"

namespace zc::table {
namespace {

std::string lower(std::string s)
{
    for (char &c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string str(const lfMLstr s)
{
    const char *p = lf_mlstr_get(s);
    return p ? p : "";
}

struct Database {
    lfDatabase db;
    bool loaded = false;
    Database() { loaded = db.Load() == LF_NO_ERROR && db.GetLenses() && db.GetLenses()[0]; }
};

const Database &database()
{
    static const Database d;
    return d;
}

// Fits one focal length (see import_lensfun.h).
LensfunRow fit(const lfLens *lens, double focal, double crop, int width, int height, double r0)
{
    lfModifier mod(lens, float(crop), width, height);
    const int done = mod.Initialize(lens, LF_PF_F32, float(focal), lens->MinAperture > 0 ? lens->MinAperture : 8,
                                    1000, 1, lens->Type, LF_MODIFY_DISTORTION, false);
    LensfunRow row;
    row.focal_mm = focal;
    if (!(done & LF_MODIFY_DISTORTION))
        throw InputError("lensfun gives no distortion correction at " + std::to_string(focal) + " mm");
    const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
    std::vector<double> ri, ro;
    // 16 directions, 48 radii each up to the image border in that direction.
    for (int d = 0; d < 16; d++) {
        const double th = (d + 0.5) * M_PI / 8, c = std::cos(th), s = std::sin(th);
        const double rmax = std::min(std::fabs(cx / c), std::fabs(cy / s));
        for (int k = 1; k <= 48; k++) {
            const double r = rmax * k / 48.0;
            alignas(16) float res[2];
            const float xu = float(cx + r * c), yu = float(cy + r * s);
            if (!mod.ApplyGeometryDistortion(xu, yu, 1, 1, res))
                throw InputError("lensfun's modifier did not map a pixel at " +
                                 std::to_string(focal) + " mm");
            ri.push_back(std::hypot(double(xu) - cx, double(yu) - cy));
            ro.push_back(std::hypot(double(res[0]) - cx, double(res[1]) - cy));
        }
    }
    // s r_i + r_o sum a_k (q^k - 1) = r_o, unknowns (s, a1, a2, a3).
    Eigen::MatrixXd A(ri.size(), 4);
    Eigen::VectorXd b(ri.size());
    for (size_t n = 0; n < ri.size(); n++) {
        const double q = ro[n] * ro[n] / (r0 * r0);
        A(long(n), 0) = ri[n];
        A(long(n), 1) = ro[n] * (q - 1);
        A(long(n), 2) = ro[n] * (q * q - 1);
        A(long(n), 3) = ro[n] * (q * q * q - 1);
        b(long(n)) = ro[n];
    }
    const Eigen::VectorXd x = linalg::least_squares(A, b);
    const Eigen::VectorXd r = A * x - b;
    row.scale = x(0);
    row.a1 = x(1);
    row.a2 = x(2);
    row.a3 = x(3);
    row.rms_px = std::sqrt(r.squaredNorm() / double(r.size()));
    row.max_px = r.cwiseAbs().maxCoeff();
    return row;
}

} // namespace

bool lensfun_database_available() { return database().loaded; }

LensfunImport import_lensfun(const std::string &maker, const std::string &model, int width,
                             int height, double crop, double r0, double max_residual_px)
{
    const Database &d = database();
    if (!d.loaded)
        throw InputError("lensfun's database did not load (install liblensfun-data-v1)");
    const lfLens *const *lenses = d.db.GetLenses();
    const lfLens *lens = nullptr;
    std::set<std::string> makers, models_of_maker;
    for (size_t i = 0; lenses[i]; i++) {
        const std::string mk = str(lenses[i]->Maker), md = str(lenses[i]->Model);
        makers.insert(mk);
        if (lower(mk) != lower(maker))
            continue;
        models_of_maker.insert(md);
        if (lower(md) == lower(model) && !lens)
            lens = lenses[i];
    }
    if (models_of_maker.empty()) {
        std::string similar;
        for (const std::string &m : makers)
            if (!maker.empty() && lower(m).substr(0, 1) == lower(maker).substr(0, 1))
                similar += (similar.empty() ? "" : ", ") + m;
        throw InputError("lensfun: no lens of maker '" + maker + "'" +
                         (similar.empty() ? "" : " (makers starting alike: " + similar + ")"));
    }
    if (!lens) {
        std::string near;
        const lfLens **found = d.db.FindLenses(nullptr, maker.c_str(), model.c_str());
        for (size_t i = 0; found && found[i] && i < 5; i++)
            near += std::string(i ? "; " : "") + "'" + str(found[i]->Model) + "'";
        lf_free(found);
        throw InputError("lensfun: maker '" + maker + "' has no lens model '" + model + "'" +
                         (near.empty() ? "" : " (closest: " + near + ")"));
    }
    std::set<double> focals;
    for (size_t j = 0; lens->CalibDistortion && lens->CalibDistortion[j]; j++)
        if (lens->CalibDistortion[j]->Model != LF_DIST_MODEL_NONE)
            focals.insert(double(lens->CalibDistortion[j]->Focal));
    LensfunImport out;
    out.maker = str(lens->Maker);
    out.model = str(lens->Model);
    if (focals.empty())
        throw InputError("lensfun: '" + out.maker + " " + out.model +
                         "' has no distortion calibration");
    out.crop = crop > 0 ? crop : double(lens->CropFactor);
    out.width = width;
    out.height = height;
    out.r0 = r0 > 0 ? r0 : 0.5 * std::min(width, height);
    for (double f : focals) {
        LensfunRow row = fit(lens, f, out.crop, width, height, out.r0);
        if (!std::isfinite(row.max_px) || !std::isfinite(row.a1) || !std::isfinite(row.a2) ||
            !std::isfinite(row.a3) || !(row.scale > 0))
            throw InputError("lensfun: '" + out.maker + " " + out.model + "' at " +
                             std::to_string(f) + " mm: the fit failed (not finite)");
        if (row.max_px > max_residual_px) {
            char b[200];
            std::snprintf(b, sizeof b,
                          "' at %g mm: zoomcal's model (a1..a3) does not fit lensfun's "
                          "distortion: largest residual %.3g px > %.3g px (--max-residual)",
                          f, row.max_px, max_residual_px);
            throw InputError("lensfun: '" + out.maker + " " + out.model + b);
        }
        out.rows.push_back(row);
    }
    std::ostringstream o;
    o.precision(12);
    // The image size first, as `zoomcal grid` writes it: `table build` takes it from here.
    o << "# image_size: " << width << "x" << height << "\n"
      << "# zoomcal table import-lensfun: " << out.maker << " / " << out.model << "\n"
      << "# image " << width << " x " << height << " px, crop factor " << out.crop << ", r0 "
      << out.r0 << " px; zoom = focal length (mm), one focus node\n"
      << "# build: zoomcal table build --grid THIS.csv --zoom-axis focal --r0 " << out.r0
      << " -o TABLE.zct\n"
      << "# fit residual (px) and ideal-image scale s (fx = s * lensfun's) per focal length:\n";
    for (const LensfunRow &r : out.rows)
        o << "#   " << r.focal_mm << " mm: rms " << r.rms_px << ", max " << r.max_px << ", s "
          << r.scale << "\n";
    o << "zoom,focus,a1,a2,a3\n";
    for (const LensfunRow &r : out.rows)
        o << r.focal_mm << ",0," << r.a1 << "," << r.a2 << "," << r.a3 << "\n";
    out.grid_csv = o.str();
    return out;
}

int run_import_lensfun(int argc, char **argv)
{
    cli::Args a(argc, argv, {"maker", "model", "image-size", "crop-factor", "r0", "max-residual", "o"});
    if (a.help()) {
        std::fputs("usage: zoomcal table import-lensfun --maker M --model L --image-size WxH\n"
                   "         [--crop-factor C] [--r0 PX] [--max-residual PX] -o GRID.csv\n"
                   "A lens of lensfun's database as a GRID.csv of zoomcal's model: a1..a3 at r0\n"
                   "(default half the smaller image side), observed -> ideal, fitted to lensfun's\n"
                   "own distortion map at every calibrated focal length (the zoom axis, mm).\n"
                   "The fit's residual is printed; above --max-residual (default 10 px) the\n"
                   "import is refused. Build the table with --zoom-axis focal and the r0 shown.\n",
                   stdout);
        return 0;
    }
    a.no_positional();
    for (const char *req : {"maker", "model", "image-size", "o"})
        if (!a.has(req))
            throw UsageError(std::string("missing required option --") + req);
    const std::string s = a.str("image-size");
    const size_t x = s.find('x');
    const auto w = cli::parse_integer(s.substr(0, x)),
               h = x == std::string::npos ? std::nullopt : cli::parse_integer(s.substr(x + 1));
    if (!w || !h || *w <= 0 || *h <= 0 || *w > 1000000 || *h > 1000000)
        throw UsageError("option --image-size: '" + s + "' is not WIDTHxHEIGHT in pixels");
    const double crop = a.real("crop-factor", 0), r0 = a.real("r0", 0),
                 max_res = a.real("max-residual", 10);
    if (a.has("crop-factor") && !(crop > 0))
        throw UsageError("option --crop-factor: must be > 0");
    if (a.has("r0") && !(r0 > 0))
        throw UsageError("option --r0: must be > 0 pixels");
    if (!(max_res > 0))
        throw UsageError("option --max-residual: must be > 0 pixels");
    io::StagedOutput out(a.str("o")); // the target's folder checked before the work
    const LensfunImport im =
        import_lensfun(a.str("maker"), a.str("model"), int(*w), int(*h), crop, r0, max_res);
    out.write(im.grid_csv);
    out.commit();
    double worst = 0;
    for (const LensfunRow &r : im.rows)
        worst = std::max(worst, r.max_px);
    std::printf("%s / %s: %zu focal lengths (%g .. %g mm), crop factor %g, r0 %g px; fit "
                "residual max %.3g px\nwrote %s\n",
                im.maker.c_str(), im.model.c_str(), im.rows.size(), im.rows.front().focal_mm,
                im.rows.back().focal_mm, im.crop, im.r0, worst, a.str("o").c_str());
    return 0;
}

} // namespace zc::table
