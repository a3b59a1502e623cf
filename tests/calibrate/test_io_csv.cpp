// The CSV reader/writer (io/csv.h), the input limits (io/limits.h) and the observation file's
// RFC 4180 names, image_size comment and messages (io/observations.h).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>


#include "cli/args.h"
#include "cli/command.h"
#include "detect/detect.h"
#include "io/csv.h"
#include "io/image_codec.h"
#include "io/limits.h"
#include "io/observations.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

namespace {

// The InputError message of f(), or "" when it does not throw.
template <class F> std::string error_of(F f)
{
    try {
        f();
    } catch (const InputError &e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string &s, const char *what)
{
    if (s.find(what) == std::string::npos) {
        std::printf("message '%s' lacks '%s'\n", s.c_str(), what);
        return false;
    }
    return true;
}

void rfc4180_quoting_bom_crlf_comments(void **state)
{
    (void)state;
    const std::string text = "\xEF\xBB\xBF# first\r\na, \"b,\"\"c\"\" \r\nd\" ,e\r\n\r\n#x\n  f  ,\"\"\n";
    io::CsvDocument d = io::parse_csv(text, "t.csv");
    assert_int_equal(d.records.size(), 2);
    assert_int_equal(d.records[0].fields.size(), 3);
    assert_string_equal(d.records[0].fields[0].c_str(), "a");
    assert_string_equal(d.records[0].fields[1].c_str(), "b,\"c\" \r\nd");
    assert_string_equal(d.records[0].fields[2].c_str(), "e");
    assert_int_equal(d.records[0].line, 2);
    assert_int_equal(d.records[0].columns[2], 5); // "d\" ,e": the third field starts on line 3, column 5
    assert_int_equal(d.records[1].line, 6);
    assert_string_equal(d.records[1].fields[0].c_str(), "f");
    assert_string_equal(d.records[1].fields[1].c_str(), "");
    assert_int_equal(d.comments.size(), 2);
    assert_string_equal(d.comments[0].text.c_str(), " first");
    assert_int_equal(d.comments[1].line, 5);
    // Writing: quoted exactly when needed, and what is written reads back.
    assert_string_equal(io::csv_field("plain.png").c_str(), "plain.png");
    assert_string_equal(io::csv_field("a,b").c_str(), "\"a,b\"");
    assert_string_equal(io::csv_field("#x").c_str(), "\"#x\"");
    assert_string_equal(io::csv_field("say \"hi\"").c_str(), "\"say \"\"hi\"\"\"");
    const std::string odd = " new\nline, \"q\" ";
    io::CsvDocument back = io::parse_csv(io::csv_field(odd) + ",x\n", "w.csv");
    assert_int_equal(back.records.size(), 1);
    assert_string_equal(back.records[0].fields[0].c_str(), odd.c_str());
}

void errors_name_line_and_column(void **state)
{
    (void)state;
    assert_true(contains(error_of([] { io::parse_csv("a,b\nc,d\"e\n", "q.csv"); }), "q.csv:2:4: quote inside"));
    assert_true(contains(error_of([] { io::parse_csv("a,\"b\"x\n", "q.csv"); }), "q.csv:1:6: 'x' after the closing"));
    assert_true(contains(error_of([] { io::parse_csv("a\nb,\"never\nclosed\n", "q.csv"); }),
                         "q.csv:2:3: quoted field never closed"));
    io::InputLimits lim;
    lim.max_line_bytes = 10;
    assert_true(contains(error_of([&] { io::parse_csv("a,b\n0123456789,x\n", "q.csv", lim); }),
                         "q.csv:2:1: record longer than the limit of 10 bytes (raise it with --max-line-bytes)"));
    lim = io::InputLimits();
    lim.max_records = 2;
    assert_true(contains(error_of([&] { io::parse_csv("a\nb\nc\n", "q.csv", lim); }),
                         "q.csv:3:1: more than the limit of 2 records"));
}

const char *const kHeader = "image,point,X,Y,Z,x,y,sigma\n";

void observation_messages_say_the_real_problem(void **state)
{
    (void)state;
    auto msg = [](const std::string &text) { return error_of([&] { parse_observations(text, "o.csv"); }); };
    // A BOM is not part of the first column's name.
    ObservationSet s = parse_observation_set("\xEF\xBB\xBFimage,point,X,Y,Z,x,y\nimg,p,1,2,3,4,5\n", "o.csv");
    assert_int_equal(s.observations.size(), 1);
    assert_true(contains(msg(std::string(kHeader) + "i,p,0,0,0,1,2,1e300\n"), "o.csv:2:15: column 'sigma': '1e300' px gives no finite"));
    assert_true(contains(msg(std::string(kHeader) + "i,p,0,0,0,1,2,1e-320\n"), "'1e-320' is too close to zero"));
    assert_true(contains(msg(std::string(kHeader) + "i,p,0,0,0,1e999,2,\n"), "o.csv:2:11: column 'x': '1e999' is out of the range"));
    assert_true(contains(msg(std::string(kHeader) + "i,p,0,0,0,abc,2,\n"), "'abc' is not a number"));
    assert_true(contains(msg(std::string(kHeader) + "i,p,0,0,0,1,2,-1\n"), "must be > 0"));
    assert_true(contains(msg(std::string(kHeader) + "a,b,c\n"), "o.csv:2:5: 3 fields, expected 8"));
    assert_true(contains(msg(""), "o.csv: empty file"));
    assert_true(contains(msg("# only a comment\n"), "o.csv: no header line"));
    assert_true(contains(msg("# image_size: 640x\nimage,point,X,Y,Z,x,y\n"), "o.csv:1:1: image_size '640x'"));
    // A directory and binary data are named as such.
    assert_true(contains(error_of([] { read_observations("/tmp"); }), "/tmp: is a directory"));
    assert_true(contains(error_of([] { read_observations("/dev/zero"); }), "/dev/zero: binary data (a NUL byte at offset 0)"));
}

void names_with_commas_hashes_and_newlines_round_trip_with_the_image_size(void **state)
{
    (void)state;
    std::vector<Observation> obs(3);
    const char *names[3] = {"a,b.png", "#c.png", "line\nbreak.png"};
    for (int k = 0; k < 3; k++) {
        obs[k].image = names[k];
        obs[k].point = "0_" + std::to_string(k);
        obs[k].x = 10.25 + k;
        obs[k].y = 0.1 * k;
        obs[k].sigma = 0.02;
    }
    const std::string text = format_observations(obs, 640, 512);
    assert_non_null(std::strstr(text.c_str(), "# image_size: 640x512\n"));
    ObservationSet back = parse_observation_set(text, "rt.csv");
    assert_int_equal(back.image_width, 640);
    assert_int_equal(back.image_height, 512);
    assert_int_equal(back.observations.size(), 3);
    for (int k = 0; k < 3; k++) {
        assert_string_equal(back.observations[k].image.c_str(), names[k]);
        assert_true(back.observations[k].x == obs[k].x);
    }
    // Old files (no image_size) still read, with the size unknown.
    ObservationSet old = parse_observation_set("image,point,X,Y,Z,x,y\nimg,p,1,2,3,4,5\n", "old.csv");
    assert_int_equal(old.image_width, 0);
    assert_int_equal(old.observations.size(), 1);
}

// A PNG of `w` x `h` grey pixels whose IHDR is valid and whose (one) IDAT holds the first rows
// only: enough for a header check; decoding it would need w * h bytes.
std::string png_header_file(uint32_t w, uint32_t h)
{
    auto be = [](std::string &s, uint32_t v) {
        for (int k = 3; k >= 0; k--)
            s += char((v >> (8 * k)) & 0xff);
    };
    auto crc32 = [](const std::string &d) { // PNG's CRC (ISO 3309), bitwise
        uint32_t c = 0xffffffffu;
        for (unsigned char b : d) {
            c ^= b;
            for (int k = 0; k < 8; k++)
                c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1)));
        }
        return c ^ 0xffffffffu;
    };
    auto chunk = [&](std::string &out, const char *type, const std::string &data) {
        be(out, uint32_t(data.size()));
        std::string td = std::string(type) + data;
        out += td;
        be(out, crc32(td));
    };
    std::string out("\x89PNG\r\n\x1a\n", 8), ihdr;
    be(ihdr, w);
    be(ihdr, h);
    ihdr += std::string("\x08\x00\x00\x00\x00", 5); // 8-bit grey, deflate, no filter, no interlace
    chunk(out, "IHDR", ihdr);
    // A zlib stream of one stored block: the first row (filter byte + w zero pixels), not final.
    const uint16_t len = uint16_t(std::min<uint32_t>(w + 1, 65535));
    std::string z("\x78\x01", 2);
    z += char(0); // BFINAL 0, stored
    z += char(len & 0xff);
    z += char(len >> 8);
    z += char(~len & 0xff);
    z += char((~len >> 8) & 0xff);
    z += std::string(len, '\0');
    chunk(out, "IDAT", z);
    chunk(out, "IEND", "");
    return out;
}

