#include "report/gnuplot.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "cli/command.h"
#include "io/observations.h"

namespace zc::report {

bool gnuplot_available()
{
    const char *path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin:/bin";
    size_t start = 0;
    while (start <= dirs.size()) {
        size_t end = dirs.find(':', start);
        if (end == std::string::npos)
            end = dirs.size();
        std::string dir = dirs.substr(start, end - start);
        if (dir.empty())
            dir = ".";
        const std::string exe = dir + "/gnuplot";
        struct stat st;
        if (::stat(exe.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(exe.c_str(), X_OK) == 0)
            return true;
        start = end + 1;
    }
    return false;
}

void require_gnuplot(const std::string &what)
{
    if (!gnuplot_available())
        throw InputError("gnuplot is not installed (no 'gnuplot' on PATH), and " + what +
                         " draws its figures with it: install the Debian package gnuplot-nox (make deps does)");
}

namespace {

// Line types: set once per figure (`reset` keeps them).
const char *const kLineTypes = "set encoding utf8\n"
                               "set termoption noenhanced\n"
                               "set linetype 1 lc rgb '#0072B2' lw 2 pt 7 ps 0.9 dt 1\n"
                               "set linetype 2 lc rgb '#D55E00' lw 2 pt 5 ps 0.8 dt 2\n"
                               "set linetype 3 lc rgb '#009E73' lw 2 pt 9 ps 1.1 dt 3\n"
                               "set linetype 4 lc rgb '#CC79A7' lw 2 pt 13 ps 1.1 dt 4\n"
                               "set linetype 5 lc rgb '#E69F00' lw 2 pt 6 ps 0.9 dt 5\n"
                               "set linetype 6 lc rgb '#56B4E9' lw 2 pt 4 ps 0.8 dt (10,4,2,4)\n"
                               "set linetype 7 lc rgb '#000000' lw 2 pt 8 ps 1.0 dt (2,3)\n"
                               "set linetype 8 lc rgb '#999999' lw 2 pt 12 ps 1.1 dt (12,6)\n"
                               "set linetype cycle 8\n";

// The rest of the style: again after every `reset` (panel_reset).
const char *const kAxesStyle = "set grid back lc rgb '#e4e4e4' lw 1 dt 1\n"
                               "set border lw 1 lc rgb '#000000'\n"
                               "set tics out nomirror\n"
                               "set key noautotitle\n"
                               "set datafile missing 'NaN'\n";

std::string temp_path(const std::string &tag, int *fd)
{
    const char *dir = std::getenv("TMPDIR");
    std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/zoomcal-gnuplot-" + tag + "-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    *fd = ::mkstemp(buf.data());
    if (*fd < 0)
        throw InputError(tmpl + ": cannot create a temporary file for gnuplot (" + std::strerror(errno) + ")");
    return std::string(buf.data());
}

struct TempFile {
    std::string path;
    int fd = -1;
    explicit TempFile(const std::string &tag) { path = temp_path(tag, &fd); }
    ~TempFile()
    {
        if (fd >= 0)
            ::close(fd);
        ::unlink(path.c_str());
    }
};

void write_all(int fd, const std::string &bytes, const std::string &name)
{
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            throw InputError(name + ": cannot write the gnuplot script (" + std::strerror(errno) + ")");
        done += size_t(n);
    }
}

std::string read_all(int fd)
{
    std::string out;
    ::lseek(fd, 0, SEEK_SET);
    char buf[65536];
    for (;;) {
        ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            break;
        out.append(buf, size_t(n));
    }
    return out;
}

} // namespace

std::string render(const std::string &body, int width, int height, Format format)
{
    if (width < 50 || height < 50 || width > 10000 || height > 10000)
        throw InputError("gnuplot figure: size " + std::to_string(width) + "x" + std::to_string(height) +
                         " out of range");
    require_gnuplot("plot");
    TempFile script("script"), out("out"), err("err");
    std::ostringstream s;
    if (format == Format::svg)
        s << "set terminal svg size " << width << "," << height << " font 'sans,13' background '#ffffff'\n";
    else
        s << "set terminal pngcairo size " << width << "," << height << " font 'sans,10' background '#ffffff'\n";
    s << kLineTypes << kAxesStyle << body << "\n";
    write_all(script.fd, s.str(), script.path);
    const pid_t pid = ::fork();
    if (pid < 0)
        throw InputError(std::string("gnuplot: cannot start (") + std::strerror(errno) + ")");
    if (pid == 0) {
        int in = ::open("/dev/null", O_RDONLY);
        if (in >= 0)
            ::dup2(in, 0);
        ::dup2(out.fd, 1);
        ::dup2(err.fd, 2);
        char *const argv[] = {const_cast<char *>("gnuplot"), const_cast<char *>(script.path.c_str()), nullptr};
        ::execvp("gnuplot", argv);
        _exit(127);
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const std::string errors = read_all(err.fd);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127 && errors.empty())
        throw InputError("gnuplot: cannot be run (install the Debian package gnuplot-nox)");
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !errors.empty()) {
        // The script's lines help whoever debugs a figure; the first error is what matters.
        std::string first = errors.substr(0, std::min<size_t>(errors.size(), 1200));
        throw InputError("gnuplot failed on a figure" +
                         std::string(WIFEXITED(status) ? " (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
                                                       : " (killed by a signal)") +
                         (first.empty() ? std::string() : ": " + first));
    }
    std::string result = read_all(out.fd);
    if (result.empty())
        throw InputError("gnuplot: the figure came out empty");
    return result;
}

