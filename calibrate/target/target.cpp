#include "target/target.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <sstream>

#include <opencv2/core.hpp>

#include "cli/args.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/limits.h"
#include "io/output_file.h"

namespace zc {

namespace {

const char *const kKindNames[] = {"cube", "grid", "chessboard", "circles", "acircles"};

std::string grid_id(int i, int j) { return std::to_string(i) + "_" + std::to_string(j); }

// Parity of a possibly negative integer: 0 even, 1 odd.
int parity(long n) { return static_cast<int>(((n % 2) + 2) % 2); }

void require(bool ok, const std::string &what)
{
    if (!ok)
        throw UsageError("target: " + what);
}

void resolve_defaults(TargetKind kind, TargetParams &p)
{
    auto def = [](double &v, double d) { if (v == 0) v = d; };
    auto defi = [](int &v, int d) { if (v == 0) v = d; };
    switch (kind) {
    case TargetKind::cube:
        def(p.size, 400);
        def(p.spacing, 50);
        def(p.line_width, 4);
        break;
    case TargetKind::grid:
        defi(p.rows, 9);
        defi(p.cols, 11);
        def(p.spacing, 20);
        def(p.line_width, 2);
        def(p.feature, p.spacing / 4);
        break;
    case TargetKind::chessboard:
        defi(p.rows, 6);
        defi(p.cols, 9);
        def(p.spacing, 20);
        break;
    case TargetKind::circles:
        defi(p.rows, 4);
        defi(p.cols, 5);
        def(p.spacing, 20);
        def(p.feature, 0.3 * p.spacing);
        break;
    case TargetKind::acircles:
        defi(p.rows, 11);
        defi(p.cols, 4);
        def(p.spacing, 20);
        def(p.feature, 0.35 * p.spacing);
        break;
    }
}

void validate(TargetKind kind, const TargetParams &p)
{
    require(std::isfinite(p.spacing) && p.spacing > 0, "spacing must be > 0");
    require(std::isfinite(p.line_width) && p.line_width >= 0, "line width must be >= 0");
    require(std::isfinite(p.feature) && p.feature >= 0, "feature size must be >= 0");
    require(std::isfinite(p.size) && p.size >= 0, "size must be >= 0");
    if (kind == TargetKind::cube) {
        require(p.line_width > 0 && p.line_width < p.spacing / 2, "cube line width must be in (0, spacing/2)");
        require(p.size >= 2 * p.spacing, "cube size must be at least two spacings");
        // 200 lines a face: 3 x 200^2 = 120,000 control points, far above any real cube (the
        // paper's has 9 a face). 1000 allowed 3 million, whose generation alone took 8.6 s
        // (found by the fuzz harness with size_mm 9403, spacing_mm 12).
        require(p.size / p.spacing <= 200, "cube: too many lines (size / spacing must be <= 200)");
        return;
    }
    int min_rc = kind == TargetKind::grid ? 3 : 2;
    require(p.rows >= min_rc && p.cols >= min_rc,
            "rows and cols must be >= " + std::to_string(min_rc));
    // 300 x 300 = 90,000 control points, far above any real board.
    require(p.rows <= 300 && p.cols <= 300, "rows and cols must be <= 300");
    if (kind == TargetKind::grid) {
        require(p.line_width > 0 && p.line_width < p.spacing / 2, "grid line width must be in (0, spacing/2)");
        require(p.feature > 0 && p.feature < (p.spacing - p.line_width) / 2,
                "grid dot radius must fit inside a cell");
    }
    if (kind == TargetKind::circles)
        require(p.feature > 0 && p.feature < p.spacing / 2, "circle radius must be in (0, spacing/2)");
    if (kind == TargetKind::acircles)
        require(p.feature > 0 && p.feature < p.spacing * std::sqrt(2.0) / 2,
                "circle radius must be in (0, spacing*sqrt(2)/2)");
}

Face plane_face(double umin, double umax, double vmin, double vmax)
{
    Face f;
    f.name = "XY";
    f.O = {0, 0, 0};
    f.U = {1, 0, 0};
    f.V = {0, 1, 0};
    f.umin = umin;
    f.umax = umax;
    f.vmin = vmin;
    f.vmax = vmax;
    return f;
}

// Distance to the nearest multiple of s.
double dist_to_line(double u, double s) { return std::fabs(u - s * std::round(u / s)); }

} // namespace

const char *kind_name(TargetKind kind) { return kKindNames[static_cast<int>(kind)]; }

TargetKind kind_from_name(const std::string &name)
{
    for (int i = 0; i < 5; i++)
        if (name == kKindNames[i])
            return static_cast<TargetKind>(i);
    throw UsageError("unknown target kind '" + name + "' (cube, grid, chessboard, circles, acircles)");
}

Vec3 Target::face_point(int face, double u, double v) const
{
    const Face &f = faces[face];
    return {f.O[0] + u * f.U[0] + v * f.V[0], f.O[1] + u * f.U[1] + v * f.V[1],
            f.O[2] + u * f.U[2] + v * f.V[2]};
}

int Target::find(const std::string &id) const
{
    for (size_t i = 0; i < points.size(); i++)
        if (points[i].id == id)
            return static_cast<int>(i);
    return -1;
}

double Target::reflectance(int face, double u, double v) const
{
    const TargetParams &p = params;
    const double s = p.spacing, hw = p.line_width / 2;
    switch (kind) {
    case TargetKind::cube:
        return (dist_to_line(u, s) <= hw || dist_to_line(v, s) <= hw) ? 1.0 : 0.0;
    case TargetKind::grid: {
        double len_u = (p.cols - 1) * s, len_v = (p.rows - 1) * s;
        // lines run one spacing past the outer crossings, so that a fit window around an
        // outer crossing (at most 0.8 spacing, detect.cpp) sees no line end
        bool in_u = u >= -s && u <= len_u + s, in_v = v >= -s && v <= len_v + s;
        if (in_v && u >= -hw && u <= len_u + hw && dist_to_line(u, s) <= hw)
            return 1.0;
        if (in_u && v >= -hw && v <= len_v + hw && dist_to_line(v, s) <= hw)
            return 1.0;
        double cu = (p.cols / 2 - 0.5) * s, cv = (p.rows / 2 - 0.5) * s;
        return ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= p.feature * p.feature) ? 1.0 : 0.0;
    }
    case TargetKind::chessboard: {
        if (u < -s || v < -s || u > p.cols * s || v > p.rows * s)
            return 1.0; // white margin
        long a = static_cast<long>(std::floor(v / s)), b = static_cast<long>(std::floor(u / s));
        return parity(a + b) == 0 ? 0.0 : 1.0;
    }
    case TargetKind::circles:
    case TargetKind::acircles: {
        // Nearest lattice points: row i near v/s, column j from the row's offset.
        double r2 = p.feature * p.feature;
        long i0 = std::lround(v / s);
        for (long i = i0 - 1; i <= i0 + 1; i++) {
            if (i < 0 || i >= p.rows)
                continue;
            bool asym = kind == TargetKind::acircles;
            double off = asym ? static_cast<double>(parity(i)) : 0.0, step = asym ? 2.0 : 1.0;
            long j = std::lround((u / s - off) / step);
            if (j < 0 || j >= p.cols)
                continue;
            double du = u - (step * j + off) * s, dv = v - i * s;
            if (du * du + dv * dv <= r2)
                return 0.0;
        }
        (void)face;
        return 1.0;
    }
    }
    return 0.0;
}

