#include "table/builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <cstring>
#include <stdexcept>

#include "cli/command.h"
#include "zoomcal/zoomcal.h"

namespace zc::table {



const char *space_name(Space s) { return s == Space::log ? "log" : "value"; }

const char *abscissa_name(Abscissa a)
{
    return a == Abscissa::inverse ? "1/zoom" : a == Abscissa::log ? "log zoom" : "zoom";
}

double abscissa_of(Abscissa a, double zoom)
{
    return a == Abscissa::inverse ? -1 / zoom : a == Abscissa::log ? std::log(zoom) : zoom;
}

double abscissa_slope(Abscissa a, double zoom)
{
    return a == Abscissa::inverse ? 1 / (zoom * zoom) : a == Abscissa::log ? 1 / zoom : 1;
}

ErrorStats error_stats(std::vector<double> e)
{
    ErrorStats s;
    s.n = e.size();
    if (e.empty())
        return s;
    std::sort(e.begin(), e.end());
    const size_t n = e.size();
    s.median = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
    s.max = e.back();
    double sq = 0;
    for (double v : e)
        sq += v * v;
    s.mse = sq / double(n);
    s.rms = std::sqrt(s.mse);
    if (n > 1) {
        double var = 0;
        for (double v : e)
            var += (v * v - s.mse) * (v * v - s.mse);
        s.mse_se = std::sqrt(var / double(n - 1) / double(n));
    }
    return s;
}

static bool all_positive(const std::vector<double> &v)
{
    return std::all_of(v.begin(), v.end(), [](double x) { return x > 0; });
}

// Values of `g` along one grid line: the zoom column at focus index `line` or the focus row
// at zoom index `line`.
static std::vector<double> along(const Grid &grid, const std::vector<double> &g, Axis axis,
                                 size_t line)
{
    std::vector<double> out;
    if (axis == Axis::zoom)
        for (size_t i = 0; i < grid.nz(); i++)
            out.push_back(g[grid.node(i, line)]);
    else
        for (size_t j = 0; j < grid.nf(); j++)
            out.push_back(g[grid.node(line, j)]);
    return out;
}

// Reads every interior node of every line along `axis` back from the line without it.
// `forward` maps a value into the interpolation space, `inverse` back; `predict` interpolates
// (x, y) at t. Errors as ErrorStats says.
static std::vector<double>
loo_along(const Grid &grid, size_t channel, Axis axis, Abscissa abscissa,
          const std::function<double(double)> &forward,
          const std::function<double(double)> &inverse,
          const std::function<double(const std::vector<double> &, const std::vector<double> &,
                                     double)> &predict)
{
    const std::vector<double> &v = grid.values[channel];
    std::vector<double> x = axis == Axis::zoom ? grid.zoom : grid.focus;
    if (axis == Axis::zoom)
        for (double &z : x)
            z = abscissa_of(abscissa, z);
    const size_t lines = axis == Axis::zoom ? grid.nf() : grid.nz();
    const bool relative = all_positive(v);
    double scale = 0;
    for (double a : v)
        scale = std::max(scale, std::fabs(a));
    if (scale == 0)
        scale = 1;
    std::vector<double> g(v.size()), errors;
    std::transform(v.begin(), v.end(), g.begin(), forward);
    for (size_t k = 1; k + 1 < x.size(); k++)
        for (size_t line = 0; line < lines; line++) {
            std::vector<double> xs = x, ys = along(grid, g, axis, line);
            const double truth = along(grid, v, axis, line)[k];
            xs.erase(xs.begin() + long(k));
            ys.erase(ys.begin() + long(k));
            const double est = inverse(predict(xs, ys, x[k]));
            errors.push_back(std::fabs(est - truth) / (relative ? std::fabs(truth) : scale));
        }
    return errors;
}

// One leave-one-out removal: |error| in the channel's units, the width H of the gap it left
// (in the abscissa) and the removed node's place s in it (0 < s < 1).
struct Removal {
    double error, gap, s;
};

static std::vector<Removal> removals(const Grid &grid, size_t channel, Axis axis, Space space,
                                     Scheme scheme, Abscissa abscissa)
{
    const std::vector<double> &v = grid.values[channel];
    std::vector<double> x = axis == Axis::zoom ? grid.zoom : grid.focus;
    if (axis == Axis::zoom)
        for (double &z : x)
            z = abscissa_of(abscissa, z);
    const size_t lines = axis == Axis::zoom ? grid.nf() : grid.nz();
    std::vector<double> g(v);
    if (space == Space::log)
        for (double &a : g)
            a = std::log(a);
    std::vector<Removal> out;
    for (size_t k = 1; k + 1 < x.size(); k++)
        for (size_t line = 0; line < lines; line++) {
            std::vector<double> xs = x, ys = along(grid, g, axis, line);
            const double truth = along(grid, v, axis, line)[k];
            xs.erase(xs.begin() + long(k));
            ys.erase(ys.begin() + long(k));
            double est = hermite_at(xs, ys, node_slopes(scheme, xs, ys), x[k]);
            if (space == Space::log)
                est = std::exp(est);
            out.push_back({std::fabs(est - truth), x[k + 1] - x[k - 1],
                           (x[k] - x[k - 1]) / (x[k + 1] - x[k - 1])});
        }
    return out;
}

// The amplitude A of the interpolation-error model (builder.h) from the removals.
static double error_amplitude(const std::vector<Removal> &r)
{
    std::vector<double> a;
    for (const Removal &m : r)
        a.push_back(m.error / (std::pow(m.gap, kErrorExponent) * 4 * m.s * (1 - m.s)));
    if (a.empty())
        return 0;
    std::sort(a.begin(), a.end());
    const size_t n = a.size();
    return kErrorScale * (n % 2 ? a[n / 2] : 0.5 * (a[n / 2 - 1] + a[n / 2]));
}

static double identity(double x) { return x; }
static double log_of(double x) { return std::log(x); }
static double exp_of(double x) { return std::exp(x); }

std::vector<double> leave_one_out_errors(const Grid &grid, size_t channel, Axis axis, Space space,
                                         Scheme scheme, Abscissa abscissa)
{
    auto hermite = [scheme](const std::vector<double> &x, const std::vector<double> &y, double t) {
        return hermite_at(x, y, node_slopes(scheme, x, y), t);
    };
    if (space == Space::log)
        return loo_along(grid, channel, axis, abscissa, log_of, exp_of, hermite);
    return loo_along(grid, channel, axis, abscissa, identity, identity, hermite);
}

std::vector<double> leave_one_out_errors_linear(const Grid &grid, size_t channel, Axis axis)
{
    return loo_along(grid, channel, axis, Abscissa::zoom, identity, identity, linear_at);
}

// First non-positive node of a channel, as an InputError for a forced log space.
[[noreturn]] static void refuse_log(const Grid &grid, size_t channel)
{
    const std::vector<double> &v = grid.values[channel];
    const size_t n = size_t(std::find_if(v.begin(), v.end(), [](double x) { return !(x > 0); }) -
                            v.begin());
    std::ostringstream s;
    s.precision(15);
    s << grid.source << ":" << grid.line[n] << ": column " << grid.value_column[channel] << " ("
      << grid.channels[channel] << "): value " << v[n]
      << " is not > 0, so this channel cannot be interpolated in the log space";
    throw InputError(s.str());
}

// One-standard-error rule (builder.h): the first scheme within one standard error of the best
// mean squared error.
static AxisChoice choose_axis(const Grid &grid, size_t channel, Axis axis, Space space,
                              const std::vector<Scheme> &schemes, Abscissa abscissa)
{
    AxisChoice c;
    size_t best = 0;
    for (Scheme s : schemes) {
        c.candidates.emplace_back(
            s, error_stats(leave_one_out_errors(grid, channel, axis, space, s, abscissa)));
        if (c.candidates.back().second.mse < c.candidates[best].second.mse)
            best = c.candidates.size() - 1;
    }
    // Errors below 1e-12 (relative) are rounding: every scheme that gets there is exact.
    const double limit =
        std::max(c.candidates[best].second.mse + c.candidates[best].second.mse_se, 1e-24);
    for (const auto &[s, st] : c.candidates)
        if (st.mse <= limit) {
            c.scheme = s;
            c.loo = st;
            break;
        }
    return c;
}

ChannelChoice choose(const Grid &grid, size_t channel, const BuildOptions &options)
{
    const bool positive = all_positive(grid.values[channel]);
    std::vector<Space> spaces;
    if (options.space) {
        if (*options.space == Space::log && !positive)
            refuse_log(grid, channel);
        spaces = {*options.space};
    } else {
        spaces = {Space::value};
        if (positive)
            spaces.push_back(Space::log);
    }
    const std::vector<Scheme> schemes =
        options.scheme ? std::vector<Scheme>{*options.scheme} : all_schemes();
    std::vector<Abscissa> abscissas = {Abscissa::zoom};
    const bool focal = options.zoom_is_focal && grid.zoom.front() > 0;
    if (options.abscissa) {
        if (*options.abscissa != Abscissa::zoom && !focal)
            throw InputError(grid.source + ": the " + abscissa_name(*options.abscissa) +
                             " abscissa needs a zoom axis of focal lengths, all > 0");
        abscissas = {*options.abscissa};
    } else if (focal && grid.nz() >= 3) {
        abscissas = {Abscissa::zoom, Abscissa::inverse, Abscissa::log};
    }
    ChannelChoice best;
    double best_score = 0;
    bool first = true;
    std::vector<std::pair<Space, double>> space_scores;
    std::vector<std::pair<Abscissa, double>> abscissa_scores;
    for (Abscissa ab : abscissas) {
        double ab_best = 0;
        for (size_t k = 0; k < spaces.size(); k++) {
            ChannelChoice c;
            c.space = spaces[k];
            c.abscissa = ab;
            c.zoom = choose_axis(grid, channel, Axis::zoom, c.space,
                                 options.zoom_scheme ? std::vector<Scheme>{*options.zoom_scheme}
                                                     : schemes,
                                 ab);
            c.focus = choose_axis(grid, channel, Axis::focus, c.space, schemes, ab);
            const double score = c.zoom.loo.rms + c.focus.loo.rms;
            if (ab == abscissas.front())
                space_scores.emplace_back(c.space, score);
            if (k == 0 || score < ab_best)
                ab_best = score;
            if (first || score < best_score) {
                best = c;
                best_score = score;
                first = false;
            }
        }
        abscissa_scores.emplace_back(ab, ab_best);
    }
    best.space_scores = space_scores;
    if (abscissas.size() > 1)
        best.abscissa_scores = abscissa_scores;
    best.relative = positive;
    best.linear_zoom = error_stats(leave_one_out_errors_linear(grid, channel, Axis::zoom));
    best.linear_focus = error_stats(leave_one_out_errors_linear(grid, channel, Axis::focus));
    return best;
}

std::vector<double> node_data(const std::vector<double> &zoom, const std::vector<double> &focus,
                              const std::vector<double> &g, Scheme zoom_scheme,
                              Scheme focus_scheme)
{
    const size_t nz = zoom.size(), nf = focus.size();
    std::vector<double> out(nz * nf * ZC_TABLE_NODE_WORDS), gf(nz * nf);
    for (size_t i = 0; i < nz; i++) { // dg/dfocus along each zoom row
        const std::vector<double> row(g.begin() + long(i * nf), g.begin() + long((i + 1) * nf));
        const std::vector<double> d = node_slopes(focus_scheme, focus, row);
        std::copy(d.begin(), d.end(), gf.begin() + long(i * nf));
    }
    for (size_t j = 0; j < nf; j++) { // dg/dzoom and d2g/dzoom dfocus along each focus column
        std::vector<double> col(nz), colf(nz);
        for (size_t i = 0; i < nz; i++) {
            col[i] = g[i * nf + j];
            colf[i] = gf[i * nf + j];
        }
        const std::vector<double> dz = node_slopes(zoom_scheme, zoom, col);
        const std::vector<double> dzf = node_slopes(zoom_scheme, zoom, colf);
        for (size_t i = 0; i < nz; i++) {
            double *n = &out[(i * nf + j) * ZC_TABLE_NODE_WORDS];
            n[0] = col[i];
            n[1] = dz[i];
            n[2] = colf[i];
            n[3] = dzf[i];
        }
    }
    return out;
}

static std::string pct(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.2f%%", 100 * v);
    return b;
}

static std::string stats_text(const ErrorStats &s)
{
    if (s.n == 0)
        return "n/a (fewer than 3 nodes)";
    return pct(s.median) + " / " + pct(s.max) + " (n " + std::to_string(s.n) + ")";
}

static void describe_axis(std::ostringstream &o, const char *label, const AxisChoice &a,
                          const ErrorStats &linear)
{
    o << "  " << label << ": " << scheme_name(a.scheme) << " " << stats_text(a.loo);
    if (a.loo.n) {
        o << "; tried";
        for (const auto &[s, st] : a.candidates)
            o << " " << scheme_name(s) << " " << pct(st.median) << "/" << pct(st.max);
        o << "; bilinear on values " << pct(linear.median) << "/" << pct(linear.max);
    }
    o << "\n";
}

static std::string provenance_text(const Grid &grid, const BuildOptions &opt,
                                   const std::vector<BuiltChannel> &channels, size_t stored_nz)
{
    std::ostringstream o;
    o.precision(10);
    o << "zoomcal " << ZOOMCAL_VERSION_STRING << " table build, format v" << ZC_TABLE_VERSION
      << "\n";
    if (!opt.date.empty())
        o << "date: " << opt.date << "\n";
    o << "input: " << (opt.input_description.empty() ? grid.source : opt.input_description)
      << "\n";
    o << "grid: " << grid.nz() << " zoom (" << grid.zoom.front() << " .. " << grid.zoom.back()
      << ") x " << grid.nf() << " focus (" << grid.focus.front() << " .. " << grid.focus.back()
      << "), " << channels.size() << " channel(s); r0 " << opt.r0 << " px; image "
      << opt.image_width << " x " << opt.image_height << " px\n";
    if (opt.zoom_is_focal)
        o << "zoom axis: focal length; each channel's default: value space, over 1/zoom, "
             "damped scheme along zoom, unless its free choice has a leave-one-out score below "
          << kFocalSwitch << " times the default's\n";
    if (stored_nz != grid.nz())
        o << "stored axes: the calibrated nodes and inserted ones (" << stored_nz << " zoom nodes"
          << (opt.zoom_is_focal ? ", neighbour ratio <= 1.1" : "")
          << "; cell midpoints along focus), their values and slopes from each channel's "
             "interpolant (over its abscissa along zoom), so lookups are those of the "
             "calibrated grid\n";
    o << "interpolation error (zc_table_interp_error): A h^" << kErrorExponent
      << " 4 s (1 - s) per axis in a calibrated cell of width h (in the abscissa), A " << kErrorScale
      << " times the median over the leave-one-out removals; root sum of squares of both axes\n";
    o << "leave-one-out: every interior zoom row (focus column) removed, rebuilt from the rest "
         "and read back; median / max error, relative to the value (or to the channel's "
         "largest magnitude where marked); scheme: the simplest within one standard error of "
         "the best mean squared error; space: the smaller sum of both axes' RMS\n";
    for (const BuiltChannel &c : channels) {
        o << c.name << ": space " << space_name(c.choice.space);
        if (!c.choice.abscissa_scores.empty() || c.choice.abscissa != Abscissa::zoom) {
            o << ", over " << abscissa_name(c.choice.abscissa) << " (scores";
            for (const auto &[a, score] : c.choice.abscissa_scores)
                o << " " << abscissa_name(a) << " " << pct(score);
            o << ")";
        }
        o << ", zoom "
          << scheme_name(c.choice.zoom.scheme) << ", focus " << scheme_name(c.choice.focus.scheme)
          << (c.choice.relative ? "" : " (errors relative to max |value|)") << "; space scores";
        for (const auto &[s, score] : c.choice.space_scores)
            o << " " << space_name(s) << " " << pct(score);
        o << "\n";
        o << "  interpolation error amplitude A: zoom " << c.amplitude_zoom << ", focus "
          << c.amplitude_focus << " (channel units)\n";
        describe_axis(o, "zoom rows", c.choice.zoom, c.choice.linear_zoom);
        describe_axis(o, "focus columns", c.choice.focus, c.choice.linear_focus);
    }
    return o.str();
}

// fx and fy are focal lengths in pixels: every node must be > 0 (zc_table_lookup and lib's
// zc_table_eval refuse anything else).
static void check_focal_lengths(const Grid &grid)
{
    for (size_t k = 0; k < grid.channels.size(); k++) {
        if (grid.channels[k] != "fx" && grid.channels[k] != "fy")
            continue;
        for (size_t n = 0; n < grid.values[k].size(); n++)
            if (!(grid.values[k][n] > 0)) {
                std::ostringstream s;
                s.precision(15);
                s << grid.source << ":" << grid.line[n] << ": column " << grid.value_column[k]
                  << " (" << grid.channels[k] << "): value " << grid.values[k][n]
                  << " is not > 0 (a focal length in pixels)";
                throw InputError(s.str());
            }
    }
}

// Between nodes a value-space fx or fy could still dip to <= 0 (an overshoot): the encoded
// table is evaluated on a 9 x 9 sample of every cell and refused if it does.
static void check_focal_lengths_between_nodes(const Grid &grid, const std::vector<uint8_t> &image)
{
    std::vector<double> aligned(image.size() / sizeof(double) + 1);
    std::copy(image.begin(), image.end(), reinterpret_cast<uint8_t *>(aligned.data()));
    zc_table t;
    if (zc_table_open(&t, aligned.data(), image.size()) != ZC_OK)
        return; // encode already validated it
    auto sample = [](const std::vector<double> &x, size_t i, int s) {
        return x.size() == 1 ? x[0] : x[i] + (x[i + 1] - x[i]) * s / 8.0;
    };
    for (const char *name : {"fx", "fy"}) {
        int c;
        if (zc_table_channel(&t, name, &c) != ZC_OK)
            continue;
        for (size_t i = 0; i + 1 < std::max<size_t>(grid.nz(), 2); i++)
            for (size_t j = 0; j + 1 < std::max<size_t>(grid.nf(), 2); j++)
                for (int a = 0; a <= 8; a++)
                    for (int b = 0; b <= 8; b++) {
                        const double z = sample(grid.zoom, i, a), f = sample(grid.focus, j, b);
                        zc_real v;
                        if (zc_table_eval(&t, c, zc_real(z), zc_real(f), &v) < 0) {
                            std::ostringstream s;
                            s.precision(10);
                            s << grid.source << ": channel " << name
                              << " interpolates to a value <= 0 at zoom " << z << ", focus " << f
                              << " (between the nodes of lines " << grid.line[grid.node(i, j)]
                              << " and "
                              << grid.line[grid.node(std::min(i + 1, grid.nz() - 1),
                                                     std::min(j + 1, grid.nf() - 1))]
                              << "); build it with --space log";
                            throw InputError(s.str());
                        }
                    }
    }
}

// Value and derivative at t of the cubic Hermite on [x0, x1] with values y0, y1, slopes d0, d1.
static void hermite_value_slope(double x0, double x1, double y0, double y1, double d0, double d1,
                                double t, double *y, double *dy)
{
    const double h = x1 - x0, s = (t - x0) / h, s2 = s * s, s3 = s2 * s;
    *y = (2 * s3 - 3 * s2 + 1) * y0 + (3 * s2 - 2 * s3) * y1 + h * (s3 - 2 * s2 + s) * d0 +
         h * (s3 - s2) * d1;
    *dy = 6 * (s2 - s) * (y0 - y1) / h + (3 * s2 - 4 * s + 1) * d0 + (3 * s2 - 2 * s) * d1;
}

// The stored zoom axis: the calibrated nodes, and when `refine`, inserted ones so that no two
// neighbours differ by more than the ratio kRefineRatio (all zoom > 0 then).
static std::vector<double> stored_axis(const std::vector<double> &zoom, bool refine)
{
    if (zoom.size() < 2)
        return zoom;
    std::vector<double> z;
    for (size_t i = 0; i + 1 < zoom.size(); i++) {
        const double pieces =
            refine ? std::max(2.0, std::ceil(std::log(zoom[i + 1] / zoom[i]) /
                                                 std::log(kRefineRatio) -
                                             1e-9))
                   : 2.0;
        for (int p = 0; p < int(pieces); p++)
            z.push_back(p == 0      ? zoom[i]
                        : refine ? zoom[i] * std::pow(zoom[i + 1] / zoom[i], p / pieces) // geometric
                                 : zoom[i] + (zoom[i + 1] - zoom[i]) * p / pieces);
    }
    z.push_back(zoom.back());
    return z;
}

// Cell of the calibrated axis that holds stored node z (the last cell for the last node).
static size_t calibrated_cell(const std::vector<double> &zoom, double z)
{
    if (zoom.size() < 2)
        return 0;
    size_t i = size_t(std::upper_bound(zoom.begin(), zoom.end(), z) - zoom.begin());
    i = i == 0 ? 0 : i - 1;
    return std::min(i, zoom.size() - 2);
}

// Node data over (u = abscissa(zoom), focus) resampled onto the stored axis: along u each
// focus column is a Hermite cubic of words (g, dg/du) and of (dg/df, d2g/du df); its value and
// slope at every stored node, the slope turned into d/dzoom. At calibrated nodes the values
// are the calibrated ones exactly; with the zoom abscissa this is an exact subdivision.
static std::vector<double> resample_nodes(const std::vector<double> &zoom, Abscissa ab,
                                          const std::vector<double> &nodes_u, size_t nf,
                                          const std::vector<double> &stored)
{
    if (stored == zoom && (ab == Abscissa::zoom || zoom.size() < 2))
        return nodes_u;
    const size_t W = ZC_TABLE_NODE_WORDS;
    std::vector<double> out(stored.size() * nf * W);
    for (size_t k = 0; k < stored.size(); k++) {
        const size_t i = calibrated_cell(zoom, stored[k]);
        const double u0 = abscissa_of(ab, zoom[i]), u1 = abscissa_of(ab, zoom[i + 1]);
        const double U = abscissa_of(ab, stored[k]), du = abscissa_slope(ab, stored[k]);
        for (size_t j = 0; j < nf; j++) {
            const double *n0 = &nodes_u[(i * nf + j) * W], *n1 = &nodes_u[((i + 1) * nf + j) * W];
            double *o = &out[(k * nf + j) * W];
            double dg, dgf;
            hermite_value_slope(u0, u1, n0[0], n1[0], n0[1], n1[1], U, &o[0], &dg);
            hermite_value_slope(u0, u1, n0[2], n1[2], n0[3], n1[3], U, &o[2], &dgf);
            if (stored[k] == zoom[i])
                o[0] = n0[0], o[2] = n0[2];
            else if (stored[k] == zoom[i + 1])
                o[0] = n1[0], o[2] = n1[2];
            o[1] = dg * du;
            o[3] = dgf * du;
        }
    }
    return out;
}

// Node sigmas on the stored axis: linear along zoom between the calibrated nodes (lib's
// bilinear sigma is then the same function as on the calibrated grid).
static std::vector<double> resample_linear(const std::vector<double> &zoom,
                                           const std::vector<double> &v, size_t nf,
                                           const std::vector<double> &stored)
{
    if (v.empty() || stored == zoom)
        return v;
    std::vector<double> out(stored.size() * nf);
    for (size_t k = 0; k < stored.size(); k++) {
        const size_t i = calibrated_cell(zoom, stored[k]);
        const double s = (stored[k] - zoom[i]) / (zoom[i + 1] - zoom[i]);
        for (size_t j = 0; j < nf; j++)
            out[k * nf + j] = s == 0 ? v[i * nf + j]
                              : s == 1 ? v[(i + 1) * nf + j]
                                       : (1 - s) * v[i * nf + j] + s * v[(i + 1) * nf + j];
    }
    return out;
}

// Node data on the calibrated zoom axis (stored along zoom already) resampled onto the stored
// focus axis: along focus each zoom row is a Hermite cubic of words (g, dg/df) and of
// (dg/dz, d2g/dz df). An exact subdivision.
static std::vector<double> resample_focus(const std::vector<double> &focus,
                                          const std::vector<double> &nodes, size_t nz,
                                          const std::vector<double> &stored)
{
    if (stored == focus)
        return nodes;
    const size_t W = ZC_TABLE_NODE_WORDS, nf = focus.size(), ns = stored.size();
    std::vector<double> out(nz * ns * W);
    for (size_t i = 0; i < nz; i++)
        for (size_t k = 0; k < ns; k++) {
            const size_t j = calibrated_cell(focus, stored[k]);
            const double *n0 = &nodes[(i * nf + j) * W], *n1 = &nodes[(i * nf + j + 1) * W];
            double *o = &out[(i * ns + k) * W];
            hermite_value_slope(focus[j], focus[j + 1], n0[0], n1[0], n0[2], n1[2], stored[k],
                                &o[0], &o[2]);
            hermite_value_slope(focus[j], focus[j + 1], n0[1], n1[1], n0[3], n1[3], stored[k],
                                &o[1], &o[3]);
            if (stored[k] == focus[j])
                o[0] = n0[0], o[1] = n0[1];
            else if (stored[k] == focus[j + 1])
                o[0] = n1[0], o[1] = n1[1];
        }
    return out;
}

// Linear resampling along focus of per-node values [zoom][focus].
static std::vector<double> resample_linear_focus(const std::vector<double> &focus,
                                                 const std::vector<double> &v, size_t nz,
                                                 const std::vector<double> &stored)
{
    if (v.empty() || stored == focus)
        return v;
    const size_t nf = focus.size(), ns = stored.size();
    std::vector<double> out(nz * ns);
    for (size_t i = 0; i < nz; i++)
        for (size_t k = 0; k < ns; k++) {
            const size_t j = calibrated_cell(focus, stored[k]);
            const double s = (stored[k] - focus[j]) / (focus[j + 1] - focus[j]);
            out[i * ns + k] = s == 0 ? v[i * nf + j]
                              : s == 1 ? v[i * nf + j + 1]
                                       : (1 - s) * v[i * nf + j] + s * v[i * nf + j + 1];
        }
    return out;
}

// The error model (builder.h) along one axis at x: the calibrated cell, its width in the
// abscissa and the place in it.
static double axis_error(const std::vector<double> &x, Abscissa ab, double amplitude, double t)
{
    if (x.size() < 2 || amplitude == 0)
        return 0;
    const size_t i = calibrated_cell(x, t);
    const double u0 = abscissa_of(ab, x[i]), u1 = abscissa_of(ab, x[i + 1]);
    const double s = std::min(1.0, std::max(0.0, (abscissa_of(ab, t) - u0) / (u1 - u0)));
    return amplitude * std::pow(u1 - u0, kErrorExponent) * 4 * s * (1 - s);
}

static uint32_t get_u32(const std::vector<uint8_t> &b, size_t at)
{
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}

static void set_u32(std::vector<uint8_t> &b, size_t at, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        b[at + size_t(k)] = uint8_t(v >> (8 * k));
}

std::vector<uint8_t> with_interp_errors(const std::vector<uint8_t> &v1,
                                        const std::vector<std::vector<double>> &errors)
{
    zc_table t;
    std::vector<double> aligned(v1.size() / 8 + 1);
    std::memcpy(aligned.data(), v1.data(), v1.size());
    if (zc_table_open(&t, aligned.data(), v1.size()) != ZC_OK || get_u32(v1, 8) != 1 ||
        errors.size() != t.n_channels)
        throw std::invalid_argument("with_interp_errors: not a v1 image with one estimate per channel");
    const size_t npc = size_t(t.n_zoom) * t.n_focus;
    const size_t at = size_t(reinterpret_cast<const uint8_t *>(t.provenance) -
                             reinterpret_cast<const uint8_t *>(aligned.data()));
    std::vector<uint8_t> out(v1.begin(), v1.begin() + long(at));
    for (const std::vector<double> &e : errors) {
        if (e.size() != npc)
            throw std::invalid_argument("with_interp_errors: an estimate per node expected");
        for (double d : e) {
            uint64_t u;
            std::memcpy(&u, &d, 8);
            for (int k = 0; k < 8; k++)
                out.push_back(uint8_t(u >> (8 * k)));
        }
    }
    out.insert(out.end(), v1.begin() + long(at), v1.end() - 8); // provenance
    out.insert(out.end(), 8, 0);                                  // CRC, padding
    set_u32(out, 8, 2);                                           // version
    set_u32(out, 12, uint32_t(out.size()));                       // total size
    set_u32(out, 36, t.n_channels);                               // estimates: every channel
    set_u32(out, out.size() - 8, zc_crc32(0, out.data(), out.size() - 8));
    std::vector<double> check(out.size() / 8 + 1);
    std::memcpy(check.data(), out.data(), out.size());
    if (zc_table_open(&t, check.data(), out.size()) != ZC_OK)
        throw std::invalid_argument("with_interp_errors: an estimate is not finite or < 0");
    return out;
}

BuiltTable build_table(const Grid &grid, const BuildOptions &options)
{
    check_focal_lengths(grid);
    BuiltTable t;
    std::vector<std::vector<double>> nodes_u;
    bool refine = false;
    // Over a zoom axis of focal lengths the default is the same for every channel: value
    // space, 1/f abscissa, damped scheme along zoom (the focus scheme is chosen as usual). On
    // lensfun's database (makers A-M, bench/bench_lensfun.cpp) it beat every other fixed
    // (space, abscissa, scheme), and choosing among them by the lens's own leave-one-out score
    // did worse than keeping it (about 1.05x against 0.93x of lensfun's error at the median):
    // with 5 to 10 nodes the scores mostly follow the calibrations' noise, and the terms of one
    // lens model (a, b, c) trade off against each other, so choices made per term break their
    // combination. A channel takes its own free choice (choose) only when that is clearly
    // better: its leave-one-out score below kFocalSwitch times the default's (a smooth channel
    // such as fx, which the 1/f abscissa does not suit).
    std::vector<ChannelChoice> pooled;
    if (options.zoom_is_focal && !options.abscissa && grid.nz() >= 3 && grid.zoom.front() > 0) {
        BuildOptions o = options;
        o.abscissa = Abscissa::inverse;
        if (!options.space && !options.scheme && !options.zoom_scheme)
            o.space = Space::value;
        if (!options.scheme && !options.zoom_scheme)
            o.zoom_scheme = Scheme::damped;
        for (size_t k = 0; k < grid.channels.size(); k++) {
            ChannelChoice c = choose(grid, k, o);
            if (!options.scheme && !options.zoom_scheme && !options.space) {
                ChannelChoice free = choose(grid, k, options);
                if (free.zoom.loo.rms + free.focus.loo.rms <
                    kFocalSwitch * (c.zoom.loo.rms + c.focus.loo.rms))
                    c = free;
            }
            pooled.push_back(c);
        }
    }
    // BuildOptions::shared_choice: the leader's choice, in value space, for every member.
    std::vector<std::optional<ChannelChoice>> lead(grid.channels.size());
    for (const std::vector<std::string> &group : options.shared_choice) {
        std::optional<ChannelChoice> leader;
        for (const std::string &name : group) {
            const auto it = std::find(grid.channels.begin(), grid.channels.end(), name);
            if (it == grid.channels.end())
                continue;
            const size_t k = size_t(it - grid.channels.begin());
            BuildOptions o = options;
            o.space = Space::value;
            if (!leader) {
                ChannelChoice c = pooled.empty() ? choose(grid, k, options) : pooled[k];
                if (c.space != Space::value) {
                    o.abscissa = c.abscissa != Abscissa::zoom ? std::optional<Abscissa>(c.abscissa)
                                                              : options.abscissa;
                    c = choose(grid, k, o);
                }
                leader = c;
                lead[k] = c;
                continue;
            }
            o.abscissa = leader->abscissa;
            o.zoom_scheme = leader->zoom.scheme;
            o.scheme = leader->focus.scheme;
            lead[k] = choose(grid, k, o);
        }
    }
    for (size_t k = 0; k < grid.channels.size(); k++) {
        BuiltChannel c;
        c.name = grid.channels[k];
        c.choice = lead[k] ? *lead[k] : pooled.empty() ? choose(grid, k, options) : pooled[k];
        std::vector<double> g = grid.values[k];
        if (c.choice.space == Space::log)
            std::transform(g.begin(), g.end(), g.begin(), log_of);
        std::vector<double> u = grid.zoom;
        for (double &z : u)
            z = abscissa_of(c.choice.abscissa, z);
        nodes_u.push_back(
            node_data(u, grid.focus, g, c.choice.zoom.scheme, c.choice.focus.scheme));
        refine = refine || c.choice.abscissa != Abscissa::zoom;
        t.channels.push_back(std::move(c));
    }
    t.zoom = stored_axis(grid.zoom, refine);
    t.focus = stored_axis(grid.focus, false);
    for (size_t k = 0; k < t.channels.size(); k++) {
        BuiltChannel &c = t.channels[k];
        c.nodes = resample_focus(grid.focus,
                                 resample_nodes(grid.zoom, c.choice.abscissa, nodes_u[k],
                                                grid.nf(), t.zoom),
                                 t.zoom.size(), t.focus);
        c.amplitude_zoom = error_amplitude(removals(grid, k, Axis::zoom, c.choice.space,
                                                    c.choice.zoom.scheme, c.choice.abscissa));
        c.amplitude_focus = error_amplitude(removals(grid, k, Axis::focus, c.choice.space,
                                                     c.choice.focus.scheme, Abscissa::zoom));
        for (double z : t.zoom)
            for (double f : t.focus) {
                const double ez = axis_error(grid.zoom, c.choice.abscissa, c.amplitude_zoom, z);
                const double ef = axis_error(grid.focus, Abscissa::zoom, c.amplitude_focus, f);
                c.interp_error.push_back(std::sqrt(ez * ez + ef * ef));
            }
    }
    std::vector<std::vector<double>> sigma;
    for (size_t k = 0; k < grid.channels.size(); k++)
        sigma.push_back(resample_linear_focus(
            grid.focus, resample_linear(grid.zoom, grid.sigma[k], grid.nf(), t.zoom),
            t.zoom.size(), t.focus));
    t.provenance = provenance_text(grid, options, t.channels, t.zoom.size());

    std::vector<zc_table_channel_spec> specs;
    for (size_t k = 0; k < t.channels.size(); k++)
        specs.push_back({t.channels[k].name.c_str(),
                         t.channels[k].choice.space == Space::log ? ZC_TABLE_SPACE_LOG
                                                                  : ZC_TABLE_SPACE_VALUE,
                         t.channels[k].nodes.data(),
                         sigma[k].empty() ? nullptr : sigma[k].data()});
    zc_table_spec spec{};
    spec.n_zoom = uint32_t(t.zoom.size());
    spec.n_focus = uint32_t(t.focus.size());
    spec.zoom = t.zoom.data();
    spec.focus = t.focus.data();
    spec.n_channels = uint32_t(specs.size());
    spec.channels = specs.data();
    spec.image_width = options.image_width;
    spec.image_height = options.image_height;
    spec.r0 = options.r0;
    spec.provenance = t.provenance.c_str();
    size_t size = 0;
    int rc = zc_table_encode(&spec, nullptr, 0, &size);
    std::vector<double> aligned(size / sizeof(double) + 1); // 8-byte aligned storage
    if (rc == ZC_OK)
        rc = zc_table_encode(&spec, aligned.data(), aligned.size() * sizeof(double), &size);
    if (rc != ZC_OK)
        throw InputError(grid.source + ": cannot encode the table: " + zc_status_str(rc));
    const uint8_t *bytes = reinterpret_cast<const uint8_t *>(aligned.data());
    std::vector<std::vector<double>> errors;
    for (const BuiltChannel &c : t.channels)
        errors.push_back(c.interp_error);
    t.image = with_interp_errors(std::vector<uint8_t>(bytes, bytes + size), errors);
    check_focal_lengths_between_nodes(grid, t.image);
    return t;
}

double bilinear_at(const Grid &grid, size_t channel, double zoom, double focus)
{
    std::vector<double> at_focus(grid.nz());
    for (size_t i = 0; i < grid.nz(); i++)
        at_focus[i] = linear_at(grid.focus, along(grid, grid.values[channel], Axis::focus, i), focus);
    return linear_at(grid.zoom, at_focus, zoom);
}

} // namespace zc::table