static void replace_all(std::string &s, const std::string &from, const std::string &to)
{
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
}

std::string inline_svg(const std::string &svg, const std::string &prefix)
{
    const size_t start = svg.find("<svg");
    if (start == std::string::npos)
        throw InputError("gnuplot: the figure is not SVG");
    std::string s = svg.substr(start);
    for (const char *q : {"'", "\""}) {
        replace_all(s, std::string("id=") + q, std::string("id=") + q + prefix);
        replace_all(s, std::string("href=") + q + "#", std::string("href=") + q + "#" + prefix);
    }
    replace_all(s, "url(#", "url(#" + prefix);
    // Fixed pixel size -> scaled by the page (the viewBox keeps the aspect).
    const size_t tag_end = s.find('>');
    std::string head = s.substr(0, tag_end);
    const size_t w = head.find(" width=\""), h = head.find(" height=\"");
    if (w != std::string::npos && h != std::string::npos) {
        const size_t we = head.find('"', w + 8), he = head.find('"', h + 9);
        const std::string width = head.substr(w + 8, we - w - 8);
        head.replace(h, he + 1 - h, "");
        const size_t w2 = head.find(" width=\"");
        head.replace(w2, head.find('"', w2 + 8) + 1 - w2,
                     " style=\"width:100%;max-width:" + width + "px;height:auto\" role=\"img\"");
    }
    return head + s.substr(tag_end);
}

std::string panel_reset() { return std::string("reset\n") + kAxesStyle; }

std::string quote(const std::string &text)
{
    std::string out = "'";
    for (char c : text) {
        if (c == '\'')
            out += "''";
        else if (c == '\n' || c == '\r')
            out += ' ';
        else
            out += c;
    }
    return out + "'";
}

