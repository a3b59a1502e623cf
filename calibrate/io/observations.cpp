#include "io/observations.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iterator>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/parallel.h"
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

namespace {

// OBS.csv's records read in order: the header (unless `header` is false: a part of the file after
// it, `ncols` given), then one observation each, checked as they come.
struct ObservationReader {
    const std::string &source;
    const io::InputLimits &lim;
    bool header = true;
    size_t ncols = 0;
    std::vector<Observation> out;
    // Point ids per image, as views of the observations' strings (tens of thousands of them):
    // `out` is reserved once, for one observation per line at most, so they stay valid.
    std::unordered_map<std::string_view, std::unordered_set<std::string_view>> seen;
    std::vector<io::CsvComment> comments;
    std::vector<std::pair<int, int>> columns; // per observation, where its image and point start (track_columns)
    bool track_columns = false;

    ObservationReader(const std::string &src, const io::InputLimits &limits, std::string_view text)
        : source(src), lim(limits)
    {
        // A line ends at LF, CR or CRLF.
        out.reserve(size_t(std::count(text.begin(), text.end(), '\n')) +
                    size_t(std::count(text.begin(), text.end(), '\r')) + 1);
    }

    void read(std::string_view text, int first_line)
    {
        io::scan_csv(
            text, source, lim, [this](const io::CsvRecordView &rec) { record(rec); }, &comments, first_line);
    }

    void record(const io::CsvRecordView &rec)
    {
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
            throw InputError(too_many_images(rec.line, rec.columns[0]));
        o.image.assign(fields[0]);
        o.point.assign(fields[1]);
        out.push_back(std::move(o));
        if (track_columns)
            columns.emplace_back(rec.columns[0], rec.columns[1]);
        const Observation &kept = out.back();
        if (it == seen.end())
            it = seen.emplace(std::string_view(kept.image), std::unordered_set<std::string_view>()).first;
        if (!it->second.insert(std::string_view(kept.point)).second)
            throw InputError(twice(kept, rec.columns[1]));
    }

    std::string too_many_images(int line, int column) const
    {
        return io::csv_position(source, line, column) + ": more than the limit of " + std::to_string(lim.max_images) +
               " images (raise it with --max-images)";
    }

    std::string twice(const Observation &o, int column) const
    {
        return io::csv_position(source, o.line, column) + ": point '" + o.point + "' appears twice in image '" +
               o.image + "'";
    }
};

// Below this size OBS.csv is read on one thread (a second one's start would cost more).
constexpr size_t kParallelBytes = size_t(256) << 10;

// Where OBS.csv `text` can be read in two parts at once: the offset of the second part (the
// beginning of a line near the middle of the records) with its line number and the header's
// column count; 0 when it is read in one (small, a quoted field anywhere, more lines than the
// record limit, or no header in the first half), so that the records, the limits and the first
// error are the same as one reading's.
struct Split {
    size_t offset = 0;
    int line = 0;
    size_t ncols = 0;
};

Split split_of(const std::string &text, const io::InputLimits &lim)
{
    Split sp;
    const size_t n = text.size();
    if (n < kParallelBytes || n > lim.max_input_bytes || text.find('"') != std::string::npos ||
        cli::jobs_for_points(SIZE_MAX) < 2)
        return sp;
    // The header: the first line that is neither a comment nor blank, as scan_csv sees it.
    size_t i = (n >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) ? 3 : 0;
    size_t header_end = 0, ncols = 0;
    while (i < n && i < n / 2) {
        size_t e = i;
        while (e < n && text[e] != '\n' && text[e] != '\r')
            e++;
        const size_t next = e < n ? (text[e] == '\r' && e + 1 < n && text[e + 1] == '\n' ? e + 2 : e + 1) : e;
        bool blank = true;
        for (size_t k = i; k < e && blank; k++)
            blank = text[k] == ' ' || text[k] == '\t';
        if (text[i] != '#' && !blank) {
            ncols = size_t(std::count(text.begin() + long(i), text.begin() + long(e), ',')) + 1;
            header_end = next;
            break;
        }
        i = next;
    }
    if (header_end == 0)
        return sp;
    const size_t lf = text.find('\n', header_end + (n - header_end) / 2);
    if (lf == std::string::npos || lf + 1 >= n)
        return sp;
    // Line ends before the second part: every LF, and every CR not followed by an LF (counted
    // one by one only in a file that has a CR at all). Lines in all: at most LFs + CRs.
    const auto lfs_before = size_t(std::count(text.begin(), text.begin() + long(lf) + 1, '\n'));
    const auto lfs = lfs_before + size_t(std::count(text.begin() + long(lf) + 1, text.end(), '\n'));
    size_t crs = 0, lone_crs_before = 0;
    if (text.find('\r') != std::string::npos)
        for (size_t k = 0; k < n; k++)
            if (text[k] == '\r') {
                crs++;
                if (k < lf && text[k + 1] != '\n')
                    lone_crs_before++;
            }
    const size_t ends = lfs_before + lone_crs_before;
    if (lfs + crs + 1 > lim.max_records || ends + 1 > size_t(INT32_MAX))
        return sp;
    sp.offset = lf + 1;
    sp.line = int(ends) + 1;
    sp.ncols = ncols;
    return sp;
}

} // namespace

