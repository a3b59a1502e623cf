// A progress line for long subcommands (detect over many images, grid over many settings).
//
// Shown on stderr only when stderr is a terminal, so scripts and logs stay quiet:
//   "zoomcal detect: 37/120 images, 4.2/s, 20 s left"
// rewritten in place with '\r' at most 10 times a second, and erased by finish() (or the
// destructor) so the lines the subcommand prints afterwards start on a clean line.
// $ZC_PROGRESS=1 forces it on (tests), $ZC_PROGRESS=0 off.
//
// step() may be called from several worker threads at once; every other method from one thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace zc {
namespace cli {

class Progress {
public:
    // what: the line's prefix ("zoomcal detect"); unit: plural noun of what is counted
    // ("images"); total: how many there are (0: nothing is shown). out: the stream, stderr
    // unless a test passes another; enabled: -1 decides from $ZC_PROGRESS and isatty(out).
    Progress(std::string what, std::string unit, std::size_t total, std::FILE *out = stderr, int enabled = -1);
    ~Progress();
    Progress(const Progress &) = delete;
    Progress &operator=(const Progress &) = delete;

    // count more items done (thread-safe); redraws when 0.1 s have passed since the last draw, or at the end.
    void step(std::size_t count = 1);
    // Prints `text` (a whole line, '\n' included) above the progress line, which is redrawn after
    // it: for per-item messages while the line is shown. Thread-safe.
    void print(const std::string &text);
    // erases the line (idempotent).
    void finish();

    bool enabled() const { return enabled_; }
    std::size_t done() const { return done_; }

    // The line for `done` of `total` after `seconds` (no '\r'): rate per second and the time
    // left, "--" until the rate is known. Exposed for tests.
    static std::string format_line(const std::string &what, const std::string &unit, std::size_t done,
                                   std::size_t total, double seconds);

private:
    void draw_locked(bool force);
    void erase_locked();

    std::string what_, unit_;
    std::size_t total_;
    std::FILE *out_;
    bool enabled_;
    bool shown_ = false;
    std::size_t done_ = 0;
    std::chrono::steady_clock::time_point start_, last_draw_;
    std::size_t last_width_ = 0;
    std::mutex mutex_;
};

} // namespace cli
} // namespace zc
