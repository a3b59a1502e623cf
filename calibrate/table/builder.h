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
std::vector<double> leave_one_out_errors(const Grid &grid, size_t channel, Axis axis, Space space,
                                         Scheme scheme);
// The same for plain piecewise-linear interpolation of the raw values (the reference).
std::vector<double> leave_one_out_errors_linear(const Grid &grid, size_t channel, Axis axis);

struct AxisChoice {
    Scheme scheme = Scheme::natural;
    ErrorStats loo;                                       // of the chosen scheme
    std::vector<std::pair<Scheme, ErrorStats>> candidates; // every scheme tried
};

struct ChannelChoice {
    Space space = Space::value;
    AxisChoice zoom, focus;
    bool relative = true;  // errors relative to the value (channel > 0) or to its scale
    ErrorStats linear_zoom, linear_focus; // plain bilinear on raw values, for reference
    std::vector<std::pair<Space, double>> space_scores; // sum of both axes' RMS per space tried
};

struct BuildOptions {
    std::optional<Space> space;    // force a space for every channel (log needs values > 0)
    std::optional<Scheme> scheme;  // force a scheme for both axes of every channel
    double image_width = 0, image_height = 0; // pixels, 0 = unknown
    double r0 = 200;               // pixels (the paper's)
    std::string input_description; // e.g. "tables/kth-table10.csv (crc32 0x..., 63 rows)"
    std::string date;              // build date text (UTC), recorded in the provenance
};

struct BuiltChannel {
    std::string name;
    ChannelChoice choice;
    std::vector<double> nodes; // [zoom][focus][4] in choice.space
};

struct BuiltTable {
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

// Builds the whole table: choices, node data, provenance and the encoded image (through lib's
// zc_table_encode). InputError on data lib refuses (reported with its reason).
BuiltTable build_table(const Grid &grid, const BuildOptions &options);

// Plain bilinear interpolation of the raw values of `channel` at (zoom, focus), clamped.
double bilinear_at(const Grid &grid, size_t channel, double zoom, double focus);

} // namespace zc::table