bool observations_read_in_parts(const std::string &text) { return split_of(text, io::input_limits()).offset > 0; }

ObservationSet parse_observation_set(const std::string &text, const std::string &source)
{
    ObservationSet set;
    const io::InputLimits &lim = io::input_limits();
    const Split sp = split_of(text, lim);
    if (sp.offset == 0) {
        ObservationReader r(source, lim, text);
        r.read(text, 1);
        io::csv_image_size(r.comments, source, &set.image_width, &set.image_height);
        if (r.header)
            throw InputError(source + ": " + (text.empty() ? "empty file" : "no header line") +
                             " (expected image,point,X,Y,Z,x,y[,sigma])");
        set.observations = std::move(r.out);
        return set;
    }
    // Two parts at once, the second after the header (its column count known). The first part's
    // error is the file's first; else the second part's observations, in order, are checked
    // against the first's (a point of the same image again, the image limit) up to the second
    // part's own error, which comes after them.
    const std::string_view all(text);
    const std::string_view first = all.substr(0, sp.offset), second = all.substr(sp.offset);
    ObservationReader r1(source, lim, first), r2(source, lim, second);
    r2.header = false;
    r2.ncols = sp.ncols;
    r2.track_columns = true;
    std::exception_ptr second_error;
    cli::parallel_for(2, 2, [&](size_t part) {
        if (part == 0) {
            r1.read(first, 1);
            return;
        }
        try {
            r2.read(second, sp.line);
        } catch (const InputError &) {
            second_error = std::current_exception();
        }
    });
    size_t images = r1.seen.size();
    std::unordered_set<std::string_view> new_images;
    for (size_t k = 0; k < r2.out.size(); k++) {
        const Observation &o = r2.out[k];
        auto it = r1.seen.find(o.image);
        if (it == r1.seen.end()) {
            if (new_images.insert(o.image).second && images++ >= lim.max_images)
                throw InputError(r2.too_many_images(o.line, r2.columns[k].first));
        } else if (it->second.count(o.point)) {
            throw InputError(r2.twice(o, r2.columns[k].second));
        }
    }
    if (second_error)
        std::rethrow_exception(second_error);
    r1.comments.insert(r1.comments.end(), r2.comments.begin(), r2.comments.end());
    io::csv_image_size(r1.comments, source, &set.image_width, &set.image_height);
    set.observations = std::move(r1.out);
    set.observations.reserve(set.observations.size() + r2.out.size());
    std::move(r2.out.begin(), r2.out.end(), std::back_inserter(set.observations));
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
