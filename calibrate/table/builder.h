// The table builder's core (no I/O): node derivatives, the per-channel choice of space and
// scheme by leave-one-out, the provenance text and the encoded table image.
//
// For a channel g sampled on the grid (in its space: the value, or ln(value)), the node data
// of tables/FORMAT.md are
//   dg/dzoom       = node_slopes(zoom scheme) along every focus column
//   dg/dfocus      = node_slopes(focus scheme) along every zoom row
//   d2g/dzoom dfoc = node_slopes(zoom scheme) of dg/dfocus along every focus column
// Leave-one-out (FORMAT.md, "How zoomcal table build chooses"): each interior zoom row is
// removed in turn and read back from the rest at its focus nodes, where the bicubic patch
// reduces to the 1-D Hermite cubic along zoom; likewise interior focus columns. So the zoom
// scheme is chosen by the zoom rows' error and the focus scheme by the focus columns'.
// The choice follows the one-standard-error rule of cross-validation: among the schemes whose
// mean squared leave-one-out error is within one standard error of the smallest, the first in
// all_schemes() order (the simplest) is taken. On a grid of a few lines the differences
// between good schemes are mostly noise, and this keeps the choice from following it. The
// space (value or log) with the smaller sum of both axes' RMS error wins.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "table/grid.h"
#include "table/interp.h"

