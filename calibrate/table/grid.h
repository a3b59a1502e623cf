// GRID.csv: the calibrated settings a table is built from (docs/formats.md).
//
//   zoom,focus,<channel>...[,sigma_<channel>...]
//
// One row per calibrated setting (zoom and focus in motor units), one column per channel
// (any name of 1..15 characters [A-Za-z0-9_]; names like zc_intrinsics fields fill
// zc_table_lookup), optionally a standard deviation column sigma_<channel> (channel units,
// >= 0) for any channel. Blank lines and lines starting with '#' are ignored, except a comment
// "# image_size: WxH" (the images' size in pixels, written by `zoomcal grid`). Rows may come in
// any order. For a table the settings must form a rectilinear grid: every zoom value with
// every focus value, exactly once.
#pragma once

#include <string>
#include <vector>

namespace zc::table {

// The rows of a GRID.csv as read, before any grid structure is imposed.
struct GridRow {
    double zoom = 0, focus = 0;
    std::vector<double> values; // per channel
    std::vector<double> sigmas; // per channel; NaN when the channel has no sigma column
    int line = 0;               // 1-based line in the source
};

struct GridCsv {
    std::string source;                 // file name, for messages
    std::vector<std::string> channels;  // in column order
    std::vector<bool> has_sigma;        // per channel
    std::vector<int> value_column;      // 1-based CSV column of each channel
    std::vector<int> sigma_column;      // 1-based CSV column of sigma_<channel>, 0 when none
    std::vector<GridRow> rows;
    int image_width = 0, image_height = 0; // px, of a "# image_size: WxH" comment; 0: none
};

// Parses GRID.csv text. Throws zc::InputError naming `source`, the line and the column (number
// and name) for: a header that does not start with zoom,focus; a bad, duplicated or too long
// channel name; a sigma_ column for no channel; a row with the wrong number of fields; an
// empty, non-numeric or non-finite cell; a negative sigma; no data row; a malformed or
// contradictory image_size comment.
GridCsv parse_grid_csv(const std::string &text, const std::string &source);

// A rectilinear grid: node (i, j) is zoom[i], focus[j]; per-node arrays are [i * nf + j].
struct Grid {
    std::string source;
    std::vector<double> zoom, focus;            // strictly increasing
    std::vector<std::string> channels;
    std::vector<std::vector<double>> values;    // [channel][node]
    std::vector<std::vector<double>> sigma;     // [channel][node], empty when none
    std::vector<int> line;                      // [node]: source line of the node's row
    std::vector<int> value_column;              // [channel]: 1-based CSV column

    size_t nz() const { return zoom.size(); }
    size_t nf() const { return focus.size(); }
    size_t node(size_t i, size_t j) const { return i * focus.size() + j; }
};

// Arranges the rows as a grid. Throws zc::InputError naming the source, line and column for a
// duplicate setting (both lines), and for a missing node (the zoom and focus it lacks: the
// settings are not rectilinear).
Grid to_grid(const GridCsv &csv);

// The grid without zoom row i, or without focus column j (for leave-one-out).
Grid without_zoom_row(const Grid &g, size_t i);
Grid without_focus_column(const Grid &g, size_t j);

} // namespace zc::table