void a_huge_image_is_refused_from_its_header_within_2_s(void **state)
{
    (void)state;
    char path[] = "/tmp/zc_huge_XXXXXX.png";
    int fd = mkstemps(path, 4);
    assert_true(fd >= 0);
    const std::string png = png_header_file(20000, 20000);
    assert_int_equal(write(fd, png.data(), png.size()), ssize_t(png.size()));
    close(fd);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string m = error_of([&] { read_image(path); });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    unlink(path);
    std::printf("20000 x 20000 PNG refused in %.4f s: %s\n", s, m.c_str());
    assert_true(contains(m, "image is 20000x20000 = 400000000 pixels, above the limit of 200000000"));
    assert_true(contains(m, "--max-image-pixels"));
    // The bound the brief sets: answered within 2 s (the header check reads 512 bytes; decoding
    // would allocate 400 MB and take seconds).
    assert_true(s < 2.0);
    // PGM headers are read too (comments allowed); other formats are refused by name.
    const io::ImageHeader hd = io::image_header_of("P5\n# c\n30000 20000\n255\n", "x.pgm");
    assert_int_equal(hd.width, 30000);
    assert_int_equal(hd.height, 20000);
    bool refused = false;
    try {
        io::image_header_of("GIF89a", "x.gif");
    } catch (const InputError &e) {
        refused = contains(e.what(), "not a PNG, JPEG or PGM");
    }
    assert_true(refused);
}

