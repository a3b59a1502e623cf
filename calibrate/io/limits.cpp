#include "io/limits.h"

#include <algorithm>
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
    // Read straight into the string, sized from the file's length where it has one (a regular
    // file), so that the text is neither copied nor grown: each growth of a large string is
    // fresh memory, and first touches cost more than the read (about 2.5 ms a MB on a virtual
    // machine that hands pages back to its host). For a pipe or device the string starts at
    // 64 KiB and grows by half its size, never past the limit + 1 (one byte more shows it passed).
    std::string out;
    size_t used = 0;
    out.resize(S_ISREG(st.st_mode) && st.st_size > 0 ? size_t(st.st_size) + 1 : size_t(65536));
    for (;;) {
        if (used == out.size())
            out.resize(std::min(limits.max_input_bytes + 1, out.size() + std::max<size_t>(65536, out.size() / 2)));
        ssize_t n = read(fd, &out[used], out.size() - used);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            const int e = errno;
            close(fd);
            throw InputError(path + ": read error (" + std::strerror(e) + ")");
        }
        if (n == 0)
            break;
        const char *chunk = out.data() + used;
        if (text) {
            const void *z = std::memchr(chunk, 0, size_t(n));
            if (z != nullptr) {
                close(fd);
                throw InputError(path + ": binary data (a NUL byte at offset " +
                                 std::to_string(used + size_t(static_cast<const char *>(z) - chunk)) +
                                 "), not a text file");
            }
        }
        if (used + size_t(n) > limits.max_input_bytes) {
            close(fd);
            throw InputError(path + ": more than the limit of " + std::to_string(limits.max_input_bytes) +
                             " bytes (raise it with --max-input-bytes)");
        }
        used += size_t(n);
    }
    out.resize(used);
    close(fd);
    return out;
}

} // namespace zc::io
