#include "io/observations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "cli/args.h"
#include "cli/command.h"
#include "io/csv.h"
#include "io/limits.h"
#include "io/output_file.h"

namespace zc {

static const char *const kColumns[] = {"image", "point", "X", "Y", "Z", "x", "y", "sigma"};

std::string read_text_file(const std::string &path)
{
    return io::read_file_bounded(path, false); // binary-safe: also reads tables (.zct)
}

namespace {

std::string pos(const std::string &source, const io::CsvRecordView &r, size_t field)
{
    return io::csv_position(source, r.line, field < r.columns.size() ? r.columns[field] : 1);
}

} // namespace

ObservationSet parse_observation_set(const std::string &text, const std::string &source)
{
    ObservationSet set;
    const io::InputLimits &lim = io::input_limits();
    std::vector<Observation> &out = set.observations;
    // One observation per line at most (a line ends at LF, CR or CRLF): reserved once, so the
    // names' views below (into the observations' own strings) stay valid.
    out.reserve(size_t(std::count(text.begin(), text.end(), '\n')) +
                size_t(std::count(text.begin(), text.end(), '\r')) + 1);
    // Point ids per image, as views of the observations' strings (tens of thousands of them).
    std::unordered_map<std::string_view, std::unordered_set<std::string_view>> seen;
    size_t ncols = 0;
    bool header = true;
    std::vector<io::CsvComment> comments;
    io::scan_csv(
        text, source, lim,
        [&](const io::CsvRecordView &rec) {
            const auto &fields = rec.fields;
            if (header) {
                header = false;
                ncols = fields.size();
                if (ncols != 7 && ncols != 8)
                    throw InputError(pos(source, rec, 0) + ": header has " + std::to_string(ncols) +
                                     " columns; it must be image,point,X,Y,Z,x,y[,sigma]");
                for (size_t c = 0; c < ncols; c++)
                    if (fields[c] != kColumns[c])
                        throw InputError(pos(source, rec, c) + ": header column " + std::to_string(c + 1) + " is '" +
                                         std::string(fields[c]) + "', expected '" + kColumns[c] + "'");
                return;
            }
            if (fields.size() != ncols)
                throw InputError(pos(source, rec, std::min(fields.size(), ncols) - 1) + ": " +
                                 std::to_string(fields.size()) + " fields, expected " + std::to_string(ncols) +
                                 " (a name with a comma must be in double quotes)");
            if (fields[0].empty() || fields[1].empty())
                throw InputError(pos(source, rec, fields[0].empty() ? 0 : 1) + ": empty " +
                                 (fields[0].empty() ? "image" : "point"));
            Observation o;
            o.line = rec.line;
            double *dst[5] = {&o.X, &o.Y, &o.Z, &o.x, &o.y};
            for (int c = 0; c < 5; c++) {
                const std::string_view f = fields[size_t(2 + c)];
                auto v = cli::parse_real(f);
                if (!v)
                    throw InputError(pos(source, rec, size_t(2 + c)) + ": column '" + kColumns[2 + c] + "': '" +
                                     std::string(f) + "' " + cli::why_not_real(f));
                *dst[c] = *v;
            }
            if (ncols == 8 && !fields[7].empty()) {
                const std::string_view f = fields[7];
                auto v = cli::parse_real(f);
                const double wt = v ? 1 / (*v * *v) : 0;
                if (!v || !(*v > 0) || !(wt > 0) || !std::isfinite(wt))
                    throw InputError(pos(source, rec, 7) + ": column 'sigma': '" + std::string(f) + "' " +
                                     (!v          ? cli::why_not_real(f)
                                      : !(*v > 0) ? std::string("must be > 0 (px)")
                                                  : std::string("px gives no finite positive weight 1/sigma^2 "
                                                                "(sigma must be in about [1e-150, 1e150])")));
                o.sigma = *v;
            }
            auto it = seen.find(fields[0]);
            if (it == seen.end() && seen.size() >= lim.max_images)
                throw InputError(pos(source, rec, 0) + ": more than the limit of " + std::to_string(lim.max_images) +
                                 " images (raise it with --max-images)");
            o.image.assign(fields[0]);
            o.point.assign(fields[1]);
            out.push_back(std::move(o));
            const Observation &kept = out.back();
            if (it == seen.end())
                it = seen.emplace(std::string_view(kept.image), std::unordered_set<std::string_view>()).first;
            if (!it->second.insert(std::string_view(kept.point)).second)
                throw InputError(pos(source, rec, 1) + ": point '" + kept.point + "' appears twice in image '" +
                                 kept.image + "'");
        },
        &comments);
    io::csv_image_size(comments, source, &set.image_width, &set.image_height);
    if (header)
        throw InputError(source + ": " + (text.empty() ? "empty file" : "no header line") +
                         " (expected image,point,X,Y,Z,x,y[,sigma])");
    return set;
}

std::vector<Observation> parse_observations(const std::string &text, const std::string &source)
{
    return parse_observation_set(text, source).observations;
}

ObservationSet read_observation_set(const std::string &path)
{
    return parse_observation_set(io::read_file_bounded(path, true), path);
}

std::vector<Observation> read_observations(const std::string &path)
{
    return read_observation_set(path).observations;
}

std::string format_observations(const std::vector<Observation> &obs, int image_width, int image_height)
{
    bool with_sigma = false;
    for (const auto &o : obs)
        with_sigma = with_sigma || o.sigma > 0;
    std::string s = "# zoomcal observations: pixels in o-xy (origin lower-left, y up), world in mm\n";
    if (image_width > 0 && image_height > 0)
        s += "# image_size: " + std::to_string(image_width) + "x" + std::to_string(image_height) + "\n";
    s += with_sigma ? "image,point,X,Y,Z,x,y,sigma\n" : "image,point,X,Y,Z,x,y\n";
    char buf[256];
    for (const auto &o : obs) {
        std::snprintf(buf, sizeof buf, ",%.17g,%.17g,%.17g,%.17g,%.17g", o.X, o.Y, o.Z, o.x, o.y);
        s += io::csv_field(o.image) + "," + io::csv_field(o.point) + buf;
        if (with_sigma) {
            if (o.sigma > 0) {
                std::snprintf(buf, sizeof buf, ",%.6g", o.sigma);
                s += buf;
            } else {
                s += ",";
            }
        }
        s += "\n";
    }
    return s;
}

void write_observations(const std::string &path, const std::vector<Observation> &obs, int image_width,
                        int image_height)
{
    io::write_file_atomic(path, format_observations(obs, image_width, image_height));
}

} // namespace zc