// parse_real's fast path (from_chars) must give what strtod's rules give for every spelling:
// the same double (bit for bit, the sign of zero included) or the same refusal.
void parse_real_agrees_with_strtod(void **state)
{
    (void)state;
    const char *cases[] = {"0", "-0", "0.0", "-0.000", ".0", "0.", "0e5", "0e-400", "-0E+12", " 0 ", "\t0\t",
                           "1", "-2.5", "1e-300", "1e-400", "4.9e-324", "2.2250738585072014e-308", "1e308",
                           "1e400", "-1e400", "+1", "+0", "0x1p3", "0x0", "nan", "inf", "-", ".", "e5", "0e",
                           "00", "-00.0e-0", "0.5e-320", "1.7976931348623157e308", "12abc", ""};
    for (const char *c : cases) {
        const std::string t = cli::trim(c);
        char *end = nullptr;
        errno = 0;
        const double ref = std::strtod(t.c_str(), &end);
        const bool ok = !t.empty() && end == t.c_str() + t.size() && errno != ERANGE && std::isfinite(ref);
        const auto v = cli::parse_real(c);
        if (bool(v) != ok || (v && std::memcmp(&*v, &ref, sizeof ref) != 0))
            std::printf("parse_real('%s'): %s %.17g, strtod: %s %.17g\n", c, v ? "value" : "refused", v ? *v : 0.0,
                        ok ? "value" : "refused", ref);
        assert_true(bool(v) == ok);
        if (v)
            assert_memory_equal(&*v, &ref, sizeof ref);
    }
}

// scan_csv gives parse_csv's records as views; the observations read through it keep their
// names when the lines end at a CR alone (the reader reserves one observation per line ending
// of any kind: its duplicate check keeps views of the names).
void scan_csv_views_and_cr_only_observations(void **state)
{
    (void)state;
    const std::string text = "h1, h2 ,\"h,3\"\n#c\r x ,\"q\"\"\"\r\n\n";
    const io::CsvDocument d = io::parse_csv(text, "s.csv");
    std::vector<io::CsvComment> comments;
    size_t k = 0;
    io::scan_csv(
        text, "s.csv", io::input_limits(),
        [&](const io::CsvRecordView &r) {
            assert_true(k < d.records.size());
            assert_int_equal(r.line, d.records[k].line);
            assert_int_equal(r.fields.size(), d.records[k].fields.size());
            for (size_t f = 0; f < r.fields.size(); f++) {
                assert_true(r.fields[f] == d.records[k].fields[f]);
                assert_int_equal(r.columns[f], d.records[k].columns[f]);
            }
            k++;
        },
        &comments);
    assert_int_equal(k, 2);
    assert_string_equal(d.records[1].fields[1].c_str(), "q\"");
    assert_int_equal(comments.size(), 1);
    assert_int_equal(comments[0].line, 2);
    // 300 images of 8 points, CR line ends, one name quoted. The names are short, so they live
    // inside the strings (no heap buffer a move would hand over): had the reader reserved too few
    // observations, the vector's growth would leave the hash sets' views dangling (ASan).
    std::string obs = "# image_size: 640x480\rimage,point,X,Y,Z,x,y,sigma\r";
    char line[200];
    for (int i = 0; i < 300; i++)
        for (int p = 0; p < 8; p++) {
            std::snprintf(line, sizeof line, "%si%03d%s,p%d,%d,%d,0,%d.5,%d.25,0.1\r",
                          i == 7 ? "\"" : "", i, i == 7 ? ",q\"" : "", p, p, i, 10 + p, 20 + i);
            obs += line;
        }
    const ObservationSet set = parse_observation_set(obs, "cr.csv");
    assert_int_equal(set.observations.size(), 2400);
    assert_int_equal(set.image_width, 640);
    assert_string_equal(set.observations[2399].image.c_str(), "i299");
    assert_string_equal(set.observations[7 * 8 + 3].image.c_str(), "i007,q");
    assert_string_equal(set.observations[5].point.c_str(), "p5");
    assert_int_equal(set.observations[5].line, 2 + 5 + 1);
    // A point repeated in an image far into the file is still found (the views stayed valid).
    const std::string dup = obs + "i150,p3,1,1,0,1,1,0.1\r";
    assert_true(contains(error_of([&] { parse_observation_set(dup, "cr.csv"); }),
                         "cr.csv:2403:6: point 'p3' appears twice in image 'i150'"));
}

