#include "io/limits.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/args.h"
#include "cli/command.h"

namespace zc::io {

InputLimits &input_limits()
{
    static InputLimits limits;
    return limits;
}

int take_limit_options(int argc, char **argv)
{
    struct Opt {
        const char *name;
        size_t InputLimits::*field;
    };
    static const Opt opts[] = {{"--max-input-bytes", &InputLimits::max_input_bytes},
                               {"--max-line-bytes", &InputLimits::max_line_bytes},
                               {"--max-records", &InputLimits::max_records},
                               {"--max-images", &InputLimits::max_images},
                               {"--max-grid-nodes", &InputLimits::max_grid_nodes},
                               {"--max-image-pixels", &InputLimits::max_image_pixels}};
    int out = argc > 0 ? 1 : 0;
    for (int i = out; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--") { // the rest is positional
            while (i < argc)
                argv[out++] = argv[i++];
            break;
        }
        const Opt *hit = nullptr;
        std::string value;
        bool have_value = false;
        for (const Opt &o : opts) {
            const size_t n = std::strlen(o.name);
            if (a == o.name) {
                hit = &o;
            } else if (a.compare(0, n, o.name) == 0 && a.size() > n && a[n] == '=') {
                hit = &o;
                value = a.substr(n + 1);
                have_value = true;
            }
        }
        if (hit == nullptr) {
            argv[out++] = argv[i];
            continue;
        }
        if (!have_value) {
            if (i + 1 >= argc)
                throw UsageError(std::string("option ") + hit->name + " needs a value");
            value = argv[++i];
        }
        auto v = cli::parse_integer(value);
        if (!v || *v <= 0)
            throw UsageError(std::string("option ") + hit->name + ": '" + value + "' is not a positive integer");
        input_limits().*(hit->field) = size_t(*v);
    }
    if (out < argc)
        argv[out] = nullptr;
    return out;
}

std::string read_file_bounded(const std::string &path, bool text, const InputLimits &limits)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        throw InputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
    if (S_ISDIR(st.st_mode))
        throw InputError(path + ": is a directory, not a file");
    if (S_ISREG(st.st_mode) && size_t(st.st_size) > limits.max_input_bytes)
        throw InputError(path + ": " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                         std::to_string(limits.max_input_bytes) + " (raise it with --max-input-bytes)");
    int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw InputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
    std::string out;
    char buf[65536];
    for (;;) {
        ssize_t n = read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            const int e = errno;
            close(fd);
            throw InputError(path + ": read error (" + std::strerror(e) + ")");
        }
        if (n == 0)
            break;
        if (text) {
            const void *z = std::memchr(buf, 0, size_t(n));
            if (z != nullptr) {
                close(fd);
                throw InputError(path + ": binary data (a NUL byte at offset " +
                                 std::to_string(out.size() + size_t(static_cast<const char *>(z) - buf)) +
                                 "), not a text file");
            }
        }
        if (out.size() + size_t(n) > limits.max_input_bytes) {
            close(fd);
            throw InputError(path + ": more than the limit of " + std::to_string(limits.max_input_bytes) +
                             " bytes (raise it with --max-input-bytes)");
        }
        out.append(buf, size_t(n));
    }
    close(fd);
    return out;
}

namespace {

// Next PNM header token (skipping blanks and '#' comments); empty at the end of `s`.
std::string pnm_token(const std::string &s, size_t *pos)
{
    size_t i = *pos;
    for (;;) {
        while (i < s.size() && std::strchr(" \t\r\n", s[i]) != nullptr)
            i++;
        if (i < s.size() && s[i] == '#') {
            while (i < s.size() && s[i] != '\n' && s[i] != '\r')
                i++;
            continue;
        }
        break;
    }
    size_t b = i;
    while (i < s.size() && std::strchr(" \t\r\n#", s[i]) == nullptr)
        i++;
    *pos = i;
    return s.substr(b, i - b);
}

} // namespace

bool image_header_size(const std::string &h, long *width, long *height)
{
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (h.size() >= 8 && std::memcmp(h.data(), png, 8) == 0) {
        if (h.size() < 24 || h.compare(12, 4, "IHDR") != 0)
            throw InputError("PNG without its IHDR header");
        auto be32 = [&](size_t o) {
            return (long(uint8_t(h[o])) << 24) | (long(uint8_t(h[o + 1])) << 16) | (long(uint8_t(h[o + 2])) << 8) |
                   long(uint8_t(h[o + 3]));
        };
        *width = be32(16);
        *height = be32(20);
        if (*width <= 0 || *height <= 0)
            throw InputError("PNG header gives a size of " + std::to_string(*width) + " x " +
                             std::to_string(*height));
        return true;
    }
    if (h.size() >= 2 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6') {
        size_t pos = 2;
        std::string w = pnm_token(h, &pos), hh = pnm_token(h, &pos);
        auto wv = cli::parse_integer(w), hv = cli::parse_integer(hh);
        if (!wv || !hv || *wv <= 0 || *hv <= 0)
            throw InputError("PNM header without a valid width and height");
        *width = *wv;
        *height = *hv;
        return true;
    }
    return false;
}

void check_image_header(const std::string &path, const InputLimits &limits)
{
    int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw InputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
    char buf[512];
    ssize_t n;
    do
        n = read(fd, buf, sizeof buf);
    while (n < 0 && errno == EINTR);
    close(fd);
    if (n < 0)
        throw InputError(path + ": read error");
    long w = 0, h = 0;
    bool known;
    try {
        known = image_header_size(std::string(buf, size_t(n)), &w, &h);
    } catch (const InputError &e) {
        throw InputError(path + ": " + e.what());
    }
    if (known && double(w) * double(h) > double(limits.max_image_pixels))
        throw InputError(path + ": image of " + std::to_string(w) + " x " + std::to_string(h) +
                         " pixels, more than the limit of " + std::to_string(limits.max_image_pixels) +
                         " (raise it with --max-image-pixels)");
}

} // namespace zc::io