namespace zc::table {

enum class Space { value, log };
const char *space_name(Space s);

// The variable a channel is interpolated over along the zoom axis. `zoom` is the axis itself
// (motor counts); when the zoom axis is a focal length (BuildOptions::zoom_is_focal, all
// zoom > 0), distortion terms and other optics often vary smoothly with 1/f or ln f instead:
// `inverse` interpolates over u = -1/zoom (increasing with zoom), `log` over u = ln(zoom).
// lib's lookup is a Hermite cubic in zoom itself; for a channel over another abscissa the
// builder stores the table on a refined zoom axis (calibrated nodes plus inserted ones, each
// neighbour ratio <= kRefineRatio) whose node values and slopes come from the interpolant in u,
// so lib reproduces it (to about 1e-5 of the channel's change across a cell) with no code of
// its own.
enum class Abscissa { zoom, inverse, log };
const char *abscissa_name(Abscissa a);
double abscissa_of(Abscissa a, double zoom);       // u(zoom)
double abscissa_slope(Abscissa a, double zoom);    // du/dzoom
constexpr double kRefineRatio = 1.1;
// Over a zoom axis of focal lengths (build_table): another (abscissa, scheme) replaces the
// default (1/f, damped) only when its summed leave-one-out score is below this times the
// default's.
constexpr double kFocalSwitch = 0.1;

// Summary of leave-one-out errors: relative (|est - true| / |true|) for strictly positive
// channels, else relative to the channel's largest magnitude.
struct ErrorStats {
    size_t n = 0;
    double median = 0, max = 0, rms = 0;
    double mse = 0, mse_se = 0; // mean of the squared errors and its standard error
};
ErrorStats error_stats(std::vector<double> errors);

// Leave-one-out along one axis of channel `channel` of `grid`.
enum class Axis { zoom, focus };
// Errors for reading back every removed interior line with `scheme` in `space`.
// Along zoom the schemes work on abscissa(zoom) (see Abscissa).
std::vector<double> leave_one_out_errors(const Grid &grid, size_t channel, Axis axis, Space space,
                                         Scheme scheme, Abscissa abscissa = Abscissa::zoom);
// The same for plain piecewise-linear interpolation of the raw values (the reference).
std::vector<double> leave_one_out_errors_linear(const Grid &grid, size_t channel, Axis axis);

struct AxisChoice {
    Scheme scheme = Scheme::natural;
    ErrorStats loo;                                       // of the chosen scheme
    std::vector<std::pair<Scheme, ErrorStats>> candidates; // every scheme tried
};

struct ChannelChoice {
    Space space = Space::value;
    Abscissa abscissa = Abscissa::zoom; // of the zoom axis
    AxisChoice zoom, focus;
    bool relative = true;  // errors relative to the value (channel > 0) or to its scale
    ErrorStats linear_zoom, linear_focus; // plain bilinear on raw values, for reference
    std::vector<std::pair<Space, double>> space_scores; // sum of both axes' RMS per space tried
    std::vector<std::pair<Abscissa, double>> abscissa_scores; // the same per abscissa tried
};

struct BuildOptions {
    std::optional<Space> space;    // force a space for every channel (log needs values > 0)
    std::optional<Scheme> scheme;  // force a scheme for both axes of every channel
    std::optional<Scheme> zoom_scheme; // force the zoom axis's scheme only (overrides `scheme`)
    // The zoom axis is a focal length (any unit proportional to it, e.g. mm), all > 0: the
    // builder then also tries the inverse and log abscissas along zoom (Abscissa).
    bool zoom_is_focal = false;
    std::optional<Abscissa> abscissa; // force one (inverse and log need zoom_is_focal)
    double image_width = 0, image_height = 0; // pixels, 0 = unknown
    double r0 = 200;               // pixels (the paper's)
    std::string input_description; // e.g. "tables/kth-table10.csv (crc32 0x..., 63 rows)"
    std::string date;              // build date text (UTC), recorded in the provenance
    // Groups of channels interpolated alike: the terms of one distortion model, whose values
    // trade off against each other at every node, so that only the same weights for all of
    // them interpolate the model they form (a term interpolated on its own scheme, or in log
    // space, combines with the others into a distortion no node had). In each group the first
    // channel the grid has leads: its choice is made as usual but in value space, and every
    // other member takes that space, abscissa and both schemes (its leave-one-out errors are
    // still its own). Names the grid does not have are ignored.
    std::vector<std::vector<std::string>> shared_choice;
};

struct BuiltChannel {
    std::string name;
    ChannelChoice choice;
    std::vector<double> nodes; // [zoom][focus][4] in choice.space, on BuiltTable::zoom, focus
    // The interpolation-error estimate (channel units) at the stored nodes [zoom][focus] (see
    // build_table), and its amplitudes per axis: the error expected in the middle of a
    // calibrated cell of width 1 in the abscissa (motor units along focus), scaled by
    // width^kErrorExponent; 0 when the axis has no interior node to leave out.
    std::vector<double> interp_error;
    double amplitude_zoom = 0, amplitude_focus = 0;
};

struct BuiltTable {
    std::vector<double> zoom;  // the stored zoom axis: the grid's, refined (see build_table)
    std::vector<double> focus; // the stored focus axis
    std::vector<BuiltChannel> channels;
    std::string provenance;
    std::vector<uint8_t> image; // the .zct bytes
};

// Chooses space and schemes of channel `channel` (or applies the forced ones), measuring the
// leave-one-out error of every candidate. Throws zc::InputError naming the source, line and
// column of a non-positive value when the log space is forced.
ChannelChoice choose(const Grid &grid, size_t channel, const BuildOptions &options);

// Node data [zoom][focus][g, gz, gf, gzf] of values g [i * nf + j].
std::vector<double> node_data(const std::vector<double> &zoom, const std::vector<double> &focus,
                              const std::vector<double> &g, Scheme zoom_scheme,
                              Scheme focus_scheme);

// The interpolation-error model (zc_table_interp_error): in a calibrated cell of width h (in
// the channel's abscissa along zoom, motor units along focus) at local coordinate s, the error
// expected from one axis is  A h^kErrorExponent 4 s (1 - s);  the two axes combine as the root
// sum of squares. A per channel and axis is the median over the leave-one-out removals of
// |error| / (H^kErrorExponent 4 s (1 - s)), H the width of the gap the removal left and s the
// removed node's place in it, times kErrorScale.
constexpr double kErrorExponent = 3;
// A removal leaves a gap about twice a cell's width, between nodes whose own noise the
// interpolant then spreads over it, so the raw amplitude overstates the full table's error:
// on lensfun's database (makers A-M, bench/bench_lensfun.cpp) the median of actual over
// predicted error was 0.53 without this factor, about 1 with it.
constexpr double kErrorScale = 0.5;

// Builds the whole table: choices, node data, interpolation-error estimates, provenance and
// the encoded image (zc_table_encode, then with_interp_errors: format v2). The stored axes are the
// calibrated ones with nodes inserted: the midpoint of every cell (so that the error estimate,
// 0 at calibrated nodes, has its peak stored), and along a zoom axis of focal lengths more,
// so that neighbours differ by a ratio <= kRefineRatio (Abscissa). Inserted nodes hold the
// interpolant's own values and slopes, so lookups are those of the calibrated grid.
// InputError on data lib refuses (reported with its reason).
BuiltTable build_table(const Grid &grid, const BuildOptions &options);

// A version 2 image (tables/FORMAT.md): the v1 image `v1` (from zc_table_encode) with the
// interpolation-error estimates errors[channel][zoom * n_focus + focus] (channel units, >= 0)
// of every channel inserted; validated with zc_table_open. std::invalid_argument for a v1
// image that does not open, a count that does not match, or an estimate lib refuses.
std::vector<uint8_t> with_interp_errors(const std::vector<uint8_t> &v1,
                                        const std::vector<std::vector<double>> &errors);

// Plain bilinear interpolation of the raw values of `channel` at (zoom, focus), clamped.
double bilinear_at(const Grid &grid, size_t channel, double zoom, double focus);

} // namespace zc::table