// read_file_bounded reads a regular file (sized from its length) and a pipe (grown as it comes)
// whole, and names a NUL byte by its offset in the file, also when it is past the first block.
void files_and_pipes_are_read_whole(void **state)
{
    (void)state;
    char dir[] = "/tmp/zc_test_read_XXXXXX";
    assert_non_null(mkdtemp(dir));
    std::string big;
    for (int i = 0; big.size() < 300000; i++)
        big += "line " + std::to_string(i) + ",x,y\n";
    const std::string file = std::string(dir) + "/a.csv", fifo = std::string(dir) + "/p.csv";
    {
        std::FILE *f = std::fopen(file.c_str(), "wb");
        assert_non_null(f);
        assert_int_equal(std::fwrite(big.data(), 1, big.size(), f), big.size());
        std::fclose(f);
    }
    assert_true(io::read_file_bounded(file, true) == big);
    assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);
    std::signal(SIGPIPE, SIG_IGN); // the reader stops at the NUL and closes the pipe on the writer
    for (int nul : {0, 1}) {
        std::string sent = big;
        if (nul)
            sent[200001] = '\0';
        std::thread writer([&] {
            std::FILE *f = std::fopen(fifo.c_str(), "wb");
            if (f) {
                std::fwrite(sent.data(), 1, sent.size(), f);
                std::fclose(f);
            }
        });
        std::string got, error;
        try {
            got = io::read_file_bounded(fifo, true);
        } catch (const InputError &e) {
            error = e.what();
        }
        writer.join();
        if (!nul)
            assert_true(got == big);
        else if (error.find("a NUL byte at offset 200001") == std::string::npos)
            fail_msg("'%s'", error.c_str());
    }
    std::remove(file.c_str());
    std::remove(fifo.c_str());
    rmdir(dir);
}


