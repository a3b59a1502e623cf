// `zoomcal table export --format ulens|lensfun` (export_table.h; formats in docs/ulens.md).
#include "table/export_table.h"
#include "linalg/dense.h"
#include "table/opencv_channels.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <Eigen/Dense>
#include <lensfun/lensfun.h>

#include "cli/args.h"
#include "cli/command.h"
#include "io/output_file.h"
#include "table/table_image.h"

namespace zc::table {
namespace {

constexpr int kGridU = 25, kGridV = 19; // sample grid over the image, corners included

std::string num(double v)
{
    char b[40];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

// The sample points (OpenCV frame): kGridU x kGridV over [0, W-1] x [0, H-1].
std::vector<Eigen::Vector2d> image_grid(int width, int height)
{
    std::vector<Eigen::Vector2d> g;
    for (int j = 0; j < kGridV; j++)
        for (int i = 0; i < kGridU; i++)
            g.emplace_back((width - 1) * double(i) / (kGridU - 1), (height - 1) * double(j) / (kGridV - 1));
    return g;
}

std::string setting(double zoom, double focus)
{
    return "zoom " + num(zoom) + ", focus " + num(focus);
}

// Observed -> ideal of zoomcal's model, both in the OpenCV frame.
bool undistort_cv(const zc_intrinsics &in, int height, const Eigen::Vector2d &obs, Eigen::Vector2d *ideal)
{
    zc_real xu, yu;
    if (zc_undistort_point(&in, zc_real(obs.x()), zc_real((height - 1) - obs.y()), &xu, &yu) != ZC_OK)
        return false;
    *ideal = Eigen::Vector2d(double(xu), (height - 1) - double(yu));
    return std::isfinite(ideal->x()) && std::isfinite(ideal->y());
}

// Ideal -> observed of zoomcal's model (Newton, lib), both in the OpenCV frame.
bool distort_cv(const zc_intrinsics &in, int height, const Eigen::Vector2d &ideal, Eigen::Vector2d *obs)
{
    zc_real x, y;
    if (zc_distort_point(&in, zc_real(ideal.x()), zc_real((height - 1) - ideal.y()), &x, &y) < 0)
        return false;
    *obs = Eigen::Vector2d(double(x), (height - 1) - double(y));
    return std::isfinite(obs->x()) && std::isfinite(obs->y());
}

// ---- lensfun

const char *model_name(lfDistortionModel m)
{
    return m == LF_DIST_MODEL_POLY3 ? "poly3" : m == LF_DIST_MODEL_POLY5 ? "poly5" : "ptlens";
}
int n_terms(lfDistortionModel m) { return m == LF_DIST_MODEL_POLY3 ? 1 : m == LF_DIST_MODEL_POLY5 ? 2 : 3; }

double aspect_of(int width, int height)
{
    return double(std::max(width, height)) / double(std::min(width, height));
}

// lensfun's ideal -> observed map of one calibration, through its own lfModifier.
class LensfunMap {
  public:
    LensfunMap(const lfLens *lens, double crop, double focal, int width, int height)
        : mod_(lens, float(crop), width, height)
    {
        const int done = mod_.Initialize(lens, LF_PF_F32, float(focal), 8, 1000, 1, LF_RECTILINEAR,
                                         LF_MODIFY_DISTORTION, false);
        active_ = (done & LF_MODIFY_DISTORTION) != 0;
    }
    bool active() const { return active_; }
    Eigen::Vector2d operator()(const Eigen::Vector2d &q) const
    {
        alignas(16) float res[2] = {0, 0};
        if (!mod_.ApplyGeometryDistortion(float(q.x()), float(q.y()), 1, 1, res))
            return q;
        return Eigen::Vector2d(double(res[0]), double(res[1]));
    }

  private:
    lfModifier mod_;
    bool active_ = false;
};

// A lens of one calibration built in memory (the basis functions are measured on it).
struct ProbeLens {
    lfLens lens;
    ProbeLens(double crop, double aspect, lfDistortionModel model, double focal, const double terms[3],
              const Eigen::Vector2d &centre)
    {
        lens.CenterX = float(centre.x());
        lens.CenterY = float(centre.y());
        lens.SetMaker("zoomcal");
        lens.SetModel("probe");
        lens.AddMount("Generic");
        lens.CropFactor = float(crop);
        lens.AspectRatio = float(aspect);
        lens.Type = LF_RECTILINEAR;
        lens.MinFocal = lens.MaxFocal = float(focal);
        lfLensCalibDistortion dc{};
        dc.Model = model;
        dc.Focal = float(focal);
        for (int k = 0; k < 3; k++)
            dc.Terms[k] = float(terms[k]);
        lens.AddCalibDistortion(&dc);
    }
};

struct TermFit {
    double terms[3] = {0, 0, 0};
    double rms = 0, max = 0;
    bool ok = false;
};

// Least squares of lensfun's terms (linear: the map is q + sum_k term_k B_k(q), the B_k measured
// with lfModifier) and of the similarity between lensfun's ideal image q and zoomcal's
// (p_ideal = c + (q - c - t) / m, Gauss-Newton), residuals in observed pixels.
TermFit fit_terms(lfDistortionModel model, const zc_intrinsics &in, double crop, double focal,
                  int width, int height, const Eigen::Vector2d &centre)
{
    const std::vector<Eigen::Vector2d> q = image_grid(width, height);
    const size_t n = q.size();
    const int nt = n_terms(model);
    const double eps = 0.1; // the map is exactly linear in the terms; a large probe limits float rounding
    std::vector<std::vector<Eigen::Vector2d>> basis(static_cast<size_t>(nt), std::vector<Eigen::Vector2d>(n));
    for (int k = 0; k < nt; k++) {
        double t[3] = {0, 0, 0};
        t[k] = eps;
        ProbeLens probe(crop, aspect_of(width, height), model, focal, t, centre);
        LensfunMap map(&probe.lens, crop, focal, width, height);
        if (!map.active())
            throw InputError("liblensfun refused a " + std::string(model_name(model)) + " calibration at " +
                             num(focal) + " mm");
        for (size_t p = 0; p < n; p++)
            basis[size_t(k)][p] = (map(q[p]) - q[p]) / eps;
    }
    const Eigen::Vector2d c(0.5 * (width - 1), 0.5 * (height - 1));
    // theta = [terms, m, tx, ty]
    Eigen::VectorXd th = Eigen::VectorXd::Zero(nt + 3);
    th(nt) = 1;
    auto observed = [&](const Eigen::VectorXd &p, size_t i, Eigen::Vector2d *o) {
        const Eigen::Vector2d ideal = c + (q[i] - c - Eigen::Vector2d(p(nt + 1), p(nt + 2))) / p(nt);
        return distort_cv(in, height, ideal, o);
    };
    TermFit fit;
    Eigen::VectorXd r(2 * n);
    for (int it = 0; it < 30; it++) {
        Eigen::MatrixXd J(2 * n, nt + 3);
        for (size_t i = 0; i < n; i++) {
            Eigen::Vector2d o;
            if (!observed(th, i, &o))
                return fit;
            Eigen::Vector2d l = q[i];
            for (int k = 0; k < nt; k++) {
                l += th(k) * basis[size_t(k)][i];
                J(long(2 * i), k) = basis[size_t(k)][i].x();
                J(long(2 * i + 1), k) = basis[size_t(k)][i].y();
            }
            r.segment<2>(long(2 * i)) = l - o;
            for (int s = 0; s < 3; s++) {
                const double h = s == 0 ? 1e-6 : 1e-4;
                Eigen::VectorXd a = th, b = th;
                a(nt + s) += h;
                b(nt + s) -= h;
                Eigen::Vector2d oa, ob;
                if (!observed(a, i, &oa) || !observed(b, i, &ob))
                    return fit;
                J.block<2, 1>(long(2 * i), nt + s) = -(oa - ob) / (2 * h);
            }
        }
        const Eigen::VectorXd d = linalg::least_squares(J, -r);
        th += d;
        if (!th.allFinite())
            return fit;
        if (d.cwiseAbs().maxCoeff() < 1e-12)
            break;
    }
    for (int k = 0; k < nt; k++)
        fit.terms[k] = th(k);
    fit.ok = true;
    return fit;
}

// The pixel (OpenCV frame) lensfun's distortion is centred on for the lens centre shift
// `centre` (<center x y>): the point a radial displacement field (a poly3 probe through
// lfModifier) points away from, by least squares: d x (q - c) = 0.
Eigen::Vector2d lensfun_pixel_centre(double crop, double focal, int width, int height, const Eigen::Vector2d &centre)
{
    const double t[3] = {0.1, 0, 0};
    ProbeLens probe(crop, aspect_of(width, height), LF_DIST_MODEL_POLY3, focal, t, centre);
    LensfunMap map(&probe.lens, crop, focal, width, height);
    if (!map.active())
        throw InputError("liblensfun refused a probe calibration at " + num(focal) + " mm");
    const std::vector<Eigen::Vector2d> q = image_grid(width, height);
    Eigen::MatrixXd A(q.size(), 2);
    Eigen::VectorXd b(q.size());
    for (size_t i = 0; i < q.size(); i++) {
        const Eigen::Vector2d d = map(q[i]) - q[i];
        A.row(long(i)) << -d.y(), d.x();
        b(long(i)) = d.x() * q[i].y() - d.y() * q[i].x();
    }
    return linalg::least_squares(A, b);
}

// The lens centre shift (lensfun's relative units) that centres its distortion on `pixel`:
// lensfun's centre is affine in the shift; its matrix measured by probing, one Newton step more.
Eigen::Vector2d lensfun_centre_for(double crop, double focal, int width, int height, const Eigen::Vector2d &pixel)
{
    Eigen::Vector2d rel(0, 0);
    const double h = 0.01;
    for (int it = 0; it < 3; it++) {
        const Eigen::Vector2d c0 = lensfun_pixel_centre(crop, focal, width, height, rel);
        if ((c0 - pixel).norm() < 1e-4)
            break;
        Eigen::Matrix2d M;
        M.col(0) = (lensfun_pixel_centre(crop, focal, width, height, rel + Eigen::Vector2d(h, 0)) - c0) / h;
        M.col(1) = (lensfun_pixel_centre(crop, focal, width, height, rel + Eigen::Vector2d(0, h)) - c0) / h;
        rel += M.inverse() * (pixel - c0); // 2 x 2: the closed-form inverse
    }
    return rel;
}

std::string lensfun_xml(const LensfunOptions &o, double crop, int width, int height,
                        const std::vector<LensfunNode> &nodes, const std::string &comment,
                        const Eigen::Vector2d &centre)
{
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" << comment
      << "<lensdatabase version=\"1\">\n"
      << "    <lens>\n"
      << "        <maker>" << o.maker << "</maker>\n"
      << "        <model>" << o.model << "</model>\n"
      << "        <mount>" << o.mount << "</mount>\n"
      << "        <cropfactor>" << num(crop) << "</cropfactor>\n"
      << "        <aspect-ratio>" << std::max(width, height) << ":" << std::min(width, height)
      << "</aspect-ratio>\n";
    if (centre.x() != 0 || centre.y() != 0)
        x << "        <center x=\"" << num(centre.x()) << "\" y=\"" << num(centre.y()) << "\"/>\n";
    x << "        <calibration>\n";
    for (const LensfunNode &nd : nodes) {
        x << "            <distortion model=\"" << nd.model << "\" focal=\"" << num(nd.focal_mm) << "\"";
        if (nd.model == "poly3")
            x << " k1=\"" << num(nd.terms[0]) << "\"";
        else if (nd.model == "poly5")
            x << " k1=\"" << num(nd.terms[0]) << "\" k2=\"" << num(nd.terms[1]) << "\"";
        else
            x << " a=\"" << num(nd.terms[0]) << "\" b=\"" << num(nd.terms[1]) << "\" c=\""
              << num(nd.terms[2]) << "\"";
        x << "/>\n";
    }
    x << "        </calibration>\n    </lens>\n</lensdatabase>\n";
    return x.str();
}

// XML text: only what needs escaping in element content.
void check_xml_text(const std::string &what, const std::string &s)
{
    for (char ch : s)
        if (ch == '<' || ch == '>' || ch == '&' || ch == '"' || (unsigned char)ch < 0x20)
            throw UsageError("option --" + what + ": '" + s + "' has a character XML text cannot hold as is");
    if (s.empty())
        throw UsageError("option --" + what + ": empty");
}

void check_image(const zc_table &t, const std::string &what)
{
    if (!(t.image_width > 0 && t.image_height > 0))
        throw InputError(what + ": the table has no image size (build it with --image-size WxH)");
    if (double(t.image_width) != std::floor(double(t.image_width)) ||
        double(t.image_height) != std::floor(double(t.image_height)))
        throw InputError(what + ": the table's image size is not whole pixels");
}

zc_intrinsics lookup(const zc_table &t, double zoom, double focus)
{
    zc_intrinsics in;
    const int rc = zc_table_lookup(&t, zc_real(zoom), zc_real(focus), &in);
    if (rc < 0)
        throw InputError("lookup at " + setting(zoom, focus) + " failed: " + zc_status_str(rc));
    return in;
}

std::string json_string(const std::string &s)
{
    std::string o = "\"";
    for (char ch : s) {
        if (ch == '"' || ch == '\\') {
            o += '\\';
            o += ch;
        } else if ((unsigned char)ch < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", unsigned((unsigned char)ch));
            o += b;
        } else {
            o += ch;
        }
    }
    return o + "\"";
}

} // namespace

OpencvModel opencv_from_zoomcal(const zc_intrinsics &in, int width, int height)
{
    const double fx = double(in.fx), fy = double(in.fy), cx = double(in.x0),
                 cy = (height - 1) - double(in.y0);
    const std::vector<Eigen::Vector2d> g = image_grid(width, height);
    Eigen::MatrixXd A(2 * g.size(), 6);
    Eigen::VectorXd b(2 * g.size());
    for (size_t i = 0; i < g.size(); i++) {
        Eigen::Vector2d ideal;
        if (!undistort_cv(in, height, g[i], &ideal))
            throw InputError("zoomcal's model has no ideal point for pixel (" + num(g[i].x()) + ", " +
                             num(g[i].y()) + ")");
        const double tx = (ideal.x() - cx) / fx, ty = (ideal.y() - cy) / fy;
        const double r2 = tx * tx + ty * ty;
        const long rx = long(2 * i), ry = rx + 1;
        // Rows scaled by fx, fy: residuals in pixels.
        A.row(rx) << tx, tx * r2, tx * r2 * r2, tx * r2 * r2 * r2, 2 * tx * ty, r2 + 2 * tx * tx;
        A.row(ry) << ty, ty * r2, ty * r2 * r2, ty * r2 * r2 * r2, r2 + 2 * ty * ty, 2 * tx * ty;
        A.row(rx) *= fx;
        A.row(ry) *= fy;
        b(rx) = g[i].x() - cx;
        b(ry) = g[i].y() - cy;
    }
    const Eigen::VectorXd beta = linalg::least_squares(A, b);
    const Eigen::VectorXd res = linalg::times(A, beta) - b;
    OpencvModel m;
    const double s = beta(0);
    if (!beta.allFinite() || !(s > 0))
        throw InputError("OpenCV's model could not be fitted to zoomcal's (not finite)");
    m.fx = s * fx;
    m.fy = s * fy;
    m.cx = cx;
    m.cy = cy;
    m.k1 = beta(1) / s;
    m.k2 = beta(2) / s;
    m.k3 = beta(3) / s;
    m.p1 = beta(4) / s;
    m.p2 = beta(5) / s;
    double ss = 0;
    for (size_t i = 0; i < g.size(); i++) {
        const double d = std::hypot(res(long(2 * i)), res(long(2 * i + 1)));
        ss += d * d;
        m.max_px = std::max(m.max_px, d);
    }
    m.rms_px = std::sqrt(ss / double(g.size()));
    return m;
}

SensorSize sensor_size(bool has_width, double width_mm, bool has_pitch, double pitch_um, int width,
                       int height)
{
    if (has_width == has_pitch)
        throw UsageError(has_width ? "give --sensor-width MM or --pixel-pitch UM, not both"
                                   : "the sensor size is needed: give --sensor-width MM (the image's width on "
                                     "the sensor) or --pixel-pitch UM (square pixels)");
    SensorSize s;
    if (has_width) {
        if (!(width_mm > 0) || !std::isfinite(width_mm))
            throw UsageError("option --sensor-width: must be > 0 mm");
        s.width_mm = width_mm;
    } else {
        if (!(pitch_um > 0) || !std::isfinite(pitch_um))
            throw UsageError("option --pixel-pitch: must be > 0 micrometres");
        s.width_mm = width * pitch_um / 1000;
    }
    s.height_mm = s.width_mm * height / width;
    return s;
}

UlensExport export_ulens(const zc_table &t, const UlensOptions &o)
{
    check_image(t, "ulens");
    const int W = int(t.image_width), H = int(t.image_height);
    // OpenCV's 5-term model from the table's cv_* channels (table/opencv_channels.h) when it has
    // them; the rational model (cv_k4..cv_k6) is not Unreal's Spherical one: fitted from
    // zoomcal's then, as for a table without them.
    int probe;
    bool have_cv = zc_table_channel(&t, "cv_fx", &probe) == ZC_OK && zc_table_channel(&t, "cv_k4_px", &probe) != ZC_OK &&
                   zc_table_channel(&t, "cv_k4", &probe) != ZC_OK;
    UlensExport out;
    out.from_channels = have_cv;
    std::ostringstream fl, ic, dt;
    const double *zoom, *focus;
    size_t nz, nf;
    zc_table_axes(&t, &zoom, &nz, &focus, &nf);
    for (size_t j = 0; j < nf; j++) {
        for (size_t i = 0; i < nz; i++) {
            OpencvModel m;
            if (have_cv) {
                double v[12];
                bool clamped = false;
                opencv_channels_at(t, "the table", zoom[i], focus[j], v, &clamped);
                m.fx = v[0], m.fy = v[1], m.cx = v[2], m.cy = v[3];
                m.k1 = v[4], m.k2 = v[5], m.p1 = v[6], m.p2 = v[7], m.k3 = v[8];
                m.from_channels = true;
            } else {
                m = opencv_from_zoomcal(lookup(t, zoom[i], focus[j]), W, H);
                if (m.max_px > o.max_residual_px) {
                    char b[160];
                    std::snprintf(b, sizeof b,
                                  ": OpenCV's model follows zoomcal's to %.3g px at most, rms %.3g px "
                                  "(> --max-residual %.3g px)",
                                  m.max_px, m.rms_px, o.max_residual_px);
                    throw InputError("ulens: at " + setting(zoom[i], focus[j]) + b);
                }
                out.worst_rms_px = std::max(out.worst_rms_px, m.rms_px);
                out.worst_max_px = std::max(out.worst_max_px, m.max_px);
            }
            const std::string sep = out.nodes ? "; " : "";
            const std::string key = num(focus[j]) + ", " + num(zoom[i]) + ", ";
            fl << sep << key << num(m.fx / W) << ", " << num(m.fy / H);
            ic << sep << key << num(m.cx / W) << ", " << num(m.cy / H);
            dt << sep << key << num(m.k1) << ", " << num(m.k2) << ", " << num(m.k3) << ", " << num(m.p1)
               << ", " << num(m.p2);
            out.nodes++;
        }
    }
    const std::string method =
        have_cv ? "OpenCV model re-adjusted to each setting's observations (the table's cv_* channels)"
                : "OpenCV model fitted to zoomcal's over the image at each node";
    std::ostringstream js;
    js << "{\n"
       << "    \"metadata\": {\n"
       << "        \"type\": \"LensFile\",\n"
       << "        \"version\": \"0.0.0\",\n"
       << "        \"lensInfo\": {\n"
       << "            \"serialNumber\": " << json_string(o.serial) << ",\n"
       << "            \"modelName\": " << json_string(o.name) << ",\n"
       << "            \"distortionModel\": \"Spherical\"\n"
       << "        },\n"
       << "        \"name\": " << json_string(o.name) << ",\n"
       << "        \"nodalOffsetCoordinateSystem\": \"OpenCV\",\n"
       << "        \"fxFyUnits\": \"Normalized\",\n"
       << "        \"cxCyUnits\": \"Normalized\",\n"
       << "        \"userMetadata\": [\n"
       << "            {\"name\": \"generator\", \"value\": \"zoomcal table export\"},\n"
       << "            {\"name\": \"distortion\", \"value\": " << json_string(method) << "},\n"
       << "            {\"name\": \"fitResidualMaxPx\", \"value\": \""
       << (have_cv ? std::string("n/a") : num(out.worst_max_px)) << "\"},\n"
       << "            {\"name\": \"encoderUnits\", \"value\": \"zoomcal table motor settings\"}\n"
       << "        ]\n"
       << "    },\n"
       << "    \"sensorDimensions\": {\"width\": " << num(o.sensor.width_mm) << ", \"height\": "
       << num(o.sensor.height_mm) << ", \"units\": \"Millimeters\"},\n"
       << "    \"imageDimensions\": {\"width\": " << W << ", \"height\": " << H << "},\n"
       << "    \"cameraParameterTables\": [\n"
       << "        {\"parameterName\": \"FocalLengthTable\", \"header\": \"FocusEncoder, ZoomEncoder, Fx, Fy\", "
          "\"data\": \""
       << fl.str() << "\"},\n"
       << "        {\"parameterName\": \"ImageCenterTable\", \"header\": \"FocusEncoder, ZoomEncoder, Cx, Cy\", "
          "\"data\": \""
       << ic.str() << "\"},\n"
       << "        {\"parameterName\": \"DistortionTable\", \"header\": \"FocusEncoder, ZoomEncoder, K1, K2, K3, "
          "P1, P2\", \"data\": \""
       << dt.str() << "\"}\n"
       << "    ],\n"
       << "    \"encoderTables\": [\n"
       << "        {\"parameterName\": \"Focus\", \"header\": \"FocusEncoder, FocusCM\", \"data\": \"\"},\n"
       << "        {\"parameterName\": \"Iris\", \"header\": \"IrisEncoder, IrisFstop\", \"data\": \"\"}\n"
       << "    ]\n"
       << "}\n";
    out.json = js.str();
    return out;
}

void lensfun_residual(const std::string &xml, const std::string &maker, const std::string &model, double crop,
                      double focal_mm, const zc_intrinsics &in, int width, int height, double *rms_px,
                      double *max_px, double *scale)
{
    lfDatabase db;
    if (db.Load("zoomcal table export", xml.data(), xml.size()) != LF_NO_ERROR)
        throw InputError("liblensfun does not load the exported XML");
    const lfLens *const *lenses = db.GetLenses();
    const lfLens *lens = nullptr;
    for (size_t i = 0; lenses && lenses[i]; i++) {
        const char *mk = lf_mlstr_get(lenses[i]->Maker), *md = lf_mlstr_get(lenses[i]->Model);
        if (mk && md && maker == mk && model == md)
            lens = lenses[i];
    }
    if (!lens)
        throw InputError("liblensfun loaded the XML but has no lens '" + maker + "' / '" + model + "'");
    LensfunMap map(lens, crop, focal_mm, width, height);
    if (!map.active())
        throw InputError("liblensfun gives no distortion correction at " + num(focal_mm) + " mm");
    const std::vector<Eigen::Vector2d> q = image_grid(width, height);
    // q = m p + t, p zoomcal's ideal point of lensfun's observed one.
    Eigen::MatrixXd A(2 * q.size(), 3);
    Eigen::VectorXd b(2 * q.size());
    for (size_t i = 0; i < q.size(); i++) {
        Eigen::Vector2d p;
        if (!undistort_cv(in, height, map(q[i]), &p))
            throw InputError("zoomcal's model has no ideal point for lensfun's pixel at " + num(focal_mm) + " mm");
        A.row(long(2 * i)) << p.x(), 1, 0;
        A.row(long(2 * i + 1)) << p.y(), 0, 1;
        b(long(2 * i)) = q[i].x();
        b(long(2 * i + 1)) = q[i].y();
    }
    const Eigen::VectorXd x = linalg::least_squares(A, b);
    const Eigen::VectorXd r = linalg::times(A, x) - b;
    double ss = 0, mx = 0;
    for (size_t i = 0; i < q.size(); i++) {
        const double d = std::hypot(r(long(2 * i)), r(long(2 * i + 1)));
        ss += d * d;
        mx = std::max(mx, d);
    }
    *rms_px = std::sqrt(ss / double(q.size()));
    *max_px = mx;
    *scale = x(0);
    if (!std::isfinite(*rms_px) || !std::isfinite(*max_px))
        throw InputError("lensfun's correction at " + num(focal_mm) + " mm is not finite");
}

LensfunExport export_lensfun(const zc_table &t, const LensfunOptions &o)
{
    check_image(t, "lensfun");
    check_xml_text("maker", o.maker);
    check_xml_text("model", o.model);
    check_xml_text("mount", o.mount);
    const int W = int(t.image_width), H = int(t.image_height);
    LensfunExport out;
    out.crop_factor = std::hypot(36.0, 24.0) / std::hypot(o.sensor.width_mm, o.sensor.height_mm);
    const double *zoom, *focus;
    size_t nz, nf;
    zc_table_axes(&t, &zoom, &nz, &focus, &nf);
    const double f = o.focus_given ? o.focus : focus[nf / 2];
    if (!(f >= focus[0] && f <= focus[nf - 1]))
        throw InputError("lensfun: --focus " + num(f) + " is outside the table's focus axis (" + num(focus[0]) +
                         " .. " + num(focus[nf - 1]) + ")");
    std::vector<zc_intrinsics> ins;
    std::vector<LensfunNode> base;
    std::string skipped;
    for (size_t i = 0; i < nz; i++) {
        const zc_intrinsics in = lookup(t, zoom[i], f);
        LensfunNode nd;
        nd.zoom = zoom[i];
        nd.focal_mm = std::stod(num(double(in.fx) * o.sensor.width_mm / W)); // as written
        bool dup = false;
        for (const LensfunNode &p : base)
            dup = dup || p.focal_mm == nd.focal_mm;
        if (dup) {
            skipped += " " + num(zoom[i]);
            continue;
        }
        base.push_back(nd);
        ins.push_back(in);
    }
    // lensfun's distortion centre is one for the lens (<center>): the mean principal point.
    Eigen::Vector2d pp(0, 0);
    for (const zc_intrinsics &in : ins)
        pp += Eigen::Vector2d(double(in.x0), (H - 1) - double(in.y0)) / double(ins.size());
    const Eigen::Vector2d centre = lensfun_centre_for(out.crop_factor, base.front().focal_mm, W, H, pp);
    out.centre[0] = centre.x();
    out.centre[1] = centre.y();
    out.centre_px[0] = pp.x();
    out.centre_px[1] = pp.y();
    // One model for every focal length (lensfun interpolates the terms between calibrations of
    // the same model): the simplest whose worst node is within max_residual_px, else the best.
    double best_worst = INFINITY;
    for (lfDistortionModel m : {LF_DIST_MODEL_POLY3, LF_DIST_MODEL_POLY5, LF_DIST_MODEL_PTLENS}) {
        std::vector<LensfunNode> nodes = base;
        double worst = 0;
        for (size_t k = 0; k < nodes.size() && worst < INFINITY; k++) {
            LensfunNode &nd = nodes[k];
            const TermFit fit = fit_terms(m, ins[k], out.crop_factor, nd.focal_mm, W, H, centre);
            if (!fit.ok) {
                worst = INFINITY;
                break;
            }
            nd.model = model_name(m);
            std::copy(fit.terms, fit.terms + 3, nd.terms);
            const std::string xml = lensfun_xml(o, out.crop_factor, W, H, {nd}, "", centre);
            lensfun_residual(xml, o.maker, o.model, out.crop_factor, nd.focal_mm, ins[k], W, H, &nd.rms_px,
                             &nd.max_px, &nd.scale);
            worst = std::max(worst, nd.max_px);
        }
        if (worst < best_worst) {
            best_worst = worst;
            out.nodes = nodes;
        }
        if (worst <= o.max_residual_px)
            break;
    }
    if (!(best_worst < INFINITY))
        throw InputError("lensfun: no lensfun model could be fitted to the table at focus " + num(f));
    std::ostringstream c;
    c << "<!-- zoomcal table export --format lensfun: " << out.nodes.size() << " zoom settings at focus "
      << num(f) << "; image " << W << " x " << H << " px, sensor " << num(o.sensor.width_mm) << " x "
      << num(o.sensor.height_mm) << " mm; distortion centre (the mean principal point) at pixel ("
      << num(pp.x()) << ", " << num(pp.y()) << "), top-left origin, v down.\n"
      << "     Per focal length: zoom setting, lensfun model, largest and rms distance (px) between lensfun's\n"
      << "     correction and zoomcal's model over the image, and the corrected image's scale:\n";
    for (const LensfunNode &nd : out.nodes)
        c << "       " << num(nd.focal_mm) << " mm: zoom " << num(nd.zoom) << ", " << nd.model << ", max "
          << num(nd.max_px) << ", rms " << num(nd.rms_px) << ", scale " << num(nd.scale) << "\n";
    if (!skipped.empty())
        c << "     zoom settings with a focal length already listed, left out:" << skipped << "\n";
    c << "-->\n";
    out.xml = lensfun_xml(o, out.crop_factor, W, H, out.nodes, c.str(), centre);
    // The whole file, as liblensfun reads it, at every focal length.
    for (size_t k = 0; k < out.nodes.size(); k++) {
        double rms, mx, s;
        lensfun_residual(out.xml, o.maker, o.model, out.crop_factor, out.nodes[k].focal_mm, ins[k], W, H, &rms,
                         &mx, &s);
        out.worst_max_px = std::max(out.worst_max_px, mx);
        if (mx > o.max_residual_px) {
            char b[200];
            std::snprintf(b, sizeof b,
                          " (%.6g mm): lensfun's correction is %.3g px from zoomcal's model at most (rms "
                          "%.3g px; > --max-residual %.3g px)",
                          out.nodes[k].focal_mm, mx, rms, o.max_residual_px);
            throw InputError("lensfun: at " + setting(out.nodes[k].zoom, f) + b);
        }
    }
    return out;
}

int run_table_export(int argc, char **argv)
{
    cli::Args a(argc, argv,
                {"format", "o", "output", "sensor-width", "pixel-pitch", "name", "serial", "maker", "model",
                 "mount", "focus", "max-residual"});
    if (a.help()) {
        std::fputs(
            "usage: zoomcal table export TABLE.zct --format ulens|lensfun -o FILE\n"
            "         (--sensor-width MM | --pixel-pitch UM) [options]\n"
            "\n"
            "A zoom/focus table in another tool's format (docs/ulens.md):\n"
            "  ulens    Unreal Engine's lens file (JSON): FocalLengthTable, ImageCenterTable and a\n"
            "           Spherical (OpenCV k1 k2 k3 p1 p2) DistortionTable at every stored node,\n"
            "           keyed by the table's focus and zoom settings; Fx, Fy, Cx, Cy normalised by\n"
            "           the image width and height (OpenCV's pixel frame). The OpenCV values are\n"
            "           the table's cv_* channels when it has them, else fitted to zoomcal's model.\n"
            "  lensfun  a lensfun database (version 1) with one <lens>: a distortion calibration\n"
            "           (poly3, poly5 or ptlens) per zoom node at one focus setting, focal length\n"
            "           in mm, checked through liblensfun itself.\n"
            "options:\n"
            "  --sensor-width MM   width of the image on the sensor (required, or --pixel-pitch)\n"
            "  --pixel-pitch UM    pixel pitch in micrometres (square pixels)\n"
            "  --max-residual PX   refuse (exit 1) when the exported model is further than this\n"
            "                      from zoomcal's anywhere over the image (default 0.05)\n"
            "  ulens: --name NAME (default zoomcal), --serial S\n"
            "  lensfun: --maker M (default zoomcal), --model L (default 'zoomcal lens'),\n"
            "           --mount M (default Generic), --focus F (default the middle focus node)\n",
            stdout);
        return 0;
    }
    std::signal(SIGXFSZ, SIG_IGN);
    if (a.positional().size() != 1)
        throw UsageError("expected exactly one TABLE.zct argument");
    const std::string format = a.str("format", "");
    if (format != "ulens" && format != "lensfun")
        throw UsageError(format.empty() ? "missing --format ulens|lensfun"
                                        : "--format '" + format + "': expected ulens or lensfun");
    const std::string out_path = a.has("o") ? a.str("o") : a.str("output", "");
    if (out_path.empty())
        throw UsageError("missing -o FILE");
    const double max_res = a.real("max-residual", 0.05);
    if (!(max_res > 0))
        throw UsageError("option --max-residual: must be > 0 pixels");
    for (const char *k : {"name", "serial"})
        if (format != "ulens" && a.has(k))
            throw UsageError(std::string("--") + k + " is for --format ulens");
    for (const char *k : {"maker", "model", "mount", "focus"})
        if (format != "lensfun" && a.has(k))
            throw UsageError(std::string("--") + k + " is for --format lensfun");
    const bool has_w = a.has("sensor-width"), has_p = a.has("pixel-pitch");
    const double sw = has_w ? a.real("sensor-width") : 0, pp = has_p ? a.real("pixel-pitch") : 0;
    if (has_w == has_p) // before reading anything
        sensor_size(has_w, sw, has_p, pp, 1, 1);
    io::StagedOutput out(out_path);
    const std::string path = a.positional()[0];
    const TableImage image = TableImage::read(path);
    const zc_table &t = image.table();
    check_image(t, path);
    const SensorSize sensor = sensor_size(has_w, sw, has_p, pp, int(t.image_width), int(t.image_height));
    if (format == "ulens") {
        UlensOptions o;
        o.name = a.str("name", "zoomcal");
        o.serial = a.str("serial", "");
        o.sensor = sensor;
        o.max_residual_px = max_res;
        const UlensExport u = export_ulens(t, o);
        out.write(u.json);
        out.commit();
        if (u.from_channels)
            std::printf("%zu nodes, OpenCV values from the table's cv_* channels\n", u.nodes);
        else
            std::printf("%zu nodes; OpenCV's model fitted to zoomcal's: rms up to %.3g px, max %.3g px\n", u.nodes,
                        u.worst_rms_px, u.worst_max_px);
    } else {
        LensfunOptions o;
        o.maker = a.str("maker", o.maker);
        o.model = a.str("model", o.model);
        o.mount = a.str("mount", o.mount);
        o.focus_given = a.has("focus");
        o.focus = a.real("focus", 0);
        o.sensor = sensor;
        o.max_residual_px = max_res;
        const LensfunExport l = export_lensfun(t, o);
        out.write(l.xml);
        out.commit();
        std::printf("%zu focal lengths (%.6g .. %.6g mm), crop factor %.6g; lensfun's correction within %.3g px "
                    "of zoomcal's model\n",
                    l.nodes.size(), l.nodes.front().focal_mm, l.nodes.back().focal_mm, l.crop_factor,
                    l.worst_max_px);
    }
    std::printf("wrote %s\n", out_path.c_str());
    return 0;
}

} // namespace zc::table
