#include "cli/progress.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace zc {
namespace cli {

namespace {

bool decide_enabled(std::FILE *out, int enabled)
{
    if (enabled >= 0)
        return enabled != 0;
    if (const char *e = std::getenv("ZC_PROGRESS")) {
        if (std::strcmp(e, "1") == 0)
            return true;
        if (std::strcmp(e, "0") == 0)
            return false;
    }
    int fd = fileno(out);
    return fd >= 0 && isatty(fd);
}

std::string format_duration(double s)
{
    char buf[32];
    if (s < 60)
        std::snprintf(buf, sizeof buf, "%.0f s", std::ceil(s));
    else if (s < 3600)
        std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s / 60), static_cast<int>(s) % 60);
    else
        std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
    return buf;
}

} // namespace

Progress::Progress(std::string what, std::string unit, std::size_t total, std::FILE *out, int enabled)
    : what_(std::move(what)), unit_(std::move(unit)), total_(total), out_(out),
      enabled_(total > 0 && decide_enabled(out, enabled)), start_(std::chrono::steady_clock::now()),
      last_draw_(start_)
{
    if (enabled_) {
        std::lock_guard<std::mutex> lock(mutex_);
        draw_locked(true);
    }
}

Progress::~Progress() { finish(); }

std::string Progress::format_line(const std::string &what, const std::string &unit, std::size_t done,
                                  std::size_t total, double seconds)
{
    std::string line = what + ": " + std::to_string(done) + "/" + std::to_string(total) + " " + unit;
    if (done > 0 && seconds > 0) {
        double rate = static_cast<double>(done) / seconds;
        char buf[64];
        if (rate >= 10)
            std::snprintf(buf, sizeof buf, ", %.0f/s", rate);
        else if (rate >= 1)
            std::snprintf(buf, sizeof buf, ", %.1f/s", rate);
        else
            std::snprintf(buf, sizeof buf, ", %.1f s each", 1 / rate);
        line += buf;
        if (done < total)
            line += ", " + format_duration(static_cast<double>(total - done) / rate) + " left";
        else
            line += ", " + format_duration(seconds);
    } else if (done < total) {
        line += ", -- left";
    }
    return line;
}

void Progress::draw_locked(bool force)
{
    auto now = std::chrono::steady_clock::now();
    if (!force && now - last_draw_ < std::chrono::milliseconds(100) && done_ < total_)
        return;
    last_draw_ = now;
    double seconds = std::chrono::duration<double>(now - start_).count();
    std::string line = format_line(what_, unit_, done_, total_, seconds);
    // pad over a longer previous line, no terminal escapes needed
    std::size_t width = line.size();
    if (width < last_width_)
        line.append(last_width_ - width, ' ');
    last_width_ = width;
    std::fprintf(out_, "\r%s", line.c_str());
    std::fflush(out_);
    shown_ = true;
}

void Progress::erase_locked()
{
    if (!shown_)
        return;
    std::fprintf(out_, "\r%s\r", std::string(last_width_, ' ').c_str());
    std::fflush(out_);
    shown_ = false;
    last_width_ = 0;
}

void Progress::step(std::size_t count)
{
    std::lock_guard<std::mutex> lock(mutex_);
    done_ += count;
    if (enabled_)
        draw_locked(false);
}

void Progress::print(const std::string &text)
{
    std::lock_guard<std::mutex> lock(mutex_);
    erase_locked();
    std::fputs(text.c_str(), out_);
    if (enabled_ && done_ < total_)
        draw_locked(true);
    else
        std::fflush(out_);
}

void Progress::finish()
{
    std::lock_guard<std::mutex> lock(mutex_);
    erase_locked();
    enabled_ = false;
}

} // namespace cli
} // namespace zc