Target make_target(TargetKind kind, TargetParams p)
{
    resolve_defaults(kind, p);
    validate(kind, p);
    Target t;
    t.kind = kind;
    t.params = p;
    const double s = p.spacing;
    if (kind == TargetKind::cube) {
        p.rows = p.cols = 0;
        t.params = p;
        const Vec3 ex = {1, 0, 0}, ey = {0, 1, 0}, ez = {0, 0, 1};
        const char *names[3] = {"XY", "YZ", "ZX"};
        const Vec3 us[3] = {ex, ey, ez}, vs[3] = {ey, ez, ex};
        int n = static_cast<int>(std::floor(p.size / s + 1e-9));
        for (int f = 0; f < 3; f++) {
            Face face;
            face.name = names[f];
            face.U = us[f];
            face.V = vs[f];
            face.umax = face.vmax = p.size;
            t.faces.push_back(face);
        }
        for (int f = 0; f < 3; f++)
            for (int l = 1; l <= n; l++)
                for (int k = 1; k <= n; k++) {
                    if (k * s > p.size - s / 2 || l * s > p.size - s / 2)
                        continue;
                    ControlPoint c;
                    c.id = std::string(names[f]) + "_" + std::to_string(k) + "_" + std::to_string(l);
                    c.face = f;
                    c.row = l;
                    c.col = k;
                    c.X = t.face_point(f, k * s, l * s);
                    t.points.push_back(c);
                }
        return t;
    }
    double umax = (p.cols - 1) * s, vmax = (p.rows - 1) * s, margin = s;
    if (kind == TargetKind::acircles)
        umax = (2 * (p.cols - 1) + 1) * s;
    if (kind == TargetKind::chessboard || kind == TargetKind::grid)
        margin = 2 * s;
    t.faces.push_back(plane_face(-margin, umax + margin, -margin, vmax + margin));
    for (int i = 0; i < p.rows; i++)
        for (int j = 0; j < p.cols; j++) {
            ControlPoint c;
            c.id = grid_id(i, j);
            c.row = i;
            c.col = j;
            double x = (kind == TargetKind::acircles ? 2 * j + i % 2 : j) * s;
            c.X = {x, i * s, 0};
            t.points.push_back(c);
        }
    return t;
}

