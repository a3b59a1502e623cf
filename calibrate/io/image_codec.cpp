// PNG (libpng), JPEG (libjpeg-turbo) and PGM files to and from OpenCV matrices (image_codec.h).
//
// libpng and libjpeg report errors by longjmp. The decoders below keep every object that
// lives across setjmp trivially destructible (plain pointers into buffers owned by the caller),
// so a longjmp never skips a destructor.
#include "io/image_codec.h"

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/stat.h>

#include <jpeglib.h>
#include <jerror.h>
#include <png.h>

#include "cli/command.h"
#include "io/output_file.h"

namespace zc::io {
namespace {

std::string read_bytes(const std::string &path, size_t max_bytes)
{
    struct stat st;
    if (::stat(path.c_str(), &st) != 0)
        throw InputError(path + ": cannot open (no such file)");
    if (S_ISDIR(st.st_mode))
        throw InputError(path + ": is a folder, expected an image file");
    if (!S_ISREG(st.st_mode))
        throw InputError(path + ": not a regular file");
    if (st.st_size == 0)
        throw InputError(path + ": empty file");
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw InputError(path + ": cannot open for reading");
    std::string bytes;
    const size_t n = std::min<size_t>(size_t(st.st_size), max_bytes);
    bytes.resize(n);
    f.read(&bytes[0], std::streamsize(n));
    bytes.resize(size_t(f.gcount()));
    return bytes;
}

bool is_png(const std::string &b) { return b.size() >= 8 && png_sig_cmp(reinterpret_cast<png_const_bytep>(b.data()), 0, 8) == 0; }
bool is_jpeg(const std::string &b) { return b.size() >= 3 && uint8_t(b[0]) == 0xFF && uint8_t(b[1]) == 0xD8 && uint8_t(b[2]) == 0xFF; }
bool is_pgm(const std::string &b) { return b.size() >= 2 && b[0] == 'P' && (b[1] == '5' || b[1] == '2'); }

// ------------------------------------------------------------------ PNG
struct PngReadState {
    const unsigned char *data;
    size_t size, pos;
    char message[200];
    std::jmp_buf jump;
};

void png_read_from_memory(png_structp png, png_bytep out, png_size_t n)
{
    auto *s = static_cast<PngReadState *>(png_get_io_ptr(png));
    if (n > s->size - s->pos)
        png_error(png, "truncated file");
    std::memcpy(out, s->data + s->pos, n);
    s->pos += n;
}

void png_on_error(png_structp png, png_const_charp msg)
{
    auto *s = static_cast<PngReadState *>(png_get_error_ptr(png));
    std::snprintf(s->message, sizeof s->message, "%s", msg);
    std::longjmp(s->jump, 1);
}

void png_on_warning(png_structp, png_const_charp) {}

struct PngPlan {
    png_uint_32 width, height;
    int bit_depth, color_type;
};

// Reads the header (decode == nullptr) or the whole image into `pixels` (resized by the caller
// from a first header pass: rows of width * (bit_depth / 8) bytes).
bool png_run(PngReadState &s, PngPlan &plan, unsigned char *pixels)
{
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &s, png_on_error, png_on_warning);
    if (!png) {
        std::snprintf(s.message, sizeof s.message, "out of memory");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        std::snprintf(s.message, sizeof s.message, "out of memory");
        return false;
    }
    if (setjmp(s.jump)) {
        png_destroy_read_struct(&png, &info, nullptr);
        return false;
    }
    png_set_read_fn(png, &s, png_read_from_memory);
    png_set_user_limits(png, 0x7fffffff, 0x7fffffff);
    png_read_info(png, info);
    plan.width = png_get_image_width(png, info);
    plan.height = png_get_image_height(png, info);
    plan.bit_depth = png_get_bit_depth(png, info);
    plan.color_type = png_get_color_type(png, info);
    if (pixels) {
        // Transforms as OpenCV's own PNG decoder applies them for IMREAD_GRAYSCALE | IMREAD_ANYDEPTH.
        if (plan.color_type == PNG_COLOR_TYPE_PALETTE)
            png_set_palette_to_rgb(png);
        if (plan.color_type == PNG_COLOR_TYPE_GRAY && plan.bit_depth < 8)
            png_set_expand_gray_1_2_4_to_8(png);
        if (png_get_valid(png, info, PNG_INFO_tRNS))
            png_set_tRNS_to_alpha(png);
        png_set_strip_alpha(png);
        if (plan.color_type & PNG_COLOR_MASK_COLOR || plan.color_type == PNG_COLOR_TYPE_PALETTE)
            png_set_rgb_to_gray(png, 1, 0.299, 0.587);
        if (plan.bit_depth == 16)
            png_set_swap(png); // host order (little-endian) for CV_16U
        png_set_interlace_handling(png);
        png_read_update_info(png, info);
        const size_t rowbytes = png_get_rowbytes(png, info);
        const size_t expect = size_t(plan.width) * (plan.bit_depth == 16 ? 2 : 1);
        if (rowbytes != expect) {
            png_destroy_read_struct(&png, &info, nullptr);
            std::snprintf(s.message, sizeof s.message, "unexpected row layout after conversion to grey");
            return false;
        }
        for (int pass = png_set_interlace_handling(png); pass > 0; pass--)
            for (png_uint_32 y = 0; y < plan.height; y++)
                png_read_row(png, pixels + size_t(y) * rowbytes, nullptr);
        png_read_end(png, nullptr);
    }
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

// ------------------------------------------------------------------ JPEG
struct JpegError {
    jpeg_error_mgr mgr; // first: libjpeg's pointer to it is a pointer to this
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
    bool premature_end;
};

void jpeg_on_error(j_common_ptr cinfo)
{
    auto *e = reinterpret_cast<JpegError *>(cinfo->err);
    (*cinfo->err->format_message)(cinfo, e->message);
    std::longjmp(e->jump, 1);
}

// Warnings are not printed; a premature end of the data (libjpeg then pads with grey and goes
// on) is remembered and refused after decoding, never returned as an image.
void jpeg_on_message(j_common_ptr cinfo, int level)
{
    auto *e = reinterpret_cast<JpegError *>(cinfo->err);
    if (level < 0 && cinfo->err->msg_code == JWRN_JPEG_EOF)
        e->premature_end = true;
}

// Header pass (pixels == nullptr) or full decode to 8-bit grey rows of `width` bytes.
bool jpeg_run(const std::string &bytes, JpegError &err, int &width, int &height, int &channels, unsigned char *pixels)
{
    jpeg_decompress_struct cinfo;
    cinfo.err = jpeg_std_error(&err.mgr);
    err.mgr.error_exit = jpeg_on_error;
    err.mgr.emit_message = jpeg_on_message;
    err.message[0] = '\0';
    err.premature_end = false;
    if (setjmp(err.jump)) {
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    jpeg_create_decompress(&cinfo);
    jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char *>(bytes.data()), static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&cinfo, TRUE);
    width = int(cinfo.image_width);
    height = int(cinfo.image_height);
    channels = cinfo.num_components;
    if (pixels) {
        cinfo.out_color_space = JCS_GRAYSCALE; // as OpenCV's IMREAD_GRAYSCALE: the luma channel
        jpeg_start_decompress(&cinfo);
        while (cinfo.output_scanline < cinfo.output_height) {
            JSAMPROW row = pixels + size_t(cinfo.output_scanline) * size_t(width);
            jpeg_read_scanlines(&cinfo, &row, 1);
        }
        jpeg_finish_decompress(&cinfo);
    }
    jpeg_destroy_decompress(&cinfo);
    if (err.premature_end) {
        std::snprintf(err.message, sizeof err.message, "truncated file (premature end of JPEG data)");
        return false;
    }
    return true;
}

// ------------------------------------------------------------------ PGM
struct PgmHeader {
    bool binary;
    long width, height, maxval;
    size_t data_offset;
};

PgmHeader parse_pgm_header(const std::string &b, const std::string &path)
{
    PgmHeader h{b[1] == '5', 0, 0, 0, 2};
    long *fields[3] = {&h.width, &h.height, &h.maxval};
    size_t i = 2;
    for (int k = 0; k < 3; k++) {
        for (;;) { // blanks and # comments
            while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i])))
                i++;
            if (i < b.size() && b[i] == '#') {
                while (i < b.size() && b[i] != '\n')
                    i++;
                continue;
            }
            break;
        }
        if (i >= b.size() || !std::isdigit(static_cast<unsigned char>(b[i])))
            throw InputError(path + ": PGM header: " + (k == 0 ? "width" : k == 1 ? "height" : "maxval") +
                             " missing or not a number");
        long v = 0;
        while (i < b.size() && std::isdigit(static_cast<unsigned char>(b[i]))) {
            v = v * 10 + (b[i] - '0');
            if (v > 1000000000L)
                throw InputError(path + ": PGM header: value too large");
            i++;
        }
        *fields[k] = v;
    }
    if (i >= b.size() || !std::isspace(static_cast<unsigned char>(b[i])))
        throw InputError(path + ": PGM header: no blank after maxval");
    h.data_offset = i + 1;
    if (h.width <= 0 || h.height <= 0)
        throw InputError(path + ": PGM header: width and height must be > 0");
    if (h.maxval <= 0 || h.maxval > 65535)
        throw InputError(path + ": PGM header: maxval " + std::to_string(h.maxval) + " outside 1..65535");
    return h;
}

