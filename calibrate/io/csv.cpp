#include "io/csv.h"

#include "cli/args.h"
#include "cli/command.h"

namespace zc::io {

std::string csv_position(const std::string &source, int line, int column)
{
    return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

namespace {

bool blank(char c) { return c == ' ' || c == '\t'; }

} // namespace

void scan_csv(std::string_view text, const std::string &source, const InputLimits &limits,
              const std::function<void(const CsvRecordView &)> &on_record, std::vector<CsvComment> *comments,
              int first_line)
{
    if (text.size() > limits.max_input_bytes)
        throw InputError(source + ": " + std::to_string(text.size()) + " bytes, more than the limit of " +
                         std::to_string(limits.max_input_bytes) + " (raise it with --max-input-bytes)");
    size_t i = 0;
    if (first_line <= 1 && text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0)
        i = 3; // UTF-8 byte-order mark
    int line = first_line > 1 ? first_line : 1;
    size_t line_start = i; // offset of the current line's first byte (for columns)
    auto col = [&](size_t at) { return int(at - line_start) + 1; };
    const size_t n = text.size();
    auto end_of_line = [&](size_t at, size_t *next) { // at a CR or LF: the next line's offset
        *next = (text[at] == '\r' && at + 1 < n && text[at + 1] == '\n') ? at + 2 : at + 1;
    };
    // Each field of the record being read: a range of the text (unquoted), or the index of its
    // unescaped copy in `quoted` (the views are made once the record is complete, since the
    // buffer's strings may move while it grows).
    struct Span {
        size_t begin, size;
        long quoted; // -1: text[begin, begin + size)
    };
    std::vector<Span> spans;
    std::vector<std::string> quoted;
    CsvRecordView rec;
    size_t records = 0;
    while (i < n) {
        // Start of a record (or a comment, or a blank line).
        if (text[i] == '#') {
            size_t e = i;
            while (e < n && text[e] != '\n' && text[e] != '\r')
                e++;
            if (e - i > limits.max_line_bytes)
                throw InputError(csv_position(source, line, 1) + ": line longer than the limit of " +
                                 std::to_string(limits.max_line_bytes) + " bytes (raise it with --max-line-bytes)");
            if (comments)
                comments->push_back({std::string(text.substr(i + 1, e - i - 1)), line});
            if (e < n)
                end_of_line(e, &i);
            else
                i = e;
            line++;
            line_start = i;
            continue;
        }
        rec.line = line;
        rec.columns.clear();
        spans.clear();
        size_t nquoted = 0;
        const size_t rec_start = i;
        bool all_blank = true;
        for (;;) { // one field per pass
            rec.columns.push_back(col(i));
            size_t j = i;
            while (j < n && blank(text[j]))
                j++;
            if (j < n && text[j] == '"') {
                const int qline = line, qcol = col(j);
                if (quoted.size() <= nquoted)
                    quoted.emplace_back();
                std::string &value = quoted[nquoted];
                value.clear();
                j++;
                for (;;) {
                    if (j >= n)
                        throw InputError(csv_position(source, qline, qcol) + ": quoted field never closed");
                    const char c = text[j];
                    if (c == '"') {
                        if (j + 1 < n && text[j + 1] == '"') {
                            value += '"';
                            j += 2;
                            continue;
                        }
                        j++;
                        break;
                    }
                    if (c == '\0')
                        throw InputError(csv_position(source, line, col(j)) + ": NUL byte");
                    if (c == '\n' || c == '\r') {
                        size_t next;
                        end_of_line(j, &next);
                        value.append(text.substr(j, next - j));
                        j = next;
                        line++;
                        line_start = j;
                        continue;
                    }
                    value += c;
                    j++;
                }
                while (j < n && blank(text[j]))
                    j++;
                if (j < n && text[j] != ',' && text[j] != '\n' && text[j] != '\r')
                    throw InputError(csv_position(source, line, col(j)) + ": '" + std::string(1, text[j]) +
                                     "' after the closing quote of a field (a quote inside a field is written \"\")");
                all_blank = false;
                spans.push_back({0, 0, long(nquoted++)});
            } else {
                size_t e = i;
                while (e < n && text[e] != ',' && text[e] != '\n' && text[e] != '\r') {
                    if (text[e] == '"')
                        throw InputError(csv_position(source, line, col(e)) +
                                         ": quote inside an unquoted field (quote the whole field and write \"\")");
                    if (text[e] == '\0')
                        throw InputError(csv_position(source, line, col(e)) + ": NUL byte (binary data?)");
                    e++;
                }
                size_t b = i, t = e; // without the leading and trailing blanks
                while (b < t && blank(text[b]))
                    b++;
                while (t > b && blank(text[t - 1]))
                    t--;
                if (t > b)
                    all_blank = false;
                spans.push_back({b, t - b, -1});
                j = e;
            }
            if (j - rec_start > limits.max_line_bytes)
                throw InputError(csv_position(source, rec.line, 1) + ": record longer than the limit of " +
                                 std::to_string(limits.max_line_bytes) + " bytes (raise it with --max-line-bytes)");
            if (j < n && text[j] == ',') {
                i = j + 1;
                continue;
            }
            // End of record.
            if (j < n)
                end_of_line(j, &i);
            else
                i = j;
            line++;
            line_start = i;
            break;
        }
        if (all_blank && spans.size() == 1)
            continue; // a blank line
        if (records >= limits.max_records)
            throw InputError(csv_position(source, rec.line, 1) + ": more than the limit of " +
                             std::to_string(limits.max_records) + " records (raise it with --max-records)");
        records++;
        rec.fields.clear();
        for (const Span &sp : spans)
            rec.fields.push_back(sp.quoted < 0 ? text.substr(sp.begin, sp.size)
                                               : std::string_view(quoted[size_t(sp.quoted)]));
        on_record(rec);
    }
}

CsvDocument parse_csv(std::string_view text, const std::string &source, const InputLimits &limits)
{
    CsvDocument doc;
    scan_csv(
        text, source, limits,
        [&](const CsvRecordView &v) {
            CsvRecord r;
            r.line = v.line;
            r.columns = v.columns;
            r.fields.assign(v.fields.begin(), v.fields.end());
            doc.records.push_back(std::move(r));
        },
        &doc.comments);
    return doc;
}

std::string csv_field(std::string_view v)
{
    bool quote = v.empty() ? false : (blank(v.front()) || blank(v.back()) || v.front() == '#');
    for (char c : v)
        quote = quote || c == ',' || c == '"' || c == '\n' || c == '\r';
    if (!quote)
        return std::string(v);
    std::string out = "\"";
    for (char c : v) {
        if (c == '"')
            out += '"';
        out += c;
    }
    out += '"';
    return out;
}

void csv_image_size(const CsvDocument &doc, const std::string &source, int *width, int *height)
{
    csv_image_size(doc.comments, source, width, height);
}

void csv_image_size(const std::vector<CsvComment> &comments, const std::string &source, int *width, int *height)
{
    *width = *height = 0;
    for (const CsvComment &c : comments) {
        const std::string t = cli::trim(c.text);
        if (t.compare(0, 11, "image_size:") != 0)
            continue;
        const std::string value = cli::trim(t.substr(11));
        const auto size = cli::parse_size(value);
        if (!size)
            throw InputError(csv_position(source, c.line, 1) + ": image_size '" + value +
                             "' is not WIDTHxHEIGHT in pixels (2 .. 999999 each)");
        if (*width > 0 && (*width != size->first || *height != size->second))
            throw InputError(csv_position(source, c.line, 1) + ": a second image_size (" + value +
                             ") differs from the first (" + std::to_string(*width) + "x" + std::to_string(*height) +
                             ")");
        *width = size->first;
        *height = size->second;
    }
}

} // namespace zc::io
