// The one CSV reader and writer of the host tool (OBS.csv, GRID.csv, capture manifests),
// RFC 4180 with the project's additions:
//   - records end at LF, CRLF or CR; a UTF-8 byte-order mark at the start is skipped;
//   - a field in double quotes may hold commas, newlines and quotes (written twice: "");
//     a quoted field is taken verbatim, an unquoted one without its leading and trailing
//     blanks (space, tab);
//   - a line whose first character is '#' (outside quotes) is a comment, kept apart with its
//     line number; blank lines are skipped;
//   - bounded (InputLimits): the text's size, one record's length and the number of records.
// Errors are zc::InputError "SOURCE:LINE:COLUMN: what is wrong" (1-based; the column counts
// bytes), for a quote inside an unquoted field, text after a closing quote, a quote never
// closed (at the position of the opening quote), a NUL byte, and the limits.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "io/limits.h"

namespace zc::io {

struct CsvRecord {
    std::vector<std::string> fields;
    std::vector<int> columns; // 1-based column where each field starts
    int line = 0;             // 1-based line where the record starts
};

struct CsvComment {
    std::string text; // after the '#', without the line end
    int line = 0;
};

struct CsvDocument {
    std::vector<CsvRecord> records; // the header first, when the file has one
    std::vector<CsvComment> comments;
};

// Parses `text`; `source` names it in messages. Throws InputError as above.
CsvDocument parse_csv(std::string_view text, const std::string &source, const InputLimits &limits = input_limits());

// One record as scan_csv reads it, without a copy of its fields: an unquoted field is a view
// into the text (its blanks trimmed), a quoted one a view into the reader's own buffer. The
// views are valid only during the call that receives the record.
struct CsvRecordView {
    std::vector<std::string_view> fields;
    std::vector<int> columns; // 1-based column where each field starts
    int line = 0;             // 1-based line where the record starts
};

// The same reading as parse_csv (the same records, comments, limits and errors), record by
// record: `on_record` is called for each record in order (what it throws propagates), and the
// comments are appended to `*comments` (may be null). For large files (OBS.csv of tens of
// thousands of observations), where a std::string per field costs more than the parsing.
// `first_line` > 1: `text` is the part of a file that starts at the beginning of that line
// (read on its own, in parallel with the part before it): lines are numbered from it, and a
// UTF-8 byte-order mark is skipped only at line 1. The record limit then counts this part's
// records only.
void scan_csv(std::string_view text, const std::string &source, const InputLimits &limits,
              const std::function<void(const CsvRecordView &)> &on_record, std::vector<CsvComment> *comments,
              int first_line = 1);

// csv_image_size over comments alone (the same rules and messages).
void csv_image_size(const std::vector<CsvComment> &comments, const std::string &source, int *width, int *height);

// The image size of a "# image_size: WxH" comment (OBS.csv and GRID.csv, written by detect and
// grid), pixels; 0 x 0 when there is none. InputError "SOURCE:LINE:1: ..." for a value that is
// not WIDTHxHEIGHT (integers 2 .. 999999), or a second such comment that differs from the first.
void csv_image_size(const CsvDocument &doc, const std::string &source, int *width, int *height);

// "SOURCE:LINE:COLUMN" for messages.
std::string csv_position(const std::string &source, int line, int column);

// One field as written: quoted (quotes doubled) when it holds a comma, a quote, CR or LF,
// leading or trailing blanks, or starts with '#' (which would make the line a comment).
std::string csv_field(std::string_view value);

} // namespace zc::io
