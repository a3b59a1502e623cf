// zoomcal: the host tool. Dispatches to the registered subcommands (cli/command.h).
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include <unistd.h>

#include "cli/command.h"
#include "io/limits.h"
#include "zoomcal/zoomcal.h"

static void usage(FILE *out)
{
    std::fprintf(out, "usage: zoomcal SUBCOMMAND [OPTIONS]   (zoomcal SUBCOMMAND --help)\n\n"
                      "zoom-lens camera calibration (Li & Lavest, KTH 1995), version %s\n\n"
                      "subcommands:\n",
                 ZOOMCAL_VERSION_STRING);
    auto cmds = zc::cli::commands();
    std::sort(cmds.begin(), cmds.end(), [](const zc::cli::Command &a, const zc::cli::Command &b) {
        return std::strcmp(a.name, b.name) < 0;
    });
    for (const auto &c : cmds)
        std::fprintf(out, "  %-16s %s\n", c.name, c.summary);
}

// Ends the process with `rc` once the standard streams are flushed, without the destructors of
// static objects (OpenCV's, parallel_for's pool) or the heap returned block by block: the kernel
// takes the whole address space back at once, 2 ms sooner at the end of `zoomcal calibrate` (a
// subcommand's outputs are complete, synced and renamed before it returns). Under
// AddressSanitizer the ordinary exit runs, so its leak check still sees everything.
[[noreturn]] static void finish(int rc)
{
#if defined(__SANITIZE_ADDRESS__)
    std::exit(rc);
#else
    std::fflush(nullptr);
    _exit(rc);
#endif
}

int main(int argc, char **argv)
{
    // A write beyond the file-size limit (RLIMIT_FSIZE) then fails with EFBIG, which the output
    // code reports as an error naming the file (exit 1), instead of killing the process.
    std::signal(SIGXFSZ, SIG_IGN);
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        usage(stdout);
        return 0;
    }
    if (name == "--version") {
        std::printf("zoomcal %s\n", ZOOMCAL_VERSION_STRING);
        return 0;
    }
    for (const auto &c : zc::cli::commands()) {
        if (name != c.name)
            continue;
        try {
            // The input limits (io/limits.h) are options of every subcommand.
            const int n = zc::io::take_limit_options(argc - 1, argv + 1);
            finish(c.run(n, argv + 1));
        } catch (const zc::UsageError &e) {
            std::fprintf(stderr, "zoomcal %s: %s (see zoomcal %s --help)\n", c.name, e.what(), c.name);
            finish(2);
        } catch (const zc::InputError &e) {
            std::fprintf(stderr, "zoomcal %s: %s\n", c.name, e.what());
            finish(1);
        } catch (const std::exception &e) {
            std::fprintf(stderr, "zoomcal %s: error: %s\n", c.name, e.what());
            finish(1);
        }
    }
    std::fprintf(stderr, "zoomcal: unknown subcommand '%s'\n\n", name.c_str());
    usage(stderr);
    return 2;
}
