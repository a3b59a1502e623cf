#include "report/figures.h"
#include "table/opencv_channels.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "adjust/from_observations.h"
#include "cli/command.h"
#include "linalg/dense.h"
#include "report/gnuplot.h"
#include "table/builder.h"
#include "zoomcal/zoomcal.h"

namespace zc::report {

namespace {

const double kPi = 3.14159265358979323846;

std::string fmt(const char *f, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

// A value with the decimals its size needs (3 significant digits, no exponent for 1e-3..1e6).
std::string short_num(double v)
{
    if (v == 0)
        return "0";
    const double a = std::fabs(v);
    if (a >= 1e-3 && a < 1e6) {
        const int d = std::max(0, 2 - int(std::floor(std::log10(a))));
        return fmt(("%." + std::to_string(d) + "f").c_str(), v);
    }
    return fmt("%.2e", v);
}

double percentile(std::vector<double> v, double q)
{
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

// The image frame, the axes in px, aspect kept; `below` extra room under the frame (px of
// the image) for a scale bar and the key.
std::string image_axes(double W, double H, double below, int max_ticks = 4)
{
    std::ostringstream s;
    const Ticks tx = nice_ticks(0, W, max_ticks), ty = nice_ticks(0, H, max_ticks);
    s << axis_ticks("x", tx, "x (px)") << axis_ticks("y", ty, "y (px)");
    s << "set xrange [0:" << num(W) << "]\nset yrange [" << num(-below) << ":" << num(H) << "]\n";
    s << "set size ratio -1\nunset grid\n";
    s << "set object 1 rect from 0,0 to " << num(W) << "," << num(H)
      << " behind fc rgb '#f4f4f4' fs solid 1.0 border lc rgb '#000000' lw 1\n";
    return s.str();
}

zc_intrinsics intrinsics_of(const Result &r)
{
    zc_intrinsics in{};
    in.x0 = zc_real(r.value("x0"));
    in.y0 = zc_real(r.value("y0"));
    in.fx = zc_real(r.value("fx"));
    in.fy = zc_real(r.value("fy"));
    in.r0 = zc_real(r.r0);
    in.a1 = zc_real(r.value("a1"));
    in.a2 = zc_real(r.value("a2"));
    in.a3 = zc_real(r.value("a3"));
    in.p1 = zc_real(r.value("p1"));
    in.p2 = zc_real(r.value("p2"));
    in.p3 = zc_real(r.value("p3"));
    return in;
}

bool distortion_estimated(const Result &r)
{
    for (const char *n : {"a1", "a2", "a3", "p1", "p2", "p3"})
        if (r.value(n) != 0)
            return true;
    return false;
}

void distortion_at(const zc_intrinsics &in, double x, double y, double d[2])
{
    zc_real dd[2] = {0, 0};
    if (zc_distortion(&in, zc_real(x), zc_real(y), dd, nullptr) != ZC_OK) {
        d[0] = d[1] = NAN;
        return;
    }
    d[0] = double(dd[0]);
    d[1] = double(dd[1]);
}

std::string short_image_name(const std::string &name) { return base_name(name); }

// ------------------------------------------------------------------ single setting

FigureSpec residual_vectors(const Result &r, const std::vector<Observation> &obs)
{
    std::map<std::pair<std::string, std::string>, const Observation *> at;
    for (const auto &o : obs)
        at[{o.image, o.point}] = &o;
    std::vector<std::string> images;
    for (const auto &im : r.images)
        images.push_back(im.name);
    if (images.empty())
        for (const auto &v : r.residuals)
            if (std::find(images.begin(), images.end(), v.image) == images.end())
                images.push_back(v.image);
    const size_t shown = std::min<size_t>(images.size(), 12);
    std::vector<double> mags;
    for (const auto &v : r.residuals)
        mags.push_back(std::hypot(v.vx, v.vy));
    const double W = r.width, H = r.height;
    const double ref = nice_below(std::max(percentile(mags, 0.95), 1e-6)); // px, the scale bar
    const double scale = nice_below(0.06 * W / ref);                        // vector length factor
    const int cols = int(std::min<size_t>(shown, 3)), rows = int((shown + size_t(cols) - 1) / size_t(cols));
    FigureSpec f;
    f.key = "residual-vectors";
    f.title = "Residual vectors on the image, per image";
    f.width = 960;
    f.height = 40 + rows * 320;
    const double below = 0.16 * H;
    std::ostringstream s;
    s << "set multiplot layout " << rows << "," << cols << " title "
      << quote("Residuals (observed - adjusted), drawn " + short_num(scale) + " times longer; blunders removed: x") << "\n";
    for (size_t k = 0; k < shown; k++) {
        std::vector<std::vector<double>> vec, bl;
        double ss = 0;
        int n = 0;
        for (const auto &v : r.residuals) {
            if (v.image != images[k])
                continue;
            auto it = at.find({v.image, v.point});
            if (it == at.end())
                continue;
            vec.push_back({it->second->x, it->second->y, v.vx * scale, v.vy * scale});
            ss += v.vx * v.vx + v.vy * v.vy;
            n++;
        }
        for (const auto &b : r.blunders) {
            if (b.image != images[k])
                continue;
            auto it = at.find({b.image, b.point});
            if (it != at.end())
                bl.push_back({it->second->x, it->second->y});
        }
        const std::string tag = std::to_string(k);
        s << panel_reset() << "" << image_axes(W, H, below) << datablock("$v" + tag, vec)
          << (bl.empty() ? std::string() : datablock("$b" + tag, bl));
        s << "set title " << quote(short_image_name(images[k]) + ": " + std::to_string(n) + " pts, rms " +
                                   short_num(n ? std::sqrt(ss / n) : 0) + " px")
          << " font ',11'\n";
        s << "set arrow 1 from " << num(0.04 * W) << "," << num(-0.09 * H) << " to " << num(0.04 * W + ref * scale)
          << "," << num(-0.09 * H) << " head size screen 0.008,25 filled lw 2 lc rgb '#000000' front\n";
        s << "set label 1 " << quote(short_num(ref) + " px") << " at " << num(0.06 * W + ref * scale) << ","
          << num(-0.09 * H) << " left front\n";
        s << "set label 2 " << quote("blunders: " + std::to_string(bl.size())) << " at " << num(0.96 * W) << ","
          << num(-0.09 * H) << " right front\n";
        s << "plot $v" << tag << " using 1:2:3:4 with vectors head size screen 0.006,25 filled lw 1.2 lc rgb '#0072B2' dt 1";
        if (!bl.empty())
            s << ", $b" << tag << " using 1:2 with points pt 2 ps 1.6 lw 2 lc rgb '#D55E00'";
        s << "\n";
    }
    s << "unset multiplot\n";
    f.body = s.str();
    f.caption = "For each image (" + std::to_string(shown) + " of " + std::to_string(images.size()) +
                " shown), the residual of every point as an arrow from the observed position, " + short_num(scale) +
                " times longer than it is; the black arrow under each frame is " + short_num(ref) +
                " px of residual. Orange x: points removed as blunders. Random directions are good; arrows that "
                "flow in one direction or grow towards the corners are a model error.";
    return f;
}

FigureSpec rms_per_image(const Result &r)
{
    FigureSpec f;
    f.key = "rms-per-image";
    f.title = "RMS residual per image";
    const size_t n = r.images.size();
    f.width = 960;
    f.height = 360;
    std::ostringstream s;
    double hi = 0;
    for (const auto &im : r.images)
        if (std::isfinite(im.rms))
            hi = std::max(hi, im.rms);
    if (std::isfinite(r.rms))
        hi = std::max(hi, r.rms);
    s << "set title 'RMS residual per image (sqrt of the mean of vx^2 + vy^2)'\n";
    s << axis("y", 0, hi * 1.15 > 0 ? hi * 1.15 : 1, "rms residual (px)", 5);
    s << "set xrange [-0.6:" << num(double(n) - 0.4) << "]\nset xlabel 'image'\nset grid noxtics\n";
    s << "set style fill solid 0.55 border lc rgb '#000000'\nset boxwidth 0.6\n";
    s << "set xtics (";
    for (size_t k = 0; k < n; k++)
        s << (k ? ", " : "") << quote(short_image_name(r.images[k].name)) << " " << k;
    s << ")" << (n > 6 ? " rotate by -30 left" : "") << "\n";
    std::vector<std::vector<double>> rows;
    for (size_t k = 0; k < n; k++)
        rows.push_back({double(k), r.images[k].rms, double(r.images[k].points)});
    s << datablock("$r", rows);
    s << "set key outside top center horizontal Left reverse samplen 3\n";
    s << "plot $r using 1:2 with boxes lc rgb '#56B4E9' title 'per image', "
      << "$r using 1:($2 / 2):(sprintf('%d pts', $3)) with labels notitle";
    if (std::isfinite(r.rms))
        s << ", " << num(r.rms) << " with lines lt 2 lw 2 title " << quote("all images: " + short_num(r.rms) + " px");
    s << "\n";
    f.body = s.str();
    f.caption = "The rms of the residuals of each image (bars, with the number of points) and of all images "
                "together (dashed). An image far above the others is a bad capture or a wrong identification.";
    return f;
}

FigureSpec residual_distribution(const Result &r)
{
    // The w statistics of data snooping, w = v / (sigma_obs sqrt(r)) (r the redundancy number):
    // N(0, 1) when the observations' a priori sigma is right, N(0, sigma0^2) with the fitted
    // one. Without them, v / sqrt(r) (variance sigma0^2 in px^2 for unit weights), else v.
    enum { W, STD, RAW } kind = W;
    for (const auto &v : r.residuals) {
        if (kind == W && !(std::isfinite(v.wx) && std::isfinite(v.wy)))
            kind = STD;
        if (kind == STD && !(v.rx > 1e-6 && v.ry > 1e-6))
            kind = RAW;
    }
    std::vector<double> u;
    for (const auto &v : r.residuals) {
        if (kind == W) {
            u.push_back(v.wx);
            u.push_back(v.wy);
        } else if (kind == STD) {
            u.push_back(v.vx / std::sqrt(v.rx));
            u.push_back(v.vy / std::sqrt(v.ry));
        } else {
            u.push_back(v.vx);
            u.push_back(v.vy);
        }
    }
    double ss = 0;
    for (double a : u)
        ss += a * a;
    const double spread = std::sqrt(ss / std::max<size_t>(1, u.size()));
    const double s0 = kind == W && std::isfinite(r.sigma0) && r.sigma0 > 0 ? r.sigma0 : spread;
    std::vector<double> bv;
    for (const auto &b : r.blunders) {
        if (kind == W && std::isfinite(b.w))
            bv.push_back(b.w);
        else if (kind != W)
            for (double a : {b.vx, b.vy})
                if (std::isfinite(a))
                    bv.push_back(a);
    }
    double m = 4 * std::max(s0, kind == W ? 1.0 : 0.0);
    for (double a : u)
        m = std::max(m, std::fabs(a));
    for (double a : bv)
        m = std::max(m, std::fabs(a));
    const Ticks tx = nice_ticks(-m, m, 8);
    const int nb = int(std::clamp(std::sqrt(double(u.size())) * 1.5, 12.0, 60.0));
    // Bins no wider than a third of sigma0, so the histogram shows the shape.
    const int bins = std::max(nb, int(std::min(200.0, std::ceil((tx.hi - tx.lo) / (s0 / 3)))));
    const double bw = (tx.hi - tx.lo) / bins;
    std::vector<double> counts(size_t(bins), 0);
    for (double a : u) {
        const int b = std::clamp(int(std::floor((a - tx.lo) / bw)), 0, bins - 1);
        counts[size_t(b)] += 1;
    }
    double cmax = 0;
    std::vector<std::vector<double>> hist;
    for (int b = 0; b < bins; b++) {
        hist.push_back({tx.lo + (b + 0.5) * bw, counts[size_t(b)]});
        cmax = std::max(cmax, counts[size_t(b)]);
    }
    cmax = std::max(cmax, double(u.size()) * bw / (s0 * std::sqrt(2 * kPi)));
    std::vector<std::vector<double>> bl;
    for (double a : bv)
        bl.push_back({a, 0.05 * cmax});
    const std::string unit = kind == W ? "w = v / (sigma_obs sqrt(r)) (no unit)"
                                       : kind == STD ? "v / sqrt(redundancy number) (px)" : "residual (px)";
    FigureSpec f;
    f.key = "residual-distribution";
    f.title = "Distribution of the residuals against the normal law of sigma0";
    f.width = 960;
    f.height = 420;
    std::ostringstream s;
    s << "set title " << quote(std::string(kind == W ? "Normalised residuals w" : kind == STD ? "Standardised residuals" : "Residuals") +
                               " of x and y: " + std::to_string(u.size()) + " values, rms " + short_num(spread))
      << "\n";
    s << axis_ticks("x", tx, unit);
    s << axis("y", 0, cmax * 1.1, "count per bin", 5);
    s << "set style fill solid 0.45 border lc rgb '#0072B2'\nset boxwidth " << num(bw * 0.95) << "\n";
    s << datablock("$h", hist) << (bl.empty() ? std::string() : datablock("$bl", bl));
    s << "s0 = " << num(s0) << "\nN = " << num(double(u.size()) * bw) << "\nset samples 600\n";
    s << "set key outside top center horizontal Left reverse samplen 3 spacing 1.1\n";
    s << "plot $h using 1:2 with boxes lc rgb '#0072B2' title 'residuals', "
      << "N / (s0 * sqrt(2 * pi)) * exp(-x * x / (2 * s0 * s0)) with lines lt 2 lw 2.5 title "
      << quote("N(0, σ0²), σ0 = " + short_num(s0) + (kind == W ? "" : " px"));
    if (kind == W)
        s << ", N / sqrt(2 * pi) * exp(-x * x / 2) with lines lt 7 lw 1.5 title 'N(0, 1): a priori sigma'";
    s << (bl.empty() ? ", keyentry" : ", $bl using 1:2") << " with points pt 9 ps 2 lc rgb '#D55E00' title "
      << quote(std::to_string(r.blunders.size()) + " removed blunder" + (r.blunders.size() == 1 ? "" : "s") +
               (kind == W ? " (their w)" : " (vx, vy)"))
      << "\n";
    f.body = s.str();
    f.caption = std::string(kind == W ? "Histogram of the normalised residuals w of x and y (data snooping's statistics: each "
                                        "residual over its own standard deviation)"
                                      : kind == STD ? "Histogram of the residuals, each over the square root of its redundancy number"
                                                    : "Histogram of the residuals") +
                ", against the normal law of the fitted sigma0 (dashed)" +
                std::string(kind == W ? " and of the a priori sigma (dotted, N(0, 1))" : "") +
                ". The orange triangles are the observations removed as blunders. Heavy tails or a skew mean a "
                "model error or blunders left in.";
    return f;
}

FigureSpec distortion_maps(const Result &r, bool split)
{
    const zc_intrinsics full = intrinsics_of(r);
    zc_intrinsics radial = full, decentring = full;
    radial.p1 = radial.p2 = radial.p3 = 0;
    decentring.a1 = decentring.a2 = decentring.a3 = 0;
    const double W = r.width, H = r.height;
    struct Part {
        const char *name;
        zc_intrinsics in;
    };
    const std::vector<Part> parts = split ? std::vector<Part>{{"radial (a1 a2 a3)", radial},
                                                              {"decentring (p1 p2 p3)", decentring}}
                                          : std::vector<Part>{{"all terms, |d| in px", full}};
    FigureSpec f;
    f.key = split ? "distortion-parts" : "distortion";
    f.title = split ? "The distortion's radial and decentring parts over the image"
                    : "The distortion over the image: magnitude and direction";
    f.width = 960;
    f.height = split ? 440 : 620;
    std::ostringstream s;
    s << "set multiplot layout 1," << parts.size() << " title "
      << quote(std::string(split ? "The radial and the decentring part of d(x, y)" : "Distortion d(x, y) of the fitted model") +
               ": |d| in colour with contours, arrows its direction")
      << "\n";
    const int nx = 48, ny = int(std::lround(nx * H / W));
    for (size_t p = 0; p < parts.size(); p++) {
        const zc_intrinsics &in = parts[p].in;
        std::ostringstream grid;
        double dmax = 0;
        for (int i = 0; i <= nx; i++) {
            for (int j = 0; j <= ny; j++) {
                const double x = W * i / nx, y = H * j / ny;
                double d[2];
                distortion_at(in, x, y, d);
                const double m = std::hypot(d[0], d[1]);
                if (std::isfinite(m))
                    dmax = std::max(dmax, m);
                grid << num(x) << " " << num(y) << " " << num(m) << "\n";
            }
            grid << "\n";
        }
        std::vector<std::vector<double>> vec;
        const int vx = split ? 9 : 13, vy = int(std::lround(vx * H / W));
        const double scale = dmax > 0 ? nice_below(1.3 * (W / vx) / dmax) : 1;
        for (int i = 0; i < vx; i++)
            for (int j = 0; j < vy; j++) {
                const double x = W * (i + 0.5) / vx, y = H * (j + 0.5) / vy;
                double d[2];
                distortion_at(in, x, y, d);
                vec.push_back({x - 0.5 * d[0] * scale, y - 0.5 * d[1] * scale, d[0] * scale, d[1] * scale});
            }
        const std::string tag = std::to_string(p);
        const Ticks tc = nice_ticks(0, dmax > 0 ? dmax : 1e-3, 5);
        s << panel_reset() << "set view map\nset size ratio -1\nunset grid\nset lmargin 10\nset rmargin 12\n";
        s << axis_ticks("x", nice_ticks(0, W, 4), "x (px)") << axis_ticks("y", nice_ticks(0, H, 4), "y (px)");
        s << "set xrange [0:" << num(W) << "]\nset yrange [0:" << num(H) << "]\nset ylabel offset -1.5,0\n";
        s << axis_ticks("cb", tc, "") << "unset cblabel\n";
        s << "set palette defined (0 '#ffffff', 1 '#fde0c5', 2 '#f59e72', 3 '#d1495b', 4 '#5c1a33')\n";
        s << "set colorbox vertical user origin graph 1.04, graph 0 size graph 0.05, graph 1\n";
        s << "set title " << quote(std::string(parts[p].name) + ": max " + short_num(dmax) + " px, arrows x" +
                                   short_num(scale)) << " font ',12'\n";
        s << "$g" << tag << " << EOD\n" << grid.str() << "EOD\n" << datablock("$a" + tag, vec);
        s << "set contour base\nset cntrparam levels discrete ";
        for (size_t k = 1; k + 1 < tc.values.size(); k++)
            s << (k > 1 ? "," : "") << num(tc.values[k]);
        if (tc.values.size() <= 2)
            s << num(0.5 * tc.hi);
        s << "\nunset clabel\nset pm3d at b\nunset surface\n";
        s << "splot $g" << tag << " using 1:2:3 with pm3d nocontours notitle, "
          << "$g" << tag << " using 1:2:3 with lines nosurface lc rgb '#333333' lw 1 notitle, "
          << "$a" << tag << " using 1:2:(0):3:4:(0) with vectors head size screen 0.006,25 filled lc rgb '#0072B2' lw 1.2 dt 1 "
             "nocontours notitle\n";
    }
    s << "unset multiplot\n";
    f.body = s.str();
    f.caption = split ? "The displacement of the fitted model split into its radial part (a1..a3, symmetric about the "
                        "principal point, zero on the circle r = r0) and its decentring part (p1..p3). Colour and "
                        "contour lines (at the colour bar's ticks) give |d| in px, the arrows its direction."
                      : "The displacement d = observed - ideal of the fitted model over the image (x right, y up, px). "
                        "The colour and the contour lines (at the colour bar's ticks) give |d|; the arrows its "
                        "direction, scaled as the title says. A distortion growing wrong towards a corner shows here.";
    return f;
}

FigureSpec radial_profile(const Result &r)
{
    const zc_intrinsics in = intrinsics_of(r);
    const double W = r.width, H = r.height;
    const double x0 = r.value("x0"), y0 = r.value("y0");
    double rmax = 0;
    for (double cx : {0.0, W})
        for (double cy : {0.0, H})
            rmax = std::max(rmax, std::hypot(cx - x0, cy - y0));
    Series rad{"radial part along +x", {}, {}, {}}, dec{"decentring part along +x", {}, {}, {}},
        dia{"all terms, towards the corner", {}, {}, {}};
    const double ux = (W - x0), uy = (H - y0), un = std::hypot(ux, uy);
    for (int k = 0; k <= 80; k++) {
        const double t = rmax * k / 80;
        double d[2];
        zc_intrinsics a = in, p = in;
        a.p1 = a.p2 = a.p3 = 0;
        p.a1 = p.a2 = p.a3 = 0;
        distortion_at(a, x0 + t, y0, d);
        rad.x.push_back(t);
        rad.y.push_back(d[0]);
        distortion_at(p, x0 + t, y0, d);
        dec.x.push_back(t);
        dec.y.push_back(std::hypot(d[0], d[1]));
        distortion_at(in, x0 + t * ux / un, y0 + t * uy / un, d);
        dia.x.push_back(t);
        dia.y.push_back(d[0] * ux / un + d[1] * uy / un);
    }
    FigureSpec f;
    f.key = "radial-profile";
    f.title = "Radial profile of the distortion";
    f.width = 960;
    f.height = 380;
    std::string body = line_plot("Distortion against the distance from the principal point",
                                 "distance from the principal point (px)", "displacement (px)", {rad, dec, dia});
    // Mark r0 (zero radial distortion) and the image's half-width.
    const std::string marks = "set arrow 11 from " + num(r.r0) + ", graph 0 to " + num(r.r0) +
                              ", graph 1 nohead lc rgb '#888888' dt 3\nset label 11 " +
                              quote("r0 = " + short_num(r.r0) + " px") + " at " + num(r.r0) +
                              ", graph 0.95 offset 0.5,0 left\n";
    f.body = marks + body;
    f.caption = "The radial displacement (positive outwards) along the +x axis from the principal point, the "
                "magnitude of the decentring part along the same axis, and the whole displacement's component "
                "towards the upper right corner, out to the farthest corner. The radial part is zero at r0.";
    return f;
}

FigureSpec correlation_map(const Result &r)
{
    std::vector<int> idx;
    for (size_t k = 0; k < r.parameters.size(); k++)
        if (r.parameters[k].find('[') == std::string::npos)
            idx.push_back(int(k));
    const int n = int(idx.size());
    FigureSpec f;
    f.key = "correlation";
    f.title = "Correlation of the intrinsics";
    f.width = 620;
    f.height = 520;
    std::ostringstream s, m;
    for (int a = 0; a < n; a++) {
        for (int b = 0; b < n; b++)
            m << (b ? " " : "") << num(r.correlation(idx[size_t(a)], idx[size_t(b)]));
        m << "\n";
    }
    s << "set title 'Correlation between the free intrinsics'\nunset grid\nset size ratio -1\n";
    s << "set xrange [-0.5:" << num(n - 0.5) << "]\nset yrange [" << num(n - 0.5) << ":-0.5]\n";
    s << "set xtics (";
    for (int a = 0; a < n; a++)
        s << (a ? ", " : "") << quote(r.parameters[size_t(idx[size_t(a)])]) << " " << a;
    s << ") scale 0\nset ytics (";
    for (int a = 0; a < n; a++)
        s << (a ? ", " : "") << quote(r.parameters[size_t(idx[size_t(a)])]) << " " << a;
    s << ") scale 0\nset x2tics scale 0\nunset x2tics\n";
    s << "set xlabel 'parameter'\nset ylabel 'parameter'\n";
    s << "set cbrange [-1:1]\nset cbtics ('-1' -1, '-0.5' -0.5, '0' 0, '0.5' 0.5, '1' 1)\nset cblabel 'correlation'\n";
    s << "set palette defined (-1 '#2166ac', -0.5 '#92c5de', 0 '#f7f7f7', 0.5 '#f4a582', 1 '#b2182b')\n";
    s << "$m << EOD\n" << m.str() << "EOD\n";
    s << "plot $m matrix with image pixels notitle, "
      << "$m matrix using 1:2:(abs($3) < 0.6 ? sprintf('%.2f', $3) : '') with labels font ',11' tc rgb '#000000' notitle, "
      << "$m matrix using 1:2:(abs($3) >= 0.6 ? sprintf('%.2f', $3) : '') with labels font ',11' tc rgb '#ffffff' "
         "notitle\n";
    f.body = s.str();
    f.caption = "The correlation coefficients between the free intrinsics from the adjustment's covariance (the "
                "poses' parameters are in RESULT.yaml). |rho| near 1 means the data cannot tell the two apart: "
                "another geometry (more tilt, more images) is needed.";
    return f;
}

FigureSpec sigma_bars(const Result &r)
{
    // Every parameter's sigma as its effect in pixels: x0, y0, fx, fy are pixels already; a
    // distortion coefficient's sigma is shown as the displacement it makes at the farthest
    // corner of the image (sigma times |dd/dc| there), so all bars share one unit.
    const zc_intrinsics in = intrinsics_of(r);
    const double W = r.width, H = r.height, x0 = r.value("x0"), y0 = r.value("y0");
    double cx = 0, cy = 0, best = -1;
    for (double a : {0.0, W})
        for (double b : {0.0, H})
            if (std::hypot(a - x0, b - y0) > best) {
                best = std::hypot(a - x0, b - y0);
                cx = a;
                cy = b;
            }
    struct Bar {
        std::string name;
        double sigma_px;
        bool fixed;
    };
    std::vector<Bar> bars;
    for (const char *n : {"x0", "y0", "fx", "fy", "a1", "a2", "a3", "p1", "p2", "p3"}) {
        const std::string name = n;
        double s = r.sigma_of(name);
        const bool fixed = r.is_fixed(name) || !(s > 0);
        if (name[0] == 'a' || name[0] == 'p') {
            zc_intrinsics plus = in;
            zc_real *c = name == "a1" ? &plus.a1 : name == "a2" ? &plus.a2 : name == "a3" ? &plus.a3
                         : name == "p1" ? &plus.p1 : name == "p2" ? &plus.p2 : &plus.p3;
            const double h = std::isfinite(s) && s > 0 ? s : 0;
            *c += zc_real(h);
            double d0[2], d1[2];
            distortion_at(in, cx, cy, d0);
            distortion_at(plus, cx, cy, d1);
            s = std::hypot(d1[0] - d0[0], d1[1] - d0[1]);
        }
        bars.push_back({name, fixed ? NAN : s, fixed});
    }
    double lo = INFINITY, hi = 0;
    for (const auto &b : bars)
        if (b.sigma_px > 0) {
            lo = std::min(lo, b.sigma_px);
            hi = std::max(hi, b.sigma_px);
        }
    FigureSpec f;
    f.key = "sigma";
    f.title = "Standard deviation of every intrinsic, in pixels";
    f.width = 960;
    f.height = 380;
    std::ostringstream s;
    s << "set title 'Standard deviation per parameter (distortion terms: their effect at the farthest corner)'\n";
    if (!(hi > 0)) {
        lo = 1e-3;
        hi = 1;
    }
    const int a = int(std::floor(std::log10(lo))), b = std::max(a + 1, int(std::ceil(std::log10(hi * 1.5))));
    s << "set logscale y\nset yrange [1e" << a << ":1e" << b << "]\nset ytics (";
    for (int e = a; e <= b; e++)
        s << (e > a ? ", " : "") << quote(e >= 0 ? fmt("%.0f", std::pow(10.0, e)) : fmt(("%." + std::to_string(-e) + "f").c_str(), std::pow(10.0, e)))
          << " 1e" << e;
    s << ")\nset ylabel 'sigma (px)'\nset xlabel 'parameter'\nset grid noxtics\n";
    s << "set xrange [-0.6:" << num(bars.size() - 0.4) << "]\nset xtics (";
    for (size_t k = 0; k < bars.size(); k++)
        s << (k ? ", " : "") << quote(bars[k].name) << " " << k;
    s << ") scale 0\nset style fill solid 0.55 border lc rgb '#000000'\nset boxwidth 0.6\n";
    std::vector<std::vector<double>> rows, fixed;
    for (size_t k = 0; k < bars.size(); k++) {
        if (bars[k].fixed)
            fixed.push_back({double(k), std::pow(10.0, a) * 1.6});
        else
            rows.push_back({double(k), bars[k].sigma_px});
    }
    s << datablock("$s", rows.empty() ? std::vector<std::vector<double>>{{-1, std::pow(10.0, a)}} : rows)
      << datablock("$f", fixed.empty() ? std::vector<std::vector<double>>{{-1, std::pow(10.0, a)}} : fixed);
    s << "set key outside top center horizontal Left reverse samplen 2\n";
    s << "plot $s using 1:2 with boxes lc rgb '#009E73' title 'sigma', "
      << "$s using 1:2:(sprintf('%.3g', $2)) with labels offset 0,0.7 notitle, "
      << "$f using 1:2:('fixed') with labels tc rgb '#777777' notitle"
      << "\n";
    f.body = s.str();
    f.caption = "The adjustment's standard deviation of each intrinsic: x0, y0, fx, fy directly in pixels, each "
                "distortion coefficient as the displacement its sigma makes at the image corner farthest from the "
                "principal point, so all bars compare in one unit (log scale). Fixed parameters have no bar.";
    return f;
}

FigureSpec poses(const Result &r, const std::vector<Observation> *obs)
{
    std::vector<std::vector<double>> target, cams, axes;
    std::set<std::string> seen;
    if (obs)
        for (const auto &o : *obs)
            if (seen.insert(o.point).second)
                target.push_back({o.X, o.Y, o.Z});
    double cx = 0, cy = 0, cz = 0;
    for (const auto &t : target) {
        cx += t[0] / double(target.size());
        cy += t[1] / double(target.size());
        cz += t[2] / double(target.size());
    }
    for (const auto &im : r.images) {
        if (!im.has_pose)
            continue;
        zc_pose p{};
        p.tx = zc_real(im.T[0]);
        p.ty = zc_real(im.T[1]);
        p.tz = zc_real(im.T[2]);
        p.alpha = zc_real(im.angles[0] * kPi / 180);
        p.beta = zc_real(im.angles[1] * kPi / 180);
        p.gamma = zc_real(im.angles[2] * kPi / 180);
        zc_real R[9];
        if (zc_rotation(&p, R) != ZC_OK)
            continue;
        const double dist = std::sqrt(std::pow(im.T[0] - cx, 2) + std::pow(im.T[1] - cy, 2) + std::pow(im.T[2] - cz, 2));
        // The camera looks along its -z: in world, -(third row of R).
        const double L = 0.35 * dist;
        cams.push_back({im.T[0], im.T[1], im.T[2], double(cams.size() + 1)});
        axes.push_back({im.T[0], im.T[1], im.T[2], -R[6] * L, -R[7] * L, -R[8] * L});
    }
    FigureSpec f;
    f.key = "poses";
    f.title = "Camera positions around the target";
    f.width = 960;
    f.height = 480;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    auto grow = [&](double x, double y, double z) {
        const double v[3] = {x, y, z};
        for (int c = 0; c < 3; c++) {
            lo[c] = std::min(lo[c], v[c]);
            hi[c] = std::max(hi[c], v[c]);
        }
    };
    for (const auto &t : target)
        grow(t[0], t[1], t[2]);
    for (size_t k = 0; k < cams.size(); k++) {
        grow(cams[k][0], cams[k][1], cams[k][2]);
        grow(axes[k][0] + axes[k][3], axes[k][1] + axes[k][4], axes[k][2] + axes[k][5]);
    }
    std::ostringstream s;
    s << "set multiplot layout 1,2 title " << quote("The " + std::to_string(cams.size()) + " camera positions (numbered: images in RESULT.yaml order), optical axes, and the target") << "\n";
    const std::string data = (target.empty() ? std::string() : datablock("$t", target)) +
                             datablock("$c", cams) + datablock("$a", axes);
    const char *names[3] = {"X (mm)", "Y (mm)", "Z (mm)"};
    // Left: 3-D view. Right: the view from above the target plane's X axis (X against Z).
    s << panel_reset() << "" << data << "set view 62, 32, 1, 1\nset view equal xyz\nset xyplane 0\n";
    const char *ax[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; c++)
        s << axis(ax[c], lo[c], hi[c], names[c], 4);
    s << "set title '3-D view'\nset key at screen 0.49, screen 0.04 right bottom horizontal samplen 2\n";
    s << "splot " << (target.empty() ? "keyentry" : "$t using 1:2:3") << " with points pt 7 ps 0.3 lc rgb '#555555' title 'target points', "
      << "$a using 1:2:3:4:5:6 with vectors nohead lc rgb '#0072B2' lw 1.5 dt 1 notitle, "
      << "$c using 1:2:3 with points pt 5 ps 1.2 lc rgb '#D55E00' title 'cameras', "
      << "$c using 1:2:3:(sprintf('%d', $4)) with labels offset 1.2,0.6 notitle\n";
    s << panel_reset() << "" << data << "set size ratio -1\n";
    s << axis("x", lo[0], hi[0], names[0], 5) << axis("y", lo[2], hi[2], names[2], 5);
    s << "set title 'seen from above: X against Z'\nset key outside bottom center horizontal samplen 2\n";
    s << "plot " << (target.empty() ? "keyentry" : "$t using 1:3") << " with points pt 7 ps 0.3 lc rgb '#555555' title 'target points', "
      << "$a using 1:3:4:6 with vectors head size screen 0.008,25 filled lc rgb '#0072B2' lw 1.5 dt 1 title 'optical axis', "
      << "$c using 1:3 with points pt 5 ps 1.2 lc rgb '#D55E00' title 'cameras', "
      << "$c using 1:3:(sprintf('%d', $4)) with labels offset 1.2,0.6 notitle\n";
    s << "unset multiplot\n";
    f.body = s.str();
    f.caption = "The optical centres of the adjusted poses (orange squares, numbered in RESULT.yaml's image order) "
                "with their optical axes (blue, to a third of the distance), and the target's control points "
                "from the observations. Views from different directions and tilts separate the focal length from "
                "the distance.";
    return f;
}

// ------------------------------------------------------------------ zoom lens

bool is_intrinsic_channel(const std::string &c) { return c == "fx" || c == "fy" || c == "x0" || c == "y0"; }

std::string channel_unit(const std::string &c)
{
    if (c == "fx" || c == "fy" || c == "x0" || c == "y0" || c == "r0")
        return "px";
    if (c == "a1" || c == "a2" || c == "a3")
        return "no unit";
    if (c == "p1" || c == "p2")
        return "1/px";
    if (c == "p3")
        return "1/px^2";
    return "";
}

std::string channel_label(const std::string &c)
{
    const std::string u = channel_unit(c);
    return u.empty() ? c : c + " (" + u + ")";
}

FigureSpec against_zoom(const table::Grid &g, const std::vector<size_t> &channels, const std::string &key,
                        const std::string &title)
{
    const int n = int(channels.size());
    const int cols = n <= 1 ? 1 : 2, rows = (n + cols - 1) / cols;
    FigureSpec f;
    f.key = key;
    f.title = title;
    f.width = 960;
    f.height = 30 + rows * 300;
    std::ostringstream s;
    s << "set multiplot layout " << rows << "," << cols << " title " << quote(title + ", one line per focus setting, bars +-1 sigma") << "\n";
    for (int k = 0; k < n; k++) {
        const size_t c = channels[size_t(k)];
        std::vector<Series> series;
        for (size_t j = 0; j < g.nf(); j++) {
            Series se{"focus " + short_num(g.focus[j]), {}, {}, {}};
            for (size_t i = 0; i < g.nz(); i++) {
                se.x.push_back(g.zoom[i]);
                se.y.push_back(g.values[c][g.node(i, j)]);
                if (!g.sigma.empty() && !g.sigma[c].empty())
                    se.sigma.push_back(g.sigma[c][g.node(i, j)]);
            }
            series.push_back(se);
        }
        s << panel_reset() << ""
          << line_plot(g.channels[c], "zoom (motor units)", channel_label(g.channels[c]), series, false,
                       "$z" + std::to_string(k) + "_");
    }
    s << "unset multiplot\n";
    f.body = s.str();
    return f;
}

FigureSpec table_surfaces(const table::Grid &g, const TableInput &t)
{
    std::vector<std::pair<size_t, int>> pairs; // grid channel, table channel
    for (size_t c = 0; c < g.channels.size(); c++)
        for (size_t k = 0; k < t.channels.size(); k++)
            if (t.channels[k] == g.channels[c])
                pairs.push_back({c, int(k)});
    const int n = int(pairs.size());
    const int cols = std::min(2, std::max(1, n)), rows = (n + cols - 1) / cols;
    const bool one_d = g.nf() == 1 || g.nz() == 1;
    FigureSpec f;
    f.key = "table-surfaces";
    f.title = "The table's surfaces, per channel, with the leave-one-out errors at the nodes";
    f.width = 960;
    f.height = 40 + rows * 320;
    std::ostringstream s;
    s << "set multiplot layout " << rows << "," << cols << " title "
      << quote(one_d ? "Table channels along the calibrated axis: curve = table, points = calibrated nodes, labels = leave-one-out error"
                     : "Table channels over zoom and focus: colour = table, + = calibrated nodes, labels = leave-one-out error")
      << "\n";
    table::BuildOptions opt;
    for (int k = 0; k < n; k++) {
        const size_t c = pairs[size_t(k)].first;
        const int tc = pairs[size_t(k)].second;
        // The leave-one-out error of every interior node, along zoom and along focus (the table
        // builder's choice of space and scheme; the larger of the two where both apply).
        std::vector<double> loo(g.nz() * g.nf(), NAN);
        const table::ChannelChoice ch = table::choose(g, c, opt);
        const std::vector<double> ez =
            table::leave_one_out_errors(g, c, table::Axis::zoom, ch.space, ch.zoom.scheme);
        const std::vector<double> ef =
            table::leave_one_out_errors(g, c, table::Axis::focus, ch.space, ch.focus.scheme);
        size_t e = 0;
        for (size_t i = 1; i + 1 < g.nz(); i++)
            for (size_t j = 0; j < g.nf(); j++, e++)
                if (e < ez.size())
                    loo[g.node(i, j)] = ez[e];
        e = 0;
        for (size_t j = 1; j + 1 < g.nf(); j++)
            for (size_t i = 0; i < g.nz(); i++, e++)
                if (e < ef.size())
                    loo[g.node(i, j)] = std::isfinite(loo[g.node(i, j)]) ? std::max(loo[g.node(i, j)], ef[e]) : ef[e];
        std::vector<std::vector<double>> nodes;
        for (size_t i = 0; i < g.nz(); i++)
            for (size_t j = 0; j < g.nf(); j++) {
                // Label positions: below the top row of nodes, above the others (inside the frame).
                const double fr = g.focus.back() - g.focus.front();
                const double ly = g.focus[j] + (j + 1 == g.nf() && g.nf() > 1 ? -0.09 : 0.09) * fr;
                nodes.push_back({g.zoom[i], g.focus[j], g.values[c][g.node(i, j)], 100 * loo[g.node(i, j)], ly});
            }
        const std::string tag = std::to_string(k);
        // A grid with no interior node (2 settings on an axis) has no leave-one-out error to
        // label; gnuplot refuses a labels plot whose every point is NaN.
        bool any_loo = false;
        for (const auto &nd : nodes)
            any_loo = any_loo || std::isfinite(nd[3]);
        s << panel_reset() << "set title "
          << quote(channel_label(g.channels[c]) + (ch.relative ? "" : ", LOO relative to its largest |value|")) << "\n";
        s << datablock("$n" + tag, nodes) << "set style textbox opaque noborder\n";
        if (one_d) {
            const bool along_zoom = g.nf() == 1;
            const std::vector<double> &ax = along_zoom ? g.zoom : g.focus;
            std::vector<std::vector<double>> curve;
            double lo = INFINITY, hi = -INFINITY;
            for (int q = 0; q <= 200; q++) {
                const double a = ax.front() + (ax.back() - ax.front()) * q / 200;
                const double v = along_zoom ? table_value(t, tc, a, g.focus[0]) : table_value(t, tc, g.zoom[0], a);
                curve.push_back({a, v});
                if (std::isfinite(v)) {
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            }
            for (const auto &nd : nodes) {
                lo = std::min(lo, nd[2]);
                hi = std::max(hi, nd[2]);
            }
            const double pad = 0.12 * std::max(hi - lo, 1e-12 * std::max(1.0, std::fabs(hi)));
            s << datablock("$c" + tag, curve);
            s << axis("x", ax.front(), ax.back(), along_zoom ? "zoom (motor units)" : "focus (motor units)", 4)
              << axis("y", lo - pad, hi + pad, channel_label(g.channels[c]), 5);
            const int col = along_zoom ? 1 : 2;
            s << "plot $c" << tag << " using 1:2 with lines lt 1 notitle, $n" << tag << " using " << col
              << ":3 with points lt 2 pt 7 ps 1.0 notitle";
            if (any_loo)
                s << ", $n" << tag << " using " << col
                  << ":3:($4 == $4 ? sprintf('%.3g %%', $4) : '') with labels boxed offset 0,1.1 font ',10' notitle";
            s << "\n";
        } else {
            std::vector<std::vector<double>> grid;
            double lo = INFINITY, hi = -INFINITY;
            const int nz = 60, nf = 30;
            for (int j = 0; j <= nf; j++) {
                const double fo = g.focus.front() + (g.focus.back() - g.focus.front()) * j / nf;
                for (int i = 0; i <= nz; i++) {
                    const double z = g.zoom.front() + (g.zoom.back() - g.zoom.front()) * i / nz;
                    const double v = table_value(t, tc, z, fo);
                    if (std::isfinite(v)) {
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                    }
                    grid.push_back({z, fo, v});
                }
            }
            if (!std::isfinite(lo)) {
                lo = 0;
                hi = 1;
            }
            const Ticks tcb = nice_ticks(lo, hi, 4);
            const double zpad = 0.05 * (g.zoom.back() - g.zoom.front()), fpad = 0.1 * (g.focus.back() - g.focus.front());
            s << "unset grid\nset lmargin 11\nset rmargin 13\n";
            s << axis("x", g.zoom.front(), g.zoom.back(), "zoom (motor units)", 5)
              << axis("y", g.focus.front(), g.focus.back(), "focus (motor units)", 4)
              << axis_ticks("cb", tcb, "") << "unset cblabel\n";
            s << "set xrange [" << num(g.zoom.front() - zpad) << ":" << num(g.zoom.back() + zpad) << "]\n";
            s << "set yrange [" << num(g.focus.front() - fpad) << ":" << num(g.focus.back() + fpad) << "]\n";
            s << "set palette defined (0 '#f7fbff', 1 '#c6dbef', 2 '#6baed6', 3 '#2171b5', 4 '#08306b')\n";
            s << datablock("$s" + tag, grid);
            s << "plot $s" << tag << " using 1:2:3 with image notitle, $n" << tag
              << " using 1:2 with points pt 1 ps 1.6 lw 2 lc rgb '#D55E00' notitle";
            if (any_loo)
                s << ", $n" << tag
                  << " using 1:5:($4 == $4 ? sprintf('%.3g %%', $4) : '') with labels boxed font ',10' "
                     "tc rgb '#000000' notitle";
            s << "\n";
        }
    }
    s << "unset multiplot\n";
    f.body = s.str();
    f.caption = "Each channel of the table as the runtime reads it (lib's zc_table_eval over the whole grid), with "
                "the calibrated settings marked. The label at an interior node is its leave-one-out error: the "
                "node removed and read back from the others with the builder's choice of space and scheme, in "
                "percent of the value (or of the channel's largest magnitude where it changes sign). Nodes on "
                "the border have no label: they cannot be left out.";
    return f;
}

FigureSpec principal_point_figure(const adjust::PrincipalPoint &fit, const adjust::Problem &prob,
                                  const PrincipalPointResult *pp, double W, double H)
{
    Eigen::Vector2d c = fit.xy;
    Eigen::Matrix2d C = fit.covariance;
    if (pp) {
        c = {pp->x0, pp->y0};
        if (pp->covariance.allFinite())
            C = pp->covariance;
    }
    // The error ellipse: 1 sigma and 3 sigma (the 98.9 % region of a 2-D normal law).
    // (linalg::symmetric_eigen: the decomposition compiled once, in linalg/dense.cpp.)
    Eigen::VectorXd values;
    Eigen::MatrixXd vectors;
    linalg::symmetric_eigen(C, &values, &vectors);
    const Eigen::Vector2d ev = Eigen::Vector2d(values).cwiseMax(0);
    const Eigen::Matrix2d V = vectors;
    auto ellipse = [&](double k) {
        std::vector<std::vector<double>> e;
        for (int q = 0; q <= 96; q++) {
            const double t = 2 * kPi * q / 96;
            const Eigen::Vector2d p = c + V * Eigen::Vector2d(k * std::sqrt(ev(0)) * std::cos(t), k * std::sqrt(ev(1)) * std::sin(t));
            e.push_back({p(0), p(1)});
        }
        return e;
    };
    std::vector<std::vector<double>> tracks, lines_full, lines_zoom;
    std::set<std::string> used;
    for (const auto &l : fit.lines)
        used.insert(l.point);
    for (size_t j = 0; j < prob.images.size(); j++)
        for (const auto &pt : prob.images[j].points)
            if (used.count(pt.point))
                tracks.push_back({pt.x(0), pt.x(1), double(j)});
    if (!(W > 0) || !(H > 0)) {
        for (const auto &t : tracks) {
            W = std::max(W, t[0] + 1);
            H = std::max(H, t[1] + 1);
        }
    }
    double h = std::max({3.5 * std::sqrt(ev.maxCoeff()), 3 * fit.sigma0, 1e-3});
    h = nice_ticks(-h, h, 4).hi;
    for (const auto &l : fit.lines) {
        const Eigen::Vector2d dir(-l.normal(1), l.normal(0));
        // From the track's far end through the centroid to past the principal point.
        double tmin = INFINITY, tmax = -INFINITY;
        for (const auto &im : prob.images)
            for (const auto &pt : im.points)
                if (pt.point == l.point) {
                    const double t = dir.dot(pt.x - l.centroid);
                    tmin = std::min(tmin, t);
                    tmax = std::max(tmax, t);
                }
        const double tc = dir.dot(c - l.centroid);
        const double a = std::min({tmin, tmax, tc}) - 0, b = std::max({tmin, tmax, tc});
        const Eigen::Vector2d p = l.centroid + a * dir, q = l.centroid + b * dir;
        lines_full.push_back({p(0), p(1), q(0) - p(0), q(1) - p(1)});
        const Eigen::Vector2d foot = l.centroid + tc * dir;
        const Eigen::Vector2d p2 = foot - 3 * h * dir, q2 = foot + 3 * h * dir;
        lines_zoom.push_back({p2(0), p2(1), q2(0) - p2(0), q2(1) - p2(1)});
    }
    FigureSpec f;
    f.key = "principal-point";
    f.title = "Principal point by zooming";
    f.width = 960;
    f.height = 480;
    std::ostringstream s;
    const std::string data = datablock("$tr", tracks) + datablock("$lf", lines_full) + datablock("$lz", lines_zoom) +
                             datablock("$e1", ellipse(1)) + datablock("$e3", ellipse(3)) +
                             datablock("$pp", {{c(0), c(1)}});
    s << "set multiplot layout 1,2 title " << quote("Principal point by zooming: x0 = " + fmt("%.3f", c(0)) + ", y0 = " + fmt("%.3f", c(1)) + " px, from " + std::to_string(fit.lines.size()) + " point tracks over " + std::to_string(prob.images.size()) + " zoom steps") << "\n";
    s << panel_reset() << "" << data << image_axes(W, H, 0);
    s << "set title 'the tracks and their lines over the image'\n";
    s << "set key outside bottom center horizontal samplen 2 spacing 1 font ',11'\n";
    s << "set palette defined (0 '#9ecae1', 1 '#08306b')\nunset colorbox\n";
    s << "plot $lf using 1:2:3:4 with vectors nohead lc rgb '#999999' lw 0.8 dt 1 title 'fitted lines', "
      << "$tr using 1:2:3 with points pt 7 ps 0.35 lc palette title 'points (dark: later steps)', "
      << "$pp using 1:2 with points pt 3 ps 2.5 lw 2 lc rgb '#D55E00' title 'principal point'\n";
    s << panel_reset() << "" << data << "set size ratio -1\n";
    s << axis("x", c(0) - h, c(0) + h, "x (px)", 4) << axis("y", c(1) - h, c(1) + h, "y (px)", 4);
    s << "set title " << quote("around the principal point (±" + short_num(h) + " px)") << "\n";
    s << "set key outside right center vertical Left reverse samplen 2 font ',11'\n";
    s << "plot $lz using 1:2:3:4 with vectors nohead lc rgb '#bbbbbb' lw 0.8 dt 1 title 'lines', "
      << "$pp using 1:2 with points pt 1 ps 1.5 lw 1.5 lc rgb '#000000' title 'x0, y0', "
      << "$e1 using 1:2 with lines lt 1 lw 2.5 title '1 σ ellipse', $e3 using 1:2 with lines lt 2 lw 2.5 title '3 σ ellipse'\n";
    s << "unset multiplot\n";
    f.body = s.str();
    f.caption = "Zooming moves every image point along a line through the principal point. Left: each control "
                "point's positions over the zoom sequence with its fitted line. Right: the lines where they meet, "
                "with the error ellipse of the intersection (1 and 3 sigma" +
                std::string(pp ? ", from the principal-point YAML" : "") +
                "). Lines that do not meet in one point mean the optical axis moved while zooming.";
    return f;
}

} // namespace

double nice_below(double v)
{
    if (!(v > 0) || !std::isfinite(v))
        return 1;
    const double p = std::pow(10.0, std::floor(std::log10(v) + 1e-12));
    const double m = v / p;
    return (m >= 5 - 1e-9 ? 5 : m >= 2 - 1e-9 ? 2 : 1) * p;
}

std::string base_name(const std::string &path)
{
    const size_t k = path.find_last_of('/');
    return k == std::string::npos ? path : path.substr(k + 1);
}

std::vector<FigureSpec> setting_figures(const Result &r, const std::vector<Observation> *obs,
                                        std::vector<std::string> *notes)
{
    std::vector<FigureSpec> out;
    if (!r.has_residuals || r.residuals.empty())
        notes->push_back(r.path + " has no residuals: no residual vectors and no residual distribution.");
    else if (!obs)
        notes->push_back("no observations (--observations OBS.csv): the residual vectors need the observed "
                         "positions, so they are not drawn.");
    else
        out.push_back(residual_vectors(r, *obs));
    bool rms = false;
    for (const auto &im : r.images)
        rms = rms || std::isfinite(im.rms);
    if (rms)
        out.push_back(rms_per_image(r));
    else
        notes->push_back(r.path + " has no per-image rms: no rms bars.");
    if (r.has_residuals && !r.residuals.empty())
        out.push_back(residual_distribution(r));
    if (distortion_estimated(r)) {
        out.push_back(distortion_maps(r, false));
        out.push_back(distortion_maps(r, true));
        out.push_back(radial_profile(r));
    } else
        notes->push_back("the result has no distortion (a1..a3, p1..p3 all zero): no distortion maps.");
    int free_intrinsics = 0;
    for (const auto &p : r.parameters)
        free_intrinsics += p.find('[') == std::string::npos;
    if (r.correlation.size() > 0 && free_intrinsics >= 2)
        out.push_back(correlation_map(r));
    else
        notes->push_back(r.path + " has no correlation matrix over two or more free intrinsics: no correlation map.");
    if (!r.sigma.empty())
        out.push_back(sigma_bars(r));
    else
        notes->push_back(r.path + " has no intrinsics_sigma: no sigma bars.");
    bool any_pose = false;
    for (const auto &im : r.images)
        any_pose = any_pose || im.has_pose;
    if (any_pose)
        out.push_back(poses(r, obs));
    else
        notes->push_back(r.path + " has no poses: no camera positions.");
    return out;
}

std::vector<FigureSpec> zoom_figures(const ZoomInputs &in, std::vector<std::string> *notes)
{
    std::vector<FigureSpec> out;
    if (in.grid) {
        const table::Grid &g = *in.grid;
        std::vector<size_t> intr, dist;
        for (size_t c = 0; c < g.channels.size(); c++)
            (is_intrinsic_channel(g.channels[c]) ? intr : dist).push_back(c);
        if (g.nz() < 2)
            notes->push_back(g.source + " has a single zoom setting: nothing to plot against zoom.");
        else {
            if (!intr.empty()) {
                FigureSpec f = against_zoom(g, intr, "intrinsics-vs-zoom", "fx, fy, x0, y0 against zoom");
                f.caption = "The calibrated focal lengths and principal point at every setting of the grid, against "
                            "the zoom motor position, one line per focus position, with +-1 sigma bars where GRID.csv "
                            "has them. A constant x0, y0 was held fixed (principal point by zooming).";
                out.push_back(f);
            }
            if (!dist.empty()) {
                FigureSpec f = against_zoom(g, dist, "distortion-vs-zoom", "The other channels against zoom");
                f.caption = "The distortion terms (and any other channel of GRID.csv) at every calibrated setting, "
                            "against zoom, one line per focus position, with +-1 sigma bars where given.";
                out.push_back(f);
            }
        }
        if (in.table) {
            if (g.nz() * g.nf() >= 2) {
                // The table holds OpenCV's terms in pixel units (table/opencv_channels.h): the
                // grid's nodes are compared in the same units, under the table's names.
                table::Grid gp = g;
                table::opencv_channels_to_pixels(gp);
                out.push_back(table_surfaces(gp, *in.table));
            }
        } else
            notes->push_back("no table (--table LENS.zct): no table surfaces.");
    } else
        notes->push_back("no grid (--grid GRID.csv): nothing against zoom, no table surfaces.");
    if (in.zoom_observations) {
        const adjust::Problem prob =
            adjust::problem_from_observations(*in.zoom_observations, in.zoom_observations_path, 200);
        const adjust::PrincipalPoint fit = adjust::principal_point_by_zooming(prob, 5.0);
        out.push_back(principal_point_figure(fit, prob, in.pp, in.width, in.height));
    } else
        notes->push_back(std::string(in.pp ? "the principal point is in the header, but " : "") +
                         "no zoom sequence (--zoom-observations ZOOM.csv): no principal-point figure.");
    return out;
}

} // namespace zc::report