std::string format_target(const Target &t)
{
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs.writeComment("zoomcal calibration target: world coordinates in mm");
    fs << "kind" << kind_name(t.kind);
    if (t.kind != TargetKind::cube)
        fs << "rows" << t.params.rows << "cols" << t.params.cols;
    fs << "spacing_mm" << t.params.spacing;
    if (t.kind == TargetKind::cube || t.kind == TargetKind::grid)
        fs << "line_width_mm" << t.params.line_width;
    if (t.kind == TargetKind::grid)
        fs << "dot_radius_mm" << t.params.feature;
    if (t.kind == TargetKind::circles || t.kind == TargetKind::acircles)
        fs << "circle_radius_mm" << t.params.feature;
    if (t.kind == TargetKind::cube)
        fs << "size_mm" << t.params.size;
    fs << "points" << "[";
    for (const ControlPoint &c : t.points)
        fs << "{:" << "id" << c.id << "X" << c.X[0] << "Y" << c.X[1] << "Z" << c.X[2] << "}";
    fs << "]";
    return fs.releaseAndGetString();
}

void write_target(const std::string &path, const Target &t)
{
    io::write_file_atomic(path, format_target(t));
}

namespace {

// TARGET.yaml is read by zoomcal's own parser of the subset format_target writes (OpenCV's
// FileStorage YAML reader loops forever on some malformed inputs, found by fuzzing):
//   optional "%YAML:1.0" and "---" lines, "#" comments, blank lines;
//   top-level "key: value" lines (no indentation);
//   "points:" then one indented "- { id: "ID", X: x, Y: y, Z: z }" line per point
//   (OpenCV writes "id:"ID"" without blanks; both are accepted), or "points: []".
struct Field {
    std::string value;
    int line = 0;
};
struct PointLine {
    std::map<std::string, Field> values;
    int line = 0;
};

std::string unquote(const std::string &v)
{
    std::string t = cli::trim(v);
    if (t.size() >= 2 && ((t.front() == '"' && t.back() == '"') || (t.front() == '\'' && t.back() == '\'')))
        return t.substr(1, t.size() - 2);
    return t;
}

void split_key_value(const std::string &text, std::string &key, std::string &value)
{
    size_t c = text.find(':');
    if (c == std::string::npos) {
        key = cli::trim(text);
        value.clear();
        return;
    }
    key = cli::trim(text.substr(0, c));
    value = cli::trim(text.substr(c + 1));
}

void parse_lines(const std::string &text, const std::string &source, std::map<std::string, Field> &top,
                 std::vector<PointLine> &points)
{
    std::istringstream in(text);
    std::string raw;
    int lineno = 0;
    bool in_points = false;
    while (std::getline(in, raw)) {
        lineno++;
        const std::string where = source + ":" + std::to_string(lineno);
        std::string line = cli::trim(raw);
        if (line.empty() || line[0] == '#' || (lineno <= 2 && (line.rfind("%YAML", 0) == 0 || line == "---")))
            continue;
        bool indented = raw[0] == ' ' || raw[0] == '\t';
        if (indented && in_points) {
            if (line.size() < 2 || line[0] != '-')
                throw InputError(where + ": expected a point '- { id: ..., X: ..., Y: ..., Z: ... }'");
            std::string body = cli::trim(line.substr(1));
            if (body.size() < 2 || body.front() != '{' || body.back() != '}')
                throw InputError(where + ": a point must be written { id: ..., X: ..., Y: ..., Z: ... }");
            PointLine pl;
            pl.line = lineno;
            for (const std::string &item : cli::split(body.substr(1, body.size() - 2), ',')) {
                std::string k, v;
                split_key_value(item, k, v);
                if (k.empty() && v.empty())
                    continue;
                if (k != "id" && k != "X" && k != "Y" && k != "Z")
                    throw InputError(where + ": unknown point field '" + k + "' (id, X, Y, Z)");
                if (pl.values.count(k))
                    throw InputError(where + ": point field '" + k + "' given twice");
                pl.values[k] = Field{unquote(v), lineno};
            }
            points.push_back(pl);
            continue;
        }
        if (indented)
            throw InputError(where + ": unexpected indented line");
        std::string k, v;
        split_key_value(line, k, v);
        if (line.find(':') == std::string::npos)
            throw InputError(where + ": expected 'key: value'");
        static const char *const known[] = {"kind", "rows", "cols", "spacing_mm", "line_width_mm", "dot_radius_mm",
                                            "circle_radius_mm", "size_mm", "points"};
        if (std::find(std::begin(known), std::end(known), k) == std::end(known))
            throw InputError(where + ": unknown field '" + k + "'");
        if (top.count(k))
            throw InputError(where + ": field '" + k + "' given twice");
        in_points = k == "points";
        if (in_points && !v.empty() && v != "[]")
            throw InputError(where + ": 'points' must be followed by one '- { ... }' line per point");
        top[k] = Field{unquote(v), lineno};
    }
}

double number_field(const Field &f, const std::string &source, const std::string &name)
{
    auto v = cli::parse_real(f.value);
    if (!v)
        throw InputError(source + ":" + std::to_string(f.line) + ": field '" + name + "' must be a finite number");
    return *v;
}

double optional_length(const std::map<std::string, Field> &top, const char *key, const std::string &source)
{
    auto it = top.find(key);
    if (it == top.end())
        return 0;
    double v = number_field(it->second, source, key);
    if (v <= 0)
        throw InputError(source + ":" + std::to_string(it->second.line) + ": field '" + key + "' must be > 0");
    return v;
}

int count_field(const std::map<std::string, Field> &top, const char *key, const std::string &source)
{
    auto it = top.find(key);
    if (it == top.end())
        throw InputError(source + ": missing field '" + std::string(key) + "'");
    auto v = cli::parse_integer(it->second.value);
    if (!v || *v < -1000000 || *v > 1000000)
        throw InputError(source + ":" + std::to_string(it->second.line) + ": field '" + key + "' must be an integer");
    return static_cast<int>(*v);
}

} // namespace

