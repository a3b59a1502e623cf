#include "table/grid.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "cli/args.h"
#include "cli/command.h"
#include "io/csv.h"
#include "io/limits.h"
#include "zoomcal/table.h"

namespace zc::table {

static std::string where(const std::string &source, int line, int column, const std::string &name)
{
    return source + ":" + std::to_string(line) + ": column " + std::to_string(column) + " (" +
           name + ")";
}

static bool valid_channel_name(const std::string &name)
{
    if (name.empty() || name.size() >= ZC_TABLE_NAME_SIZE)
        return false;
    for (char c : name)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'))
            return false;
    return true;
}

// Header: zoom,focus, then channels and sigma_<channel> columns in any order.
static void parse_header(const std::vector<std::string> &fields, int line, GridCsv *g)
{
    static const char *const first[2] = {"zoom", "focus"};
    for (int c = 0; c < 2; c++)
        if (fields.size() <= size_t(c) || fields[c] != first[c])
            throw InputError(g->source + ":" + std::to_string(line) + ": column " +
                             std::to_string(c + 1) + " of the header must be '" + first[c] +
                             "' (header: zoom,focus,<channel>...[,sigma_<channel>...])");
    std::vector<std::pair<std::string, int>> sigmas;
    std::set<std::string> seen = {"zoom", "focus"};
    for (size_t c = 2; c < fields.size(); c++) {
        const std::string &name = fields[c];
        const int col = int(c) + 1;
        if (!seen.insert(name).second)
            throw InputError(where(g->source, line, col, name) + ": duplicate column name");
        if (name.rfind("sigma_", 0) == 0) {
            sigmas.emplace_back(name.substr(6), col);
            continue;
        }
        if (!valid_channel_name(name))
            throw InputError(where(g->source, line, col, name) +
                             ": a channel name must be 1 to 15 characters of [A-Za-z0-9_]");
        g->channels.push_back(name);
        g->value_column.push_back(col);
    }
    if (g->channels.empty())
        throw InputError(g->source + ":" + std::to_string(line) + ": the header names no channel");
    if (g->channels.size() > ZC_TABLE_MAX_CHANNELS)
        throw InputError(g->source + ":" + std::to_string(line) + ": " +
                         std::to_string(g->channels.size()) + " channels, at most " +
                         std::to_string(ZC_TABLE_MAX_CHANNELS));
    g->has_sigma.assign(g->channels.size(), false);
    g->sigma_column.assign(g->channels.size(), 0);
    for (const auto &[channel, col] : sigmas) {
        auto it = std::find(g->channels.begin(), g->channels.end(), channel);
        if (it == g->channels.end())
            throw InputError(where(g->source, line, col, "sigma_" + channel) +
                             ": there is no channel '" + channel + "'");
        const size_t k = size_t(it - g->channels.begin());
        g->has_sigma[k] = true;
        g->sigma_column[k] = col;
    }
}

GridCsv parse_grid_csv(const std::string &text, const std::string &source)
{
    GridCsv g;
    g.source = source;
    std::vector<std::string> header;
    const io::InputLimits &lim = io::input_limits();
    io::CsvDocument doc = io::parse_csv(text, source, lim); // RFC 4180, bounded (io/csv.h)
    io::csv_image_size(doc, source, &g.image_width, &g.image_height);
    for (const io::CsvRecord &rec : doc.records) {
        const int lineno = rec.line;
        const std::vector<std::string> &fields = rec.fields;
        if (header.empty()) {
            parse_header(fields, lineno, &g);
            header = fields;
            continue;
        }
        if (fields.size() != header.size())
            throw InputError(source + ":" + std::to_string(lineno) + ": " +
                             std::to_string(fields.size()) + " fields, the header has " +
                             std::to_string(header.size()));
        if (g.rows.size() >= lim.max_grid_nodes)
            throw InputError(source + ":" + std::to_string(lineno) + ": more than the limit of " +
                             std::to_string(lim.max_grid_nodes) + " settings (raise it with --max-grid-nodes)");
        std::vector<double> num(fields.size());
        for (size_t c = 0; c < fields.size(); c++) {
            const auto v = cli::parse_real(fields[c]);
            if (!v)
                throw InputError(where(source, lineno, int(c) + 1, header[c]) + ": '" + fields[c] +
                                 "' " + cli::why_not_real(fields[c]));
            num[c] = *v;
        }
        GridRow row;
        row.line = lineno;
        row.zoom = num[0];
        row.focus = num[1];
        for (size_t k = 0; k < g.channels.size(); k++) {
            row.values.push_back(num[size_t(g.value_column[k] - 1)]);
            double s = std::nan("");
            if (g.has_sigma[k]) {
                const int col = g.sigma_column[k];
                s = num[size_t(col - 1)];
                if (s < 0)
                    throw InputError(where(source, lineno, col, header[size_t(col - 1)]) +
                                     ": a standard deviation cannot be negative");
            }
            row.sigmas.push_back(s);
        }
        g.rows.push_back(std::move(row));
    }
    if (header.empty())
        throw InputError(source + ": no header line (zoom,focus,<channel>...)");
    if (g.rows.empty())
        throw InputError(source + ": no data rows");
    return g;
}

static std::string num_text(double v)
{
    std::ostringstream s;
    s.precision(15);
    s << v;
    return s.str();
}

Grid to_grid(const GridCsv &csv)
{
    Grid g;
    g.source = csv.source;
    g.channels = csv.channels;
    g.value_column = csv.value_column;
    std::map<std::pair<double, double>, size_t> at; // setting -> row index
    std::set<double> zs, fs;
    for (size_t r = 0; r < csv.rows.size(); r++) {
        const GridRow &row = csv.rows[r];
        auto [it, fresh] = at.emplace(std::make_pair(row.zoom, row.focus), r);
        if (!fresh)
            throw InputError(csv.source + ":" + std::to_string(row.line) +
                             ": columns 1-2 (zoom,focus): duplicate setting zoom " +
                             num_text(row.zoom) + ", focus " + num_text(row.focus) +
                             " (first on line " + std::to_string(csv.rows[it->second].line) + ")");
        zs.insert(row.zoom);
        fs.insert(row.focus);
    }
    g.zoom.assign(zs.begin(), zs.end());
    g.focus.assign(fs.begin(), fs.end());
    // Rectilinear needs nz x nf rows: refuse before allocating nz x nf nodes (a diagonal of
    // 20000 rows would ask for 4e8).
    if (double(g.nz()) * double(g.nf()) > double(csv.rows.size()))
        for (size_t i = 0; i < g.nz(); i++)
            for (size_t j = 0; j < g.nf(); j++)
                if (at.find({g.zoom[i], g.focus[j]}) == at.end())
                    throw InputError(csv.source + ": columns 1-2 (zoom,focus): missing node zoom " +
                                     num_text(g.zoom[i]) + ", focus " + num_text(g.focus[j]) +
                                     ": the settings are not a rectilinear grid (" + std::to_string(g.nz()) +
                                     " zoom x " + std::to_string(g.nf()) + " focus values need " +
                                     std::to_string(g.nz() * g.nf()) + " rows, found " +
                                     std::to_string(csv.rows.size()) + ")");
    const size_t nodes = g.nz() * g.nf();
    g.values.assign(g.channels.size(), std::vector<double>(nodes));
    g.sigma.assign(g.channels.size(), {});
    for (size_t k = 0; k < g.channels.size(); k++)
        if (csv.has_sigma[k])
            g.sigma[k].assign(nodes, 0);
    g.line.assign(nodes, 0);
    for (size_t i = 0; i < g.nz(); i++)
        for (size_t j = 0; j < g.nf(); j++) {
            auto it = at.find({g.zoom[i], g.focus[j]});
            if (it == at.end())
                throw InputError(csv.source + ": columns 1-2 (zoom,focus): missing node zoom " +
                                 num_text(g.zoom[i]) + ", focus " + num_text(g.focus[j]) +
                                 ": the settings are not a rectilinear grid (" +
                                 std::to_string(g.nz()) + " zoom x " + std::to_string(g.nf()) +
                                 " focus values need " + std::to_string(nodes) + " rows, found " +
                                 std::to_string(csv.rows.size()) + ")");
            const GridRow &row = csv.rows[it->second];
            const size_t n = g.node(i, j);
            g.line[n] = row.line;
            for (size_t k = 0; k < g.channels.size(); k++) {
                g.values[k][n] = row.values[k];
                if (csv.has_sigma[k])
                    g.sigma[k][n] = row.sigmas[k];
            }
        }
    return g;
}

// Keeps the nodes for which keep(i, j) holds, with the given axes.
template <class Keep>
static Grid subgrid(const Grid &g, std::vector<double> zoom, std::vector<double> focus, Keep keep)
{
    Grid out;
    out.source = g.source;
    out.channels = g.channels;
    out.value_column = g.value_column;
    out.zoom = std::move(zoom);
    out.focus = std::move(focus);
    out.values.assign(g.channels.size(), {});
    out.sigma.assign(g.channels.size(), {});
    for (size_t i = 0; i < g.nz(); i++)
        for (size_t j = 0; j < g.nf(); j++) {
            if (!keep(i, j))
                continue;
            const size_t n = g.node(i, j);
            out.line.push_back(g.line[n]);
            for (size_t k = 0; k < g.channels.size(); k++) {
                out.values[k].push_back(g.values[k][n]);
                if (!g.sigma[k].empty())
                    out.sigma[k].push_back(g.sigma[k][n]);
            }
        }
    return out;
}

Grid without_zoom_row(const Grid &g, size_t i)
{
    std::vector<double> z = g.zoom;
    z.erase(z.begin() + long(i));
    return subgrid(g, z, g.focus, [i](size_t a, size_t) { return a != i; });
}

Grid without_focus_column(const Grid &g, size_t j)
{
    std::vector<double> f = g.focus;
    f.erase(f.begin() + long(j));
    return subgrid(g, g.zoom, f, [j](size_t, size_t b) { return b != j; });
}

} // namespace zc::table
