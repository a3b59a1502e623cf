// Image files through libpng/libjpeg (io/image_codec.h), checked against OpenCV's own codecs
// (imgcodecs, linked into the tests only): the same pixels for 8- and 16-bit grey PNG, colour PNG
// converted to grey, PGM and the real JPEG images; truncated, corrupt and oversized files refused
// with the file named, the oversized one from its header alone.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "cli/command.h"
#include "io/image_codec.h"
#include "io/output_file.h"

#include "cm.h"

// Per-process names: the plain and sanitized builds of this test may run at the same time.
static std::string tmp(const std::string &name) { return "/tmp/zc_image_codec_" + std::to_string(getpid()) + "_" + name; }

static void put(const std::string &path, const std::string &bytes) { zc::io::write_file_atomic(path, bytes); }

static std::string bytes_of(const std::vector<uchar> &v) { return std::string(v.begin(), v.end()); }

static cv::Mat pattern(int type, int w, int h)
{
    cv::Mat m(h, w, type);
    cv::RNG rng(7);
    rng.fill(m, cv::RNG::UNIFORM, 0, type == CV_16UC1 ? 65536 : 256);
    return m;
}

static void assert_same(const cv::Mat &a, const cv::Mat &b)
{
    assert_int_equal(a.type(), b.type());
    assert_int_equal(a.rows, b.rows);
    assert_int_equal(a.cols, b.cols);
    assert_int_equal(cv::norm(a, b, cv::NORM_INF), 0);
}

static void grey_png_and_pgm_decode_as_opencv_does(void **)
{
    for (int type : {CV_8UC1, CV_16UC1}) {
        const cv::Mat m = pattern(type, 37, 23);
        for (const char *ext : {".png", ".pgm"}) {
            std::vector<uchar> enc;
            assert_true(cv::imencode(ext, m, enc));
            const std::string path = tmp(std::string("grey") + ext);
            put(path, bytes_of(enc));
            const cv::Mat ours = zc::io::read_grey_image(path);
            assert_same(ours, cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE));
            assert_same(ours, m);
            const zc::io::ImageHeader h = zc::io::read_image_header(path);
            assert_int_equal(h.width, 37);
            assert_int_equal(h.height, 23);
            assert_int_equal(h.bit_depth, type == CV_16UC1 ? 16 : 8);
            std::remove(path.c_str());
        }
    }
}

static void colour_png_becomes_grey_within_one_level_of_opencv(void **)
{
    const cv::Mat m = pattern(CV_8UC3, 41, 19);
    std::vector<uchar> enc;
    assert_true(cv::imencode(".png", m, enc));
    const std::string path = tmp("colour.png");
    put(path, bytes_of(enc));
    const cv::Mat ours = zc::io::read_grey_image(path);
    const cv::Mat theirs = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
    assert_int_equal(ours.type(), CV_8UC1);
    // Both use libpng's rgb_to_gray with the same weights; rounding inside libpng's fixed-point
    // arithmetic is the only difference allowed.
    assert_true(cv::norm(ours, theirs, cv::NORM_INF) <= 1);
    std::remove(path.c_str());
}

static void encoded_png_and_pgm_read_back_exactly_with_opencv(void **)
{
    for (int type : {CV_8UC1, CV_16UC1, CV_8UC3}) {
        const cv::Mat m = pattern(type, 64, 48);
        const std::string png = tmp("enc.png");
        zc::io::write_image(png, m);
        assert_same(cv::imread(png, cv::IMREAD_UNCHANGED), m);
        if (type != CV_8UC3) {
            const std::string pgm = tmp("enc.pgm");
            zc::io::write_image(pgm, m);
            assert_same(cv::imread(pgm, cv::IMREAD_UNCHANGED), m);
            std::remove(pgm.c_str());
        }
        std::remove(png.c_str());
    }
    bool threw = false;
    try {
        zc::io::write_image(tmp("x.bmp"), pattern(CV_8UC1, 4, 4));
    } catch (const zc::InputError &e) {
        threw = std::string(e.what()).find("x.bmp") != std::string::npos;
    }
    assert_true(threw);
}

static void refuses(const std::string &path, const std::string &needle)
{
    bool threw = false;
    try {
        zc::io::read_grey_image(path);
    } catch (const zc::InputError &e) {
        const std::string msg = e.what();
        threw = msg.find(path) != std::string::npos && msg.find(needle) != std::string::npos;
        if (!threw)
            std::fprintf(stderr, "message was: %s\n", msg.c_str());
    }
    assert_true(threw);
}

