#include "table/builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "cli/command.h"
#include "zoomcal/zoomcal.h"

namespace zc::table {

const char *space_name(Space s) { return s == Space::log ? "log" : "value"; }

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
loo_along(const Grid &grid, size_t channel, Axis axis, const std::function<double(double)> &forward,
          const std::function<double(double)> &inverse,
          const std::function<double(const std::vector<double> &, const std::vector<double> &,
                                     double)> &predict)
{
    const std::vector<double> &v = grid.values[channel];
    const std::vector<double> &x = axis == Axis::zoom ? grid.zoom : grid.focus;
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

static double identity(double x) { return x; }
static double log_of(double x) { return std::log(x); }
static double exp_of(double x) { return std::exp(x); }

std::vector<double> leave_one_out_errors(const Grid &grid, size_t channel, Axis axis, Space space,
                                         Scheme scheme)
{
    auto hermite = [scheme](const std::vector<double> &x, const std::vector<double> &y, double t) {
        return hermite_at(x, y, node_slopes(scheme, x, y), t);
    };
    if (space == Space::log)
        return loo_along(grid, channel, axis, log_of, exp_of, hermite);
    return loo_along(grid, channel, axis, identity, identity, hermite);
}

std::vector<double> leave_one_out_errors_linear(const Grid &grid, size_t channel, Axis axis)
{
    return loo_along(grid, channel, axis, identity, identity, linear_at);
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
                              const std::vector<Scheme> &schemes)
{
    AxisChoice c;
    size_t best = 0;
    for (Scheme s : schemes) {
        c.candidates.emplace_back(s, error_stats(leave_one_out_errors(grid, channel, axis, space, s)));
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
    ChannelChoice best;
    double best_score = 0;
    for (size_t k = 0; k < spaces.size(); k++) {
        ChannelChoice c;
        c.space = spaces[k];
        c.zoom = choose_axis(grid, channel, Axis::zoom, c.space, schemes);
        c.focus = choose_axis(grid, channel, Axis::focus, c.space, schemes);
        const double score = c.zoom.loo.rms + c.focus.loo.rms;
        best.space_scores.emplace_back(c.space, score);
        if (k == 0 || score < best_score) {
            auto scores = best.space_scores;
            best = c;
            best.space_scores = scores;
            best_score = score;
        }
    }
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
                                   const std::vector<BuiltChannel> &channels)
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
    o << "leave-one-out: every interior zoom row (focus column) removed, rebuilt from the rest "
         "and read back; median / max error, relative to the value (or to the channel's "
         "largest magnitude where marked); scheme: the simplest within one standard error of "
         "the best mean squared error; space: the smaller sum of both axes' RMS\n";
    for (const BuiltChannel &c : channels) {
        o << c.name << ": space " << space_name(c.choice.space) << ", zoom "
          << scheme_name(c.choice.zoom.scheme) << ", focus " << scheme_name(c.choice.focus.scheme)
          << (c.choice.relative ? "" : " (errors relative to max |value|)") << "; space scores";
        for (const auto &[s, score] : c.choice.space_scores)
            o << " " << space_name(s) << " " << pct(score);
        o << "\n";
        describe_axis(o, "zoom rows", c.choice.zoom, c.choice.linear_zoom);
        describe_axis(o, "focus columns", c.choice.focus, c.choice.linear_focus);
    }
    return o.str();
}

BuiltTable build_table(const Grid &grid, const BuildOptions &options)
{
    BuiltTable t;
    for (size_t k = 0; k < grid.channels.size(); k++) {
        BuiltChannel c;
        c.name = grid.channels[k];
        c.choice = choose(grid, k, options);
        std::vector<double> g = grid.values[k];
        if (c.choice.space == Space::log)
            std::transform(g.begin(), g.end(), g.begin(), log_of);
        c.nodes = node_data(grid.zoom, grid.focus, g, c.choice.zoom.scheme, c.choice.focus.scheme);
        t.channels.push_back(std::move(c));
    }
    t.provenance = provenance_text(grid, options, t.channels);

    std::vector<zc_table_channel_spec> specs;
    for (size_t k = 0; k < t.channels.size(); k++)
        specs.push_back({t.channels[k].name.c_str(),
                         t.channels[k].choice.space == Space::log ? ZC_TABLE_SPACE_LOG
                                                                  : ZC_TABLE_SPACE_VALUE,
                         t.channels[k].nodes.data(),
                         grid.sigma[k].empty() ? nullptr : grid.sigma[k].data()});
    zc_table_spec spec{};
    spec.n_zoom = uint32_t(grid.nz());
    spec.n_focus = uint32_t(grid.nf());
    spec.zoom = grid.zoom.data();
    spec.focus = grid.focus.data();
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
    t.image.assign(bytes, bytes + size);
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
