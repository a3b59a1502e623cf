#include "report/html.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "cli/command.h"
#include "report/gnuplot.h"
#include "zoomcal/zoomcal.h"

namespace zc::report {

std::string html_escape(const std::string &text)
{
    std::string out;
    for (char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

namespace {

std::string g(double v, int digits = 6)
{
    if (!std::isfinite(v))
        return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string now_utc()
{
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
    return buf;
}

const char *const kStyle = R"(
body { font-family: sans-serif; color: #111; background: #fff; margin: 1.5em auto; max-width: 1000px; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #bbb; margin-top: 1.6em; }
table.facts, table.params { border-collapse: collapse; margin: 0.6em 0; }
table.facts th, table.facts td, table.params th, table.params td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
table.params td.n { text-align: right; font-variant-numeric: tabular-nums; }
table.facts th, table.params th { background: #f2f2f2; font-weight: 600; }
figure.zc-figure { margin: 1.4em 0; break-inside: avoid; page-break-inside: avoid; }
figure.zc-figure svg { display: block; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #333; margin-top: 0.4em; }
.notes li { color: #7a4b00; }
code { font-size: 0.95em; }
@media print { body { max-width: none; margin: 0; } h2 { break-after: avoid; } }
)";

void fact(std::ostringstream &s, const std::string &name, const std::string &value)
{
    s << "<tr><th>" << html_escape(name) << "</th><td>" << value << "</td></tr>\n";
}

} // namespace

Report build_report(const ReportInputs &in)
{
    if (!in.result && !in.grid && !in.zoom_observations)
        throw UsageError("nothing to report: give --result RESULT.yaml, --grid GRID.csv or --zoom-observations");
    require_gnuplot("zoomcal report");
    Report rep;
    std::vector<FigureSpec> setting, zoom;
    if (in.result)
        setting = setting_figures(*in.result, in.observations ? &*in.observations : nullptr, &rep.notes);
    if (in.grid || in.table || in.pp || in.zoom_observations) {
        ZoomInputs z;
        z.grid = in.grid ? &*in.grid : nullptr;
        z.table = in.table ? &*in.table : nullptr;
        z.pp = in.pp ? &*in.pp : nullptr;
        z.zoom_observations = in.zoom_observations ? &*in.zoom_observations : nullptr;
        z.zoom_observations_path = in.zoom_observations_path;
        if (in.table && in.table->width > 0) {
            z.width = in.table->width;
            z.height = in.table->height;
        } else if (in.result) {
            z.width = in.result->width;
            z.height = in.result->height;
        }
        zoom = zoom_figures(z, &rep.notes);
    }

    std::ostringstream s;
    std::string what;
    if (in.grid)
        what = "a zoom lens: " + std::to_string(in.grid->nz()) + " zoom x " + std::to_string(in.grid->nf()) +
               " focus settings";
    if (in.result)
        what += std::string(what.empty() ? "" : "; ") + "one setting: " + std::to_string(in.result->images.size()) +
                " images";
    if (what.empty())
        what = "the principal point by zooming";
    const std::string title = in.title.empty() ? "zoomcal calibration report" : in.title;
    s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      << "<meta name=\"generator\" content=\"zoomcal " << ZOOMCAL_VERSION_STRING << "\">\n"
      << "<title>" << html_escape(title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
    s << "<header>\n<h1>" << html_escape(title) << "</h1>\n<p>" << html_escape(what) << "</p>\n";
    s << "<table class=\"facts\">\n";
    fact(s, "made", html_escape(in.date.empty() ? now_utc() : in.date) + " by zoomcal " + ZOOMCAL_VERSION_STRING);
    std::string files;
    auto file = [&](const std::string &role, const std::string &path) {
        if (!path.empty())
            files += "<div>" + html_escape(role) + ": <code>" + html_escape(path) + "</code></div>";
    };
    if (in.result)
        file("result", in.result->path);
    if (in.observations)
        file("observations", in.observations_path);
    if (in.grid)
        file("grid", in.grid->source);
    if (in.table)
        file("table", in.table->path);
    if (in.pp)
        file("principal point", in.pp->path);
    if (in.zoom_observations)
        file("zoom sequence", in.zoom_observations_path);
    fact(s, "from", files);
    if (in.result) {
        const Result &r = *in.result;
        if (!r.version.empty() || !r.source.empty())
            fact(s, "calibrated", "by zoomcal " + html_escape(r.version.empty() ? "(version not recorded)" : r.version) +
                                      (r.source.empty() ? "" : " from <code>" + html_escape(r.source) + "</code>"));
        fact(s, "image size", std::to_string(r.width) + " x " + std::to_string(r.height) + " px");
        bool weighted = false;
        if (in.observations)
            for (const auto &o : *in.observations)
                weighted = weighted || o.sigma > 0;
        fact(s, "sigma0",
             g(r.sigma0, 4) + (!in.observations ? " (px for unweighted observations; no unit when they carry a sigma)"
                               : weighted      ? " (no unit: relative to the observations' a priori sigma)"
                                               : " px (unweighted observations)"));
        fact(s, "rms", g(r.rms, 4) + " px (sqrt of the mean of vx^2 + vy^2)");
        fact(s, "redundancy",
             (r.redundancy >= 0 ? std::to_string(r.redundancy) : std::string("n/a")) +
                 (r.equations >= 0 ? " (" + std::to_string(r.equations) + " equations, " + std::to_string(r.unknowns) +
                                         " unknowns; relative " + g(r.relative_redundancy, 3) + ")"
                                   : ""));
        fact(s, "adjustment",
             std::string(r.has_converged ? (r.converged ? "converged" : "<b>did not converge</b>") : "n/a") +
                 (r.iterations >= 0 ? " in " + std::to_string(r.iterations) + (r.iterations == 1 ? " iteration" : " iterations") : "") + ", " +
                 std::to_string(r.residuals.size()) + " residuals, " + std::to_string(r.blunders.size()) +
                 " blunders removed");
    } else if (in.table && in.table->width > 0)
        fact(s, "image size", g(in.table->width) + " x " + g(in.table->height) + " px");
    if (in.grid) {
        std::string zs, fs;
        for (double z : in.grid->zoom)
            zs += (zs.empty() ? "" : ", ") + g(z);
        for (double f : in.grid->focus)
            fs += (fs.empty() ? "" : ", ") + g(f);
        fact(s, "settings", "zoom " + zs + "; focus " + fs + " (motor units)");
        std::string ch;
        for (const auto &c : in.grid->channels)
            ch += (ch.empty() ? "" : ", ") + c;
        fact(s, "channels", html_escape(ch));
    }
    if (in.pp)
        fact(s, "principal point",
             "x0 = " + g(in.pp->x0, 8) + " +- " + g(in.pp->sigma_x0, 2) + " px, y0 = " + g(in.pp->y0, 8) + " +- " +
                 g(in.pp->sigma_y0, 2) + " px (rms line distance " + g(in.pp->sigma0, 3) + " px)");
    s << "</table>\n";
    if (in.result) {
        const Result &r = *in.result;
        s << "<table class=\"params\">\n<tr><th>parameter</th><th>value</th><th>sigma</th><th></th></tr>\n";
        for (const char *n : {"fx", "fy", "x0", "y0", "a1", "a2", "a3", "p1", "p2", "p3"})
            s << "<tr><td>" << n << "</td><td class=\"n\">" << g(r.value(n), 8) << "</td><td class=\"n\">"
              << g(r.sigma_of(n), 3) << "</td><td>" << (r.is_fixed(n) ? "fixed" : "") << "</td></tr>\n";
        s << "</table>\n";
    }
    s << "</header>\n";

    int number = 0;
    auto emit = [&](const std::vector<FigureSpec> &figs) {
        for (const auto &f : figs) {
            number++;
            const std::string svg = render(f.body, f.width, f.height, Format::svg);
            s << "<figure class=\"zc-figure\" id=\"fig-" << f.key << "\" data-key=\"" << f.key << "\">\n"
              << inline_svg(svg, "f" + std::to_string(number) + "_") << "\n<figcaption><b>Figure " << number << ". "
              << html_escape(f.title) << ".</b> " << html_escape(f.caption) << "</figcaption>\n</figure>\n";
            rep.keys.push_back(f.key);
        }
    };
    if (!zoom.empty()) {
        s << "<section>\n<h2>The zoom lens</h2>\n";
        emit(zoom);
        s << "</section>\n";
    }
    if (!setting.empty()) {
        s << "<section>\n<h2>One setting" +
                 (in.result && !in.result->source.empty() ? ": " + html_escape(in.result->source) : std::string())
          << "</h2>\n";
        emit(setting);
        s << "</section>\n";
    }
    if (!rep.notes.empty()) {
        s << "<section class=\"notes\">\n<h2>Not shown</h2>\n<ul>\n";
        for (const auto &n : rep.notes)
            s << "<li>" << html_escape(n) << "</li>\n";
        s << "</ul>\n</section>\n";
    }
    s << "<footer><p>" << number << " figures, drawn by gnuplot. zoomcal " << ZOOMCAL_VERSION_STRING
      << ".</p></footer>\n</body>\n</html>\n";
    rep.figures = number;
    rep.html = s.str();
    return rep;
}

} // namespace zc::report