Target parse_target(const std::string &text, const std::string &source)
{
    if (cli::trim(text).empty())
        throw InputError(source + ": empty file");
    if (text.find('\0') != std::string::npos)
        throw InputError(source + ": not a YAML text file (contains NUL bytes)");
    std::map<std::string, Field> top;
    std::vector<PointLine> pts;
    parse_lines(text, source, top, pts);
    auto kn = top.find("kind");
    if (kn == top.end() || kn->second.value.empty())
        throw InputError(source + ": missing field 'kind'");
    TargetKind kind;
    try {
        kind = kind_from_name(kn->second.value);
    } catch (const UsageError &e) {
        throw InputError(source + ":" + std::to_string(kn->second.line) + ": field 'kind': " + e.what());
    }
    TargetParams p;
    if (kind != TargetKind::cube) {
        p.rows = count_field(top, "rows", source);
        p.cols = count_field(top, "cols", source);
    }
    if (!top.count("spacing_mm"))
        throw InputError(source + ": missing field 'spacing_mm'");
    p.spacing = optional_length(top, "spacing_mm", source);
    p.line_width = optional_length(top, "line_width_mm", source);
    p.feature = optional_length(top, kind == TargetKind::grid ? "dot_radius_mm" : "circle_radius_mm", source);
    p.size = optional_length(top, "size_mm", source);
    Target t;
    try {
        t = make_target(kind, p);
    } catch (const UsageError &e) {
        throw InputError(source + ": " + e.what());
    }
    std::set<std::string> seen;
    for (const PointLine &pl : pts) {
        std::string where = source + ":" + std::to_string(pl.line);
        auto idn = pl.values.find("id");
        if (idn == pl.values.end() || idn->second.value.empty())
            throw InputError(where + ": point without 'id'");
        const std::string &id = idn->second.value;
        int k = t.find(id);
        if (k < 0)
            throw InputError(where + ": a " + std::string(kind_name(kind)) + " of this size has no point '" + id + "'");
        if (!seen.insert(id).second)
            throw InputError(where + ": point '" + id + "' listed twice");
        const char *axes[3] = {"X", "Y", "Z"};
        for (int a = 0; a < 3; a++) {
            auto v = pl.values.find(axes[a]);
            if (v == pl.values.end())
                throw InputError(where + ": point '" + id + "' has no '" + axes[a] + "'");
            t.points[k].X[a] = number_field(v->second, where, axes[a]);
        }
    }
    return t;
}

Target read_target(const std::string &path) { return parse_target(io::read_file_bounded(path, true), path); }

} // namespace zc