// A large OBS.csv is read in two parts at once (io/observations.h): the same observations, line
// numbers, image size and first error as one reading from the top. The reference is the same
// file with one field quoted, which is read in one part. Line ends mixed (LF, CRLF, CR), a
// comment in each half.
void a_large_file_read_in_two_parts_as_in_one(void **state)
{
    (void)state;
    std::vector<std::string> rows;
    for (int j = 0; j < 40; j++)
        for (int k = 0; k < 144; k++) {
            char row[160];
            std::snprintf(row, sizeof row, "img%d,p%d_%d,%d,%d,0,%.9f,%.9f,0.2", j, k / 12, k % 12, 40 * (k % 12),
                          40 * (k / 12), 100 + 3.25 * k + j, 90 + 2.5 * k - j);
            rows.push_back(row);
        }
    // image_size before the header, a note in the second half; rows[i] is on line i + 4.
    auto text_of = [&](const std::vector<std::string> &r, bool quoted) {
        std::string t = "# zoomcal observations\n# image_size: 700x700\nimage,point,X,Y,Z,x,y,sigma\n";
        for (size_t i = 0; i < r.size(); i++) {
            std::string row = r[i];
            if (quoted && i == 0)
                row = "\"" + row.substr(0, row.find(',')) + "\"" + row.substr(row.find(','));
            t += row;
            t += i % 7 == 3 ? "\r\n" : i % 11 == 5 ? "\r" : "\n";
            if (i == 4000)
                t += "# a note\n";
        }
        return t;
    };
    const std::string whole = text_of(rows, false), one = text_of(rows, true);
    assert_true(whole.size() > (size_t(256) << 10));
    assert_false(observations_read_in_parts(one));
    if (!observations_read_in_parts(whole)) {
        print_message("one core: the file is read in one part, nothing to compare\n");
        return;
    }
    const ObservationSet a = parse_observation_set(whole, "big.csv"), b = parse_observation_set(one, "big.csv");
    assert_int_equal(a.observations.size(), rows.size());
    assert_int_equal(b.observations.size(), rows.size());
    assert_int_equal(a.image_width, 700);
    assert_int_equal(a.image_height, 700);
    for (size_t i = 0; i < rows.size(); i++) {
        const Observation &x = a.observations[i], &y = b.observations[i];
        assert_true(x.image == y.image && x.point == y.point);
        assert_int_equal(x.line, y.line);
        assert_true(x.X == y.X && x.Y == y.Y && x.Z == y.Z && x.x == y.x && x.y == y.y && x.sigma == y.sigma);
    }
    // Line numbers past the note and the CR-only ends: the last row is on line 5,760 + 3 + 1.
    assert_int_equal(a.observations.back().line, int(rows.size()) + 4);

    // The same first error either way; each case changes rows of the first half (before row
    // 2,880) and of the second. A duplicate across the halves comes before a later bad number,
    // a bad number before a later duplicate, the first half's error before everything.
    struct Case {
        const char *what;
        std::vector<std::pair<size_t, std::string>> edits;
        size_t max_images;
    };
    const std::vector<Case> cases = {
        {"a bad number in the second half", {{4500, "img31,p3_3,120,120,0,1x5,2,0.2"}}, 100000},
        {"a point of the first half again", {{4500, "img2,p0_1,0,0,0,1,2,0.2"}}, 100000},
        {"a point of the second half again", {{4600, "img31,p3_3,0,0,0,1,2,0.2"}}, 100000},
        {"a duplicate before a bad number", {{4400, "img2,p0_1,0,0,0,1,2,0.2"}, {4500, "x,y,1,2,3,4,q,0.2"}}, 100000},
        {"a bad number before a duplicate", {{4400, "x,y,1,2,3,4,q,0.2"}, {4500, "img2,p0_1,0,0,0,1,2,0.2"}}, 100000},
        {"seven fields in the second half", {{5000, "img34,p9_9,1,2,3,4,5"}}, 100000},
        {"an empty point in the second half", {{5000, "img34,,1,2,3,4,5,0.2"}}, 100000},
        {"errors in both halves", {{100, "img0,p0_0,0,0,0,1,2,0.2"}, {5000, "img34,,1,2,3,4,5,0.2"}}, 100000},
        {"a NUL byte in the second half", {{5100, std::string("img35,p0_0,0,0,0,1,2,0.\0", 24)}}, 100000},
        {"a second image size in the second half", {{3000, "# image_size: 640x480"}}, 100000},
        {"the image limit reached in the second half", {}, 30},
        {"the image limit reached in the second half, a later bad number", {{5500, "q,q,q,1,2,3,4,0.2"}}, 30},
    };
    for (const Case &c : cases) {
        std::vector<std::string> r = rows;
        for (const auto &e : c.edits)
            r[e.first] = e.second;
        const size_t keep = io::input_limits().max_images;
        io::input_limits().max_images = c.max_images;
        const std::string t2 = text_of(r, false), t1 = text_of(r, true);
        const bool parts = observations_read_in_parts(t2);
        const std::string e2 = error_of([&] { parse_observation_set(t2, "big.csv"); });
        const std::string e1 = error_of([&] { parse_observation_set(t1, "big.csv"); });
        io::input_limits().max_images = keep;
        if (e1.empty() || e1 != e2 || !parts)
            std::printf("%s: in two parts (%d) '%s', in one '%s'\n", c.what, int(parts), e2.c_str(), e1.c_str());
        assert_true(parts);
        assert_false(e1.empty());
        assert_string_equal(e2.c_str(), e1.c_str());
    }
}
} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rfc4180_quoting_bom_crlf_comments),
        cmocka_unit_test(errors_name_line_and_column),
        cmocka_unit_test(observation_messages_say_the_real_problem),
        cmocka_unit_test(names_with_commas_hashes_and_newlines_round_trip_with_the_image_size),
        cmocka_unit_test(a_huge_image_is_refused_from_its_header_within_2_s),
        cmocka_unit_test(parse_real_agrees_with_strtod),
        cmocka_unit_test(scan_csv_views_and_cr_only_observations),
        cmocka_unit_test(files_and_pipes_are_read_whole),
        cmocka_unit_test(a_large_file_read_in_two_parts_as_in_one),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
