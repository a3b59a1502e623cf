// zoomcal simulate: Monte Carlo over synthetic observations of the paper's targets, to plan a
// target and a geometry before building them (sections 3.4, 4.2, 6.1.3). Prints the paper's
// tables as text and writes them as CSV, the sweeps of Figs. 6-7 also as PNG.
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include "io/yaml_read.h"
#include <map>
#include <memory>
#include <set>

#include "cli/args.h"
#include "cli/command.h"
#include "io/observations.h"
#include "io/output_file.h"
#include "report/gnuplot.h"
#include "simulate/plot.h"
#include "simulate/studies.h"

namespace zc {
namespace {

using namespace simulate;

const char *const kHelp =
    "usage: zoomcal simulate [options]\n"
    "\n"
    "Synthetic calibrations with known truth (Li & Lavest 1995, sections 3.4, 4.2, 6.1.3).\n"
    "Reports (default: all): table2 (true/computed/sigma, cases I and II), correlation\n"
    "(Tables 3-4), compensation (Table 5), principal-point (Tables 8-9: cube, moving\n"
    "pattern), sweep-noise (Fig. 6), sweep-images (Fig. 7), monte-carlo (spread vs sigma).\n"
    "\n"
    "options:\n"
    "  --report LIST          comma-separated reports, or 'all'\n"
    "  --scenario NAME        scenario of the sweeps and the Monte Carlo: case-I (default),\n"
    "                         case-II, cube, moving\n"
    "  --images M             images per calibration (default 1, as the paper's tables)\n"
    "  --sigma PX             image noise (default 0.2; the images sweep uses 0.5 as Fig. 7)\n"
    "  --trials N             Monte Carlo trials (default 200)\n"
    "  --seed K               random seed (default 1)\n"
    "  --camera FX,FY,X0,Y0   override the scenario's camera (px)\n"
    "  --pose TX,TY,TZ,A,B,G  override the first pose (mm, degrees)\n"
    "  --config FILE.yaml     the same settings from a YAML file (keys: scenario, images,\n"
    "                         sigma, trials, seed, camera [fx,fy,x0,y0], pose [6 values])\n"
    "  --out-dir DIR          CSV and PNG output directory (default simulate-out)\n"
    "  --write-observations F also write the scenario's noisy observations as OBS.csv\n";

struct Settings {
    std::set<std::string> reports;
    std::string scenario = "case-I";
    int images = 1, trials = 200;
    double sigma = 0.2;
    unsigned long seed = 1;
    std::vector<double> camera, pose;
    std::string out_dir = "simulate-out";
    std::string observations;
};

bool wants(const Settings &s, const std::string &r) { return s.reports.count("all") || s.reports.count(r); }

void apply_overrides(const Settings &st, Scenario *s)
{
    s->sigma = st.sigma;
    if (st.camera.size() == 4) {
        s->camera.intrinsics(adjust::FX) = st.camera[0];
        s->camera.intrinsics(adjust::FY) = st.camera[1];
        s->camera.intrinsics(adjust::X0) = st.camera[2];
        s->camera.intrinsics(adjust::Y0) = st.camera[3];
    }
    if (st.pose.size() == 6) {
        adjust::Pose p;
        p << st.pose[0], st.pose[1], st.pose[2], deg(st.pose[3]), deg(st.pose[4]), deg(st.pose[5]);
        s->poses = orbit_poses(p, s->aim, int(s->poses.size()), deg(15), deg(10));
    }
}

Scenario make(const Settings &st, const std::string &name)
{
    Scenario s = scenario(name, st.images);
    apply_overrides(st, &s);
    return s;
}

void read_config(const std::string &path, Settings *st)
{
    cv::FileStorage fs = io::open_yaml_file(path); // io/yaml_read.h
    auto real = [&](const char *key, double *out) {
        cv::FileNode n = fs[key];
        if (n.empty())
            return;
        if (!n.isReal() && !n.isInt())
            throw InputError(path + ": key '" + key + "' must be a number");
        *out = double(n);
        if (!std::isfinite(*out))
            throw InputError(path + ": key '" + key + "' is not finite");
    };
    auto list = [&](const char *key, size_t size, std::vector<double> *out) {
        cv::FileNode n = fs[key];
        if (n.empty())
            return;
        if (!n.isSeq() || n.size() != size)
            throw InputError(path + ": key '" + key + "' must be a list of " + std::to_string(size) + " numbers");
        out->clear();
        for (const auto &v : n) {
            if (!v.isReal() && !v.isInt())
                throw InputError(path + ": key '" + key + "' must hold numbers");
            out->push_back(double(v));
        }
    };
    if (!fs["scenario"].empty())
        st->scenario = std::string(fs["scenario"]);
    double v = st->images;
    real("images", &v);
    st->images = int(v);
    real("sigma", &st->sigma);
    v = st->trials;
    real("trials", &v);
    st->trials = int(v);
    v = double(st->seed);
    real("seed", &v);
    st->seed = (unsigned long)v;
    list("camera", 4, &st->camera);
    list("pose", 6, &st->pose);
}

// Every file written, for the closing list (only what was really written is named).
std::vector<std::string> &written()
{
    static std::vector<std::string> files;
    return files;
}

// CSV outputs are composed in memory (open_memstream) and written atomically by close_csv,
// so a failed run leaves the previous files as they were.
struct CsvBuffer {
    std::string path;
    char *data = nullptr;
    size_t size = 0;
};

std::map<std::FILE *, std::unique_ptr<CsvBuffer>> &csv_buffers()
{
    static std::map<std::FILE *, std::unique_ptr<CsvBuffer>> buffers;
    return buffers;
}

std::FILE *open_csv(const Settings &st, const std::string &name)
{
    auto b = std::make_unique<CsvBuffer>();
    b->path = st.out_dir + "/" + name;
    std::FILE *f = ::open_memstream(&b->data, &b->size);
    if (!f)
        throw InputError(b->path + ": cannot compose the CSV (" + std::strerror(errno) + ")");
    csv_buffers()[f] = std::move(b);
    return f;
}

void close_csv(std::FILE *f)
{
    std::unique_ptr<CsvBuffer> b = std::move(csv_buffers()[f]);
    csv_buffers().erase(f);
    const bool ok = std::fclose(f) == 0;
    const std::string bytes = ok && b->data ? std::string(b->data, b->size) : std::string();
    std::free(b->data);
    if (!ok)
        throw InputError(b->path + ": cannot compose the CSV");
    io::write_file_atomic(b->path, bytes);
    written().push_back(b->path);
}

void print_estimates(const std::string &title, const std::vector<std::string> &labels, const std::vector<Estimate> &es,
                     std::FILE *csv)
{
    std::printf("\n%s\n%-10s %10s", title.c_str(), "parameter", "true");
    for (const auto &l : labels)
        std::printf(" | %-22s", l.c_str());
    std::printf("\n%-10s %10s", "", "");
    for (size_t k = 0; k < labels.size(); k++)
        std::printf(" | %11s %10s", "computed", "sigma");
    std::printf("\n");
    const auto &names = table_parameters();
    for (size_t p = 0; p < names.size(); p++) {
        const bool ang = p >= 7;
        std::printf("%-10s %10.3f", (names[p] + (ang ? " (deg)" : "")).c_str(), es[0].truth[p]);
        for (size_t k = 0; k < es.size(); k++) {
            std::printf(" | %11.3f %10.4f", es[k].computed[p], es[k].sigma[p]);
            std::fprintf(csv, "%s,%s,%.10g,%.10g,%.10g\n", labels[k].c_str(), names[p].c_str(), es[k].truth[p],
                         es[k].computed[p], es[k].sigma[p]);
        }
        std::printf("\n");
    }
    std::printf("%-10s %10s", "sigma0", "");
    for (size_t k = 0; k < es.size(); k++) {
        std::printf(" | %11.4f %10s", es[k].sigma0, "");
        std::fprintf(csv, "%s,sigma0,,%.10g,\n", labels[k].c_str(), es[k].sigma0);
    }
    std::printf("\n");
}

void report_table2(const Settings &st, std::mt19937_64 &rng)
{
    std::vector<Estimate> es = {estimate(make(st, "case-I"), rng), estimate(make(st, "case-II"), rng)};
    std::FILE *csv = open_csv(st, "table2.csv");
    std::fprintf(csv, "case,parameter,true,computed,sigma\n");
    print_estimates("Table 2: accuracy of two configurations (3-plane object; I parallel, II rotated)",
                    {"case I", "case II"}, es, csv);
    close_csv(csv);
    for (int c = 0; c < 2; c++) {
        const char *name = c == 0 ? "case-I" : "case-II";
        std::printf("\nTable %d: correlation between parameters, %s\n%-6s", 3 + c, name, "");
        const auto &names = table_parameters();
        std::FILE *f = open_csv(st, std::string("correlation_") + name + ".csv");
        std::fprintf(f, "parameter");
        for (const auto &n : names) {
            std::printf(" %6s", n.c_str());
            std::fprintf(f, ",%s", n.c_str());
        }
        std::printf("\n");
        std::fprintf(f, "\n");
        for (int a = 0; a < 10; a++) {
            std::printf("%-6s", names[a].c_str());
            std::fprintf(f, "%s", names[a].c_str());
            for (int b = 0; b < 10; b++) {
                std::printf(" %6.2f", es[c].correlation(a, b));
                std::fprintf(f, ",%.6f", es[c].correlation(a, b));
            }
            std::printf("\n");
            std::fprintf(f, "\n");
        }
        close_csv(f);
    }
}

void report_offsets(const Settings &st, std::mt19937_64 &rng, const std::string &scenario_name,
                    const std::string &title, const std::string &file, const std::vector<OffsetCase> &cases)
{
    auto es = fixed_offsets(make(st, scenario_name), rng, cases);
    std::vector<std::string> labels;
    for (const auto &c : cases)
        labels.push_back(c.label);
    std::FILE *csv = open_csv(st, file);
    std::fprintf(csv, "case,parameter,true,computed,sigma\n");
    print_estimates(title, labels, es, csv);
    close_csv(csv);
}

void write_sweep(const Settings &st, const Sweep &sw, const std::string &stem, const std::string &xlabel)
{
    const auto &names = table_parameters();
    std::FILE *csv = open_csv(st, stem + ".csv");
    std::fprintf(csv, "%s", xlabel.c_str());
    for (const auto &n : names)
        std::fprintf(csv, ",sigma_%s", n.c_str());
    std::fprintf(csv, "\n");
    std::printf("\n%s: sigma-hat per parameter (px, mm, deg)\n%8s", stem.c_str(), "x");
    for (const auto &n : names)
        std::printf(" %9s", n.c_str());
    std::printf("\n");
    for (size_t k = 0; k < sw.x.size(); k++) {
        std::fprintf(csv, "%.6g", sw.x[k]);
        std::printf("%8.3g", sw.x[k]);
        for (double v : sw.sigma[k]) {
            std::fprintf(csv, ",%.8g", v);
            std::printf(" %9.4g", v);
        }
        std::fprintf(csv, "\n");
        std::printf("\n");
    }
    close_csv(csv);
    struct Group {
        const char *suffix, *unit;
        int from, to;
    } groups[] = {{"intrinsics", "px", 0, 4}, {"translation", "mm", 4, 7}, {"rotation", "deg", 7, 10}};
    for (const auto &g : groups) {
        std::vector<Series> series;
        for (int p = g.from; p < g.to; p++) {
            Series s{names[p], {}};
            for (const auto &row : sw.sigma)
                s.y.push_back(row[p]);
            series.push_back(s);
        }
        const std::string png = st.out_dir + "/" + stem + "_" + g.suffix + ".png";
        plot_png(png, stem + ": sigma-hat of the " + g.suffix, xlabel, std::string("sigma-hat (") + g.unit + ")", sw.x,
                 series);
        written().push_back(png);
    }
}

bool report_monte_carlo(const Settings &st, std::mt19937_64 &rng)
{
    Scenario s = make(st, st.scenario);
    MonteCarlo mc = monte_carlo(s, st.trials, rng);
    const auto &names = table_parameters();
    std::FILE *csv = open_csv(st, "monte_carlo.csv");
    std::fprintf(csv, "parameter,predicted_sigma,spread,ratio,bias\n");
    std::printf("\nMonte Carlo, %s, %d trials, noise %.3g px: spread of the estimates vs predicted sigma\n",
                st.scenario.c_str(), st.trials, st.sigma);
    std::printf("%-10s %12s %12s %8s %12s\n", "parameter", "predicted", "spread", "ratio", "bias");
    double worst = 0;
    for (int k = 0; k < 10; k++) {
        double ratio = mc.spread[k] / mc.predicted[k];
        worst = std::max(worst, std::fabs(ratio - 1));
        std::printf("%-10s %12.5g %12.5g %8.3f %12.4g\n", names[k].c_str(), mc.predicted[k], mc.spread[k], ratio,
                    mc.bias[k]);
        std::fprintf(csv, "%s,%.8g,%.8g,%.6f,%.8g\n", names[k].c_str(), mc.predicted[k], mc.spread[k], ratio,
                     mc.bias[k]);
    }
    close_csv(csv);
    const bool honest = worst <= 0.15;
    std::printf("honest uncertainty: largest |spread/sigma - 1| = %.1f %% (%s 15 %%)\n", 100 * worst,
                honest ? "within" : "NOT within");
    return honest;
}

void write_scenario_observations(const Settings &st, std::mt19937_64 &rng)
{
    Scenario s = make(st, st.scenario);
    adjust::Problem p = observe(s.target, s.camera, s.poses, s.sigma, false, rng);
    std::vector<Observation> obs;
    for (const auto &im : p.images)
        for (const auto &pt : im.points) {
            Observation o;
            o.image = im.name;
            o.point = pt.point;
            o.X = pt.X(0);
            o.Y = pt.X(1);
            o.Z = pt.X(2);
            o.x = pt.x(0);
            o.y = pt.x(1);
            o.sigma = s.sigma > 0 ? s.sigma : 0;
            obs.push_back(o);
        }
    write_observations(st.observations, obs);
    std::printf("wrote %s: %s, %zu images, %zu observations, noise %.3g px\n", st.observations.c_str(),
                st.scenario.c_str(), p.images.size(), obs.size(), s.sigma);
}

int run(int argc, char **argv)
{
    cli::Args args(argc, argv,
                   {"report", "scenario", "images", "sigma", "trials", "seed", "camera", "pose", "config", "out-dir",
                    "write-observations"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    Settings st;
    if (args.has("config"))
        read_config(args.str("config"), &st);
    st.scenario = args.str("scenario", st.scenario);
    st.images = int(args.integer("images", st.images));
    st.sigma = args.real("sigma", st.sigma);
    st.trials = int(args.integer("trials", st.trials));
    st.seed = (unsigned long)args.integer("seed", long(st.seed));
    if (args.has("camera"))
        st.camera = args.reals("camera");
    if (args.has("pose"))
        st.pose = args.reals("pose");
    st.out_dir = args.str("out-dir", st.out_dir);
    st.observations = args.str("write-observations", "");
    for (const auto &r : args.has("report") ? args.list("report") : std::vector<std::string>{"all"})
        st.reports.insert(r);
    static const std::set<std::string> known = {"all", "table2", "correlation", "compensation", "principal-point",
                                                "sweep-noise", "sweep-images", "monte-carlo", "none"};
    for (const auto &r : st.reports)
        if (!known.count(r))
            throw UsageError("--report: unknown report '" + r + "'");
    if (st.images < 1 || st.images > 500)
        throw UsageError("--images must be 1..500");
    if (!(st.sigma >= 0) || st.sigma > 100)
        throw UsageError("--sigma must be in [0, 100] px");
    if (st.trials < 2 || st.trials > 100000)
        throw UsageError("--trials must be 2..100000");
    if (!st.camera.empty() && st.camera.size() != 4)
        throw UsageError("--camera takes FX,FY,X0,Y0");
    if (!st.pose.empty() && st.pose.size() != 6)
        throw UsageError("--pose takes TX,TY,TZ,ALPHA,BETA,GAMMA");
    (void)scenario(st.scenario, 1); // unknown names are usage errors
    if (::mkdir(st.out_dir.c_str(), 0777) != 0 && errno != EEXIST)
        throw InputError(st.out_dir + ": cannot create the output directory (" + std::strerror(errno) + ")");

    if (wants(st, "sweep-noise") || wants(st, "sweep-images"))
        report::require_gnuplot("zoomcal simulate (the sweep plots)");
    std::mt19937_64 rng(st.seed);
    bool ok = true;
    if (!st.observations.empty())
        write_scenario_observations(st, rng);
    if (wants(st, "table2") || wants(st, "correlation"))
        report_table2(st, rng);
    if (wants(st, "compensation"))
        report_offsets(st, rng, "case-I", "Table 5: compensation of a principal point fixed 5 px off (case I)",
                       "table5.csv",
                       {{"full calibration", false, false, {0, 0}},
                        {"fixed x0 +5 px", true, false, {5, 0}},
                        {"fixed y0 +5 px", false, true, {0, 5}}});
    if (wants(st, "principal-point")) {
        const std::vector<OffsetCase> cases = {{"full calibration", false, false, {0, 0}},
                                               {"d = (1,1) px", true, true, {1, 1}},
                                               {"d = (2,2) px", true, true, {2, 2}},
                                               {"d = (4,4) px", true, true, {4, 4}}};
        report_offsets(st, rng, "cube", "Table 8: principal-point influence (3-D cube)", "table8.csv", cases);
        report_offsets(st, rng, "moving", "Table 9: principal-point influence (moving flat pattern)", "table9.csv",
                       cases);
    }
    if (wants(st, "sweep-noise")) {
        Sweep sw = sweep_noise(make(st, st.scenario), {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}, rng);
        write_sweep(st, sw, "sweep_noise", "noise sigma0 (px)");
    }
    if (wants(st, "sweep-images")) {
        Sweep sw = sweep_images(make(st, st.scenario), {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.5, rng);
        write_sweep(st, sw, "sweep_images", "number of images");
    }
    if (wants(st, "monte-carlo"))
        ok = report_monte_carlo(st, rng);
    std::printf("\nwrote %zu files in %s/:", written().size(), st.out_dir.c_str());
    for (const auto &f : written())
        std::printf(" %s", f.substr(st.out_dir.size() + 1).c_str());
    std::printf("\n");
    return ok ? 0 : 1;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(simulate, "simulate", "Monte Carlo of synthetic calibrations: the paper's Tables 2-5, 8-9, Figs. 6-7",
                    zc::run);