static void truncated_corrupt_and_foreign_files_are_refused(void **)
{
    const cv::Mat m = pattern(CV_8UC1, 200, 150);
    for (const char *ext : {".png", ".jpg", ".pgm"}) {
        std::vector<uchar> enc;
        assert_true(cv::imencode(ext, m, enc));
        const std::string whole = bytes_of(enc), path = tmp(std::string("cut") + ext);
        put(path, whole.substr(0, whole.size() / 2));
        refuses(path, "truncated");
        std::remove(path.c_str());
    }
    const std::string bmp = tmp("foreign.bmp");
    put(bmp, "BM this is not a supported image");
    refuses(bmp, "not a PNG, JPEG or PGM");
    std::remove(bmp.c_str());
    refuses(tmp("does-not-exist.png"), "no such file");
    const std::string dir = tmp("folder.png");
    mkdir(dir.c_str(), 0700);
    refuses(dir, "folder");
    rmdir(dir.c_str());
}

// CRC-32 of PNG chunks (ISO 3309, as zlib's crc32), to forge a valid IHDR below.
static uint32_t png_crc(const std::string &bytes)
{
    uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

static void put_be32(std::string &s, size_t at, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        s[at + size_t(k)] = char((v >> (24 - 8 * k)) & 0xFF);
}

static void oversized_image_is_refused_from_its_header_at_once(void **)
{
    // A 20000 x 20000 PGM header with no pixels behind it, and a PNG whose valid IHDR (CRC
    // correct) says 20000 x 20000 = 400 Mpx: both refused before any pixel is decoded.
    const std::string pgm = tmp("huge.pgm");
    put(pgm, "P5\n20000 20000\n255\n");
    refuses(pgm, "above the limit");
    std::remove(pgm.c_str());
    std::string png_bytes = zc::io::encode_png(pattern(CV_8UC1, 16, 16));
    // Signature (8), IHDR length (4), "IHDR" (4), width (4), height (4), ... , CRC after 13 bytes.
    put_be32(png_bytes, 16, 20000);
    put_be32(png_bytes, 20, 20000);
    put_be32(png_bytes, 29, png_crc(png_bytes.substr(12, 17)));
    const std::string png = tmp("huge.png");
    put(png, png_bytes);
    const zc::io::ImageHeader h = zc::io::read_image_header(png);
    assert_int_equal(h.width, 20000);
    assert_int_equal(h.height, 20000);
    const auto t0 = std::chrono::steady_clock::now();
    refuses(png, "20000x20000");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    assert_true(s < 2.0); // the bound; the header is read in microseconds
    std::remove(png.c_str());
}

// The real images' folder, or "" when $ZC_SHARED_DIR (default ../shared) does not hold them.
static std::string real_dir()
{
    const char *shared = std::getenv("ZC_SHARED_DIR");
    const std::string dir = std::string(shared ? shared : "../shared") + "/data/real/acircles-640x512";
    struct stat st;
    return stat((dir + "/left01.jpg").c_str(), &st) == 0 ? dir : "";
}

static void real_jpeg_images_decode_as_opencv_does(void **)
{
    // No C++ object may be alive at skip(): cmocka leaves the test by longjmp (a string alive
    // there leaked, which LeakSanitizer reports when ../shared is absent).
    if (real_dir().empty()) {
        std::fprintf(stderr, "skipped: the real images (data/real/acircles-640x512 in $ZC_SHARED_DIR, default "
                             "../shared beside the checkout) are absent\n");
        skip();
    }
    const std::string dir = real_dir();
    for (int k = 1; k <= 5; k++) {
        char name[64];
        std::snprintf(name, sizeof name, "/left%02d.jpg", k);
        const std::string path = dir + name;
        assert_same(zc::io::read_grey_image(path), cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grey_png_and_pgm_decode_as_opencv_does),
        cmocka_unit_test(colour_png_becomes_grey_within_one_level_of_opencv),
        cmocka_unit_test(encoded_png_and_pgm_read_back_exactly_with_opencv),
        cmocka_unit_test(truncated_corrupt_and_foreign_files_are_refused),
        cmocka_unit_test(oversized_image_is_refused_from_its_header_at_once),
        cmocka_unit_test(real_jpeg_images_decode_as_opencv_does),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