void check_pixels(const std::string &path, uint64_t w, uint64_t h, uint64_t max_pixels)
{
    if (w == 0 || h == 0)
        throw InputError(path + ": image has no pixels (" + std::to_string(w) + "x" + std::to_string(h) + ")");
    if (w * h > max_pixels)
        throw InputError(path + ": image is " + std::to_string(w) + "x" + std::to_string(h) + " = " +
                         std::to_string(w * h) + " pixels, above the limit of " + std::to_string(max_pixels) +
                         " (raise it with --max-image-pixels)");
}

constexpr size_t kMaxFileBytes = size_t(1) << 32; // 4 GiB: a 1 Gpx 16-bit PGM is 2 GB

} // namespace

ImageHeader read_image_header(const std::string &path)
{
    // Headers sit in the first bytes (JPEG: before its SOF marker, within the first megabyte for
    // any file a camera writes).
    return image_header_of(read_bytes(path, 1 << 20), path);
}

ImageHeader image_header_of(const std::string &b, const std::string &path)
{
    ImageHeader h;
    if (is_png(b)) {
        PngReadState s{reinterpret_cast<const unsigned char *>(b.data()), b.size(), 0, {0}, {}};
        PngPlan plan{};
        if (!png_run(s, plan, nullptr))
            throw InputError(path + ": cannot decode the PNG header: " + s.message);
        h.format = "png";
        h.width = int(std::min<png_uint_32>(plan.width, 0x7fffffff));
        h.height = int(std::min<png_uint_32>(plan.height, 0x7fffffff));
        h.bit_depth = plan.bit_depth == 16 ? 16 : 8;
        const int ct = plan.color_type;
        h.channels = ct == PNG_COLOR_TYPE_GRAY ? 1 : ct == PNG_COLOR_TYPE_GRAY_ALPHA ? 2 : ct == PNG_COLOR_TYPE_RGB_ALPHA ? 4 : 3;
    } else if (is_jpeg(b)) {
        JpegError err;
        if (!jpeg_run(b, err, h.width, h.height, h.channels, nullptr))
            throw InputError(path + ": cannot decode the JPEG header: " + err.message);
        h.format = "jpeg";
    } else if (is_pgm(b)) {
        const PgmHeader p = parse_pgm_header(b, path);
        h.format = "pgm";
        h.width = int(p.width);
        h.height = int(p.height);
        h.bit_depth = p.maxval > 255 ? 16 : 8;
    } else {
        throw InputError(path + ": cannot decode: not a PNG, JPEG or PGM image (unknown signature)");
    }
    return h;
}