std::string num(double v)
{
    if (!std::isfinite(v))
        return "NaN";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string datablock(const std::string &name, const std::vector<std::vector<double>> &rows)
{
    std::string s = name + " << EOD\n";
    for (const auto &r : rows) {
        for (size_t k = 0; k < r.size(); k++) {
            if (k)
                s += ' ';
            s += num(r[k]);
        }
        s += '\n';
    }
    return s + "EOD\n";
}

std::string axis_ticks(const std::string &which, const Ticks &t, const std::string &label)
{
    std::ostringstream s;
    s << "set " << which << "range [" << num(t.lo) << ":" << num(t.hi) << "]\n";
    s << "set " << which << "tics (";
    for (size_t k = 0; k < t.values.size(); k++)
        s << (k ? ", " : "") << quote(tick_label(t.values[k], t.decimals)) << " " << num(t.values[k]);
    s << ")\n";
    if (which != "cb")
        s << "set " << which << "label " << quote(label) << "\n";
    else
        s << "set cblabel " << quote(label) << "\n";
    return s.str();
}

std::string axis(const std::string &which, double lo, double hi, const std::string &label, int max_ticks)
{
    return axis_ticks(which, nice_ticks(lo, hi, max_ticks), label);
}

static std::string log_axis(const std::string &which, double lo, double hi, const std::string &label)
{
    // Decades 10^a .. 10^b enclosing the data; a tick at every decade (and 2, 5 when few).
    const int a = int(std::floor(std::log10(lo) + 1e-9)), b = std::max(a + 1, int(std::ceil(std::log10(hi) - 1e-9)));
    std::ostringstream s;
    s << "set logscale " << which << "\nset " << which << "range [1e" << a << ":1e" << b << "]\n";
    s << "set " << which << "tics (";
    bool first = true;
    for (int e = a; e <= b; e++)
        for (double m : {1.0, 2.0, 5.0}) {
            if ((m != 1.0 && b - a > 3) || (e == b && m != 1.0))
                continue;
            const double v = m * std::pow(10.0, e);
            char buf[32];
            if (e >= 0 && e <= 5)
                std::snprintf(buf, sizeof buf, "%.0f", v);
            else if (e < 0 && e >= -4)
                std::snprintf(buf, sizeof buf, "%.*f", -e, v);
            else
                std::snprintf(buf, sizeof buf, "%.0fe%d", m, e);
            s << (first ? "" : ", ") << quote(buf) << " " << num(v);
            first = false;
        }
    s << ")\nset " << which << "label " << quote(label) << "\n";
    return s.str();
}

std::string line_plot(const std::string &title, const std::string &xlabel, const std::string &ylabel,
                      const std::vector<Series> &series, bool log_y, const std::string &block)
{
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    for (const auto &se : series)
        for (size_t k = 0; k < se.x.size() && k < se.y.size(); k++) {
            const double sg = k < se.sigma.size() && std::isfinite(se.sigma[k]) ? se.sigma[k] : 0;
            if (!std::isfinite(se.x[k]) || !std::isfinite(se.y[k]) || (log_y && !(se.y[k] > 0)))
                continue;
            xlo = std::min(xlo, se.x[k]);
            xhi = std::max(xhi, se.x[k]);
            ylo = std::min(ylo, log_y ? se.y[k] : se.y[k] - sg);
            yhi = std::max(yhi, log_y ? se.y[k] : se.y[k] + sg);
        }
    std::ostringstream s;
    s << "set title " << quote(title) << "\n";
    if (!std::isfinite(xlo)) {
        // Nothing to draw: say so in the frame rather than leave an empty plot.
        s << "set xrange [0:1]\nset yrange [0:1]\nunset xtics\nunset ytics\n"
          << "set label 1 'no finite data' at graph 0.5, 0.5 center\nplot NaN notitle\n";
        return s.str();
    }
    s << axis("x", xlo, xhi, xlabel, 6);
    if (log_y)
        s << log_axis("y", ylo, yhi, ylabel);
    else {
        // A little room above and below the data so no marker sits on the frame.
        const double pad = 0.04 * std::max(yhi - ylo, 1e-12 * std::max(1.0, std::fabs(yhi)));
        s << axis("y", ylo - pad, yhi + pad, ylabel, 6);
    }
    // Points at the range's ends would sit on the frame: widen x by a little past its ticks.
    const Ticks tx = nice_ticks(xlo, xhi, 6);
    const double xpad = 0.03 * (tx.hi - tx.lo);
    s << "set xrange [" << num(tx.lo - xpad) << ":" << num(tx.hi + xpad) << "]\n";
    s << "set key outside top center horizontal Left reverse samplen 3 spacing 1.1 width 1\n";
    std::vector<std::vector<double>> rows;
    std::string plot = "plot ";
    for (size_t k = 0; k < series.size(); k++) {
        const auto &se = series[k];
        const std::string name = block + std::to_string(k);
        rows.clear();
        const bool bars = !se.sigma.empty();
        for (size_t i = 0; i < se.x.size() && i < se.y.size(); i++)
            rows.push_back({se.x[i], se.y[i], bars && i < se.sigma.size() ? se.sigma[i] : 0.0});
        s << datablock(name, rows);
        const std::string lt = "lt " + std::to_string(k + 1);
        // Many points: a marker on every n-th only, so the markers still tell the series apart.
        const size_t n = se.x.size();
        const std::string pi = n > 24 ? " pi " + std::to_string((n + 11) / 12) : "";
        // Error bars first, so the series' markers sit on top of them.
        if (bars)
            plot += std::string(k ? ", " : "") + name + " using 1:2:3 with yerrorbars " + lt + " dt 1 ps 0 lw 1.5 notitle";
        plot += (k || bars ? ", " : "") + name + " using 1:2 with linespoints " + lt + pi + " title " + quote(se.name);
    }
    s << plot << "\n";
    return s.str();
}

} // namespace zc::report
