// The CSV reader/writer (io/csv.h), the input limits (io/limits.h) and the observation file's
// RFC 4180 names, image_size comment and messages (io/observations.h).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <unistd.h>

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

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rfc4180_quoting_bom_crlf_comments),
        cmocka_unit_test(errors_name_line_and_column),
        cmocka_unit_test(observation_messages_say_the_real_problem),
        cmocka_unit_test(names_with_commas_hashes_and_newlines_round_trip_with_the_image_size),
        cmocka_unit_test(a_huge_image_is_refused_from_its_header_within_2_s),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