cv::Mat read_grey_image(const std::string &path, uint64_t max_pixels)
{
    const ImageHeader h = read_image_header(path);
    check_pixels(path, uint64_t(h.width), uint64_t(h.height), max_pixels);
    return decode_grey_image(read_bytes(path, kMaxFileBytes), path, max_pixels);
}

cv::Mat decode_grey_image(const std::string &b, const std::string &path, uint64_t max_pixels)
{
    const ImageHeader h = image_header_of(b, path);
    check_pixels(path, uint64_t(h.width), uint64_t(h.height), max_pixels);
    cv::Mat img(h.height, h.width, h.bit_depth == 16 ? CV_16UC1 : CV_8UC1);
    if (h.format == "png") {
        PngReadState s{reinterpret_cast<const unsigned char *>(b.data()), b.size(), 0, {0}, {}};
        PngPlan plan{};
        if (!png_run(s, plan, img.data))
            throw InputError(path + ": cannot decode PNG: " + s.message);
    } else if (h.format == "jpeg") {
        JpegError err;
        int w = 0, hh = 0, c = 0;
        if (!jpeg_run(b, err, w, hh, c, img.data))
            throw InputError(path + ": cannot decode JPEG: " + err.message);
    } else {
        const PgmHeader p = parse_pgm_header(b, path);
        const size_t n = size_t(p.width) * size_t(p.height);
        const bool wide = p.maxval > 255;
        if (p.binary) {
            const size_t need = n * (wide ? 2 : 1);
            if (b.size() - p.data_offset < need)
                throw InputError(path + ": truncated PGM: " + std::to_string(b.size() - p.data_offset) +
                                 " bytes of pixels, expected " + std::to_string(need));
            const unsigned char *src = reinterpret_cast<const unsigned char *>(b.data()) + p.data_offset;
            if (wide) {
                uint16_t *dst = img.ptr<uint16_t>();
                for (size_t k = 0; k < n; k++)
                    dst[k] = uint16_t(src[2 * k] << 8 | src[2 * k + 1]); // PGM is big-endian
            } else {
                std::memcpy(img.data, src, n);
            }
        } else {
            size_t i = p.data_offset;
            for (size_t k = 0; k < n; k++) {
                while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i])))
                    i++;
                long v = 0;
                size_t start = i;
                while (i < b.size() && std::isdigit(static_cast<unsigned char>(b[i])) && v <= 65535)
                    v = v * 10 + (b[i++] - '0');
                if (i == start)
                    throw InputError(path + ": plain PGM: pixel " + std::to_string(k) + " missing or not a number");
                if (v > p.maxval)
                    throw InputError(path + ": plain PGM: pixel " + std::to_string(k) + " above maxval");
                if (wide)
                    img.ptr<uint16_t>()[k] = uint16_t(v);
                else
                    img.data[k] = uint8_t(v);
            }
        }
    }
    return img;
}

namespace {

struct PngWriteState {
    std::string *out;
    char message[200];
    std::jmp_buf jump;
};

void png_write_to_memory(png_structp png, png_bytep data, png_size_t n)
{
    auto *s = static_cast<PngWriteState *>(png_get_io_ptr(png));
    s->out->append(reinterpret_cast<const char *>(data), n);
}

void png_flush_nothing(png_structp) {}

void png_on_write_error(png_structp png, png_const_charp msg)
{
    auto *s = static_cast<PngWriteState *>(png_get_error_ptr(png));
    std::snprintf(s->message, sizeof s->message, "%s", msg);
    std::longjmp(s->jump, 1);
}

bool png_encode(const cv::Mat &m, std::string &out, PngWriteState &s)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &s, png_on_write_error, png_on_warning);
    if (!png)
        return false;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        return false;
    }
    if (setjmp(s.jump)) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    s.out = &out;
    png_set_write_fn(png, &s, png_write_to_memory, png_flush_nothing);
    // Fast filters and a moderate level, as OpenCV's default (Z_RLE-free level 1 is larger).
    png_set_compression_level(png, 3);
    const bool wide = m.depth() == CV_16U;
    const int ct = m.channels() == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY;
    png_set_IHDR(png, info, png_uint_32(m.cols), png_uint_32(m.rows), wide ? 16 : 8, ct, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (m.channels() == 3)
        png_set_bgr(png);
    if (wide)
        png_set_swap(png);
    for (int y = 0; y < m.rows; y++)
        png_write_row(png, const_cast<png_bytep>(m.ptr<unsigned char>(y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

bool ends_with(const std::string &s, const std::string &tail)
{
    if (s.size() < tail.size())
        return false;
    for (size_t i = 0; i < tail.size(); i++)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i])
            return false;
    return true;
}

} // namespace

std::string encode_png(const cv::Mat &image, const std::string &what)
{
    const int t = image.type();
    if (t != CV_8UC1 && t != CV_8UC3 && t != CV_16UC1)
        throw InputError(what + ": cannot encode as PNG (8-bit grey or colour, or 16-bit grey only)");
    if (image.empty())
        throw InputError(what + ": cannot encode an empty image");
    std::string out;
    PngWriteState s{nullptr, {0}, {}};
    if (!png_encode(image, out, s))
        throw InputError(what + ": PNG encoder error: " + s.message);
    return out;
}

std::string encode_image(const std::string &path, const cv::Mat &image)
{
    if (ends_with(path, ".png"))
        return encode_png(image, path);
    if (!ends_with(path, ".pgm"))
        throw InputError(path + ": unsupported image extension (use .png or .pgm)");
    const int t = image.type();
    if (t != CV_8UC1 && t != CV_16UC1)
        throw InputError(path + ": PGM holds grey images only (8- or 16-bit)");
    std::string out = "P5\n" + std::to_string(image.cols) + " " + std::to_string(image.rows) + "\n" +
                      (t == CV_16UC1 ? "65535" : "255") + "\n";
    for (int y = 0; y < image.rows; y++) {
        if (t == CV_8UC1) {
            out.append(reinterpret_cast<const char *>(image.ptr<uint8_t>(y)), size_t(image.cols));
        } else {
            const uint16_t *row = image.ptr<uint16_t>(y);
            for (int x = 0; x < image.cols; x++) {
                out.push_back(char(row[x] >> 8));
                out.push_back(char(row[x] & 0xFF));
            }
        }
    }
    return out;
}

void write_image(const std::string &path, const cv::Mat &image) { write_file_atomic(path, encode_image(path, image)); }

} // namespace zc::io
