// zoomcal's tables against lensfun's own interpolation, on lensfun's own database (issue 12).
//
// Protocol: every lens of the installed lensfun database (Debian liblensfun-data-v1, read with
// liblensfun-dev's lfDatabase) with at least 6 distortion calibrations of one model at
// distinct focal lengths. Each interior focal length is left out in turn; from the others
//   - zoomcal: a 1-D table (zoom axis = focal length in mm, one focus node) whose channels are
//     the model's terms (ptlens a, b, c; poly3 k1; poly5 k1, k2), built with the builder's
//     defaults (build_table, as `zoomcal table build` does) and read back with lib's
//     zc_table_eval at the held-out focal length;
//   - lensfun: an lfLens holding the same calibrations, lfLens::InterpolateDistortion at it.
// Error: the distortion displacement r_d - r_u at normalised radius 0.5, 0.8 and 1.0 (lensfun's
// normalisation), the largest of the three |estimate - truth|. Printed: median and p90 of each
// and their ratios (zoomcal / lensfun), for the makers A-M (development) and N-Z (held out
// for verification) separately and for all, with a bootstrap interval over lenses of each
// ratio; then zoomcal's own interpolation-error estimate
// against the actual error; then the paper's Table 10 leave-one-out figures.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <lensfun/lensfun.h>

#include "io/observations.h"
#include "table/builder.h"
#include "table/grid.h"
#include "table/interp.h"
#include "table/table_image.h"
#include "zoomcal/zoomcal.h"

using namespace zc::table;

namespace {

// r_d(r_u) of a lensfun distortion model.
double distorted(lfDistortionModel m, const float *k, double r)
{
    switch (m) {
    case LF_DIST_MODEL_POLY3: return r * (1 - k[0] + k[0] * r * r);
    case LF_DIST_MODEL_POLY5: return r * (1 + k[0] * r * r + k[1] * r * r * r * r);
    case LF_DIST_MODEL_PTLENS:
        return r * (k[0] * r * r * r + k[1] * r * r + k[2] * r + 1 - k[0] - k[1] - k[2]);
    default: return r;
    }
}

int n_terms(lfDistortionModel m)
{
    return m == LF_DIST_MODEL_POLY3 ? 1 : m == LF_DIST_MODEL_POLY5 ? 2 : 3;
}

// Largest displacement error of `est` against `truth` at r = 0.5, 0.8, 1.0.
double displacement_error(lfDistortionModel m, const float *est, const float *truth)
{
    double e = 0;
    for (double r : {0.5, 0.8, 1.0})
        e = std::max(e, std::fabs(distorted(m, est, r) - distorted(m, truth, r)));
    return e;
}

struct Calib {
    double focal;
    float k[3];
};

struct Case {
    std::string maker, model;
    lfDistortionModel m;
    std::vector<Calib> c; // sorted by focal, distinct
};

bool first_half(const std::string &maker)
{
    const char c = char(std::toupper(static_cast<unsigned char>(maker.empty() ? ' ' : maker[0])));
    return c >= 'A' && c <= 'M';
}

std::vector<Case> cases_of(const lfDatabase &db)
{
    std::vector<Case> out;
    const lfLens *const *lenses = db.GetLenses();
    for (size_t i = 0; lenses && lenses[i]; i++) {
        const lfLens *l = lenses[i];
        if (!l->CalibDistortion)
            continue;
        std::map<int, std::vector<Calib>> by_model;
        for (size_t j = 0; l->CalibDistortion[j]; j++) {
            const lfLensCalibDistortion *d = l->CalibDistortion[j];
            if (d->Model == LF_DIST_MODEL_NONE)
                continue;
            by_model[d->Model].push_back({double(d->Focal), {d->Terms[0], d->Terms[1], d->Terms[2]}});
        }
        for (auto &[m, cs] : by_model) {
            std::stable_sort(cs.begin(), cs.end(),
                             [](const Calib &a, const Calib &b) { return a.focal < b.focal; });
            cs.erase(std::unique(cs.begin(), cs.end(),
                                 [](const Calib &a, const Calib &b) { return a.focal == b.focal; }),
                     cs.end());
            if (cs.size() < 6)
                continue;
            const char *mk = lf_mlstr_get(l->Maker), *md = lf_mlstr_get(l->Model);
            out.push_back({mk ? mk : "", md ? md : "", lfDistortionModel(m), cs});
        }
    }
    return out;
}

// The GRID of a lens's calibrations without index `skip`: zoom = focal (mm), one focus node.
Grid grid_without(const Case &cs, size_t skip)
{
    Grid g;
    g.source = cs.maker + " " + cs.model;
    g.focus = {0};
    const int nt = n_terms(cs.m);
    static const char *names[3][3] = {{"k1"}, {"k1", "k2"}, {"a", "b", "c"}};
    const int set = cs.m == LF_DIST_MODEL_POLY3 ? 0 : cs.m == LF_DIST_MODEL_POLY5 ? 1 : 2;
    for (int t = 0; t < nt; t++) {
        g.channels.push_back(names[set][t]);
        g.values.emplace_back();
        g.sigma.emplace_back();
        g.value_column.push_back(3 + t);
    }
    for (size_t i = 0; i < cs.c.size(); i++) {
        if (i == skip)
            continue;
        g.zoom.push_back(cs.c[i].focal);
        g.line.push_back(int(i) + 2);
        for (int t = 0; t < nt; t++)
            g.values[size_t(t)].push_back(double(cs.c[i].k[t]));
    }
    return g;
}

struct Row {
    size_t lens; // index of the case (lens and model): the unit the bootstrap resamples
    bool a_to_m;
    double zc, lf;          // errors
    double predicted = -1;  // zoomcal's estimate of its displacement error, -1 when none
};

double quantile(std::vector<double> v, double q)
{
    if (v.empty())
        return NAN;
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const size_t i = size_t(pos);
    const double f = pos - double(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// The sampling spread of a ratio of quantiles: the lenses (not the focal lengths, which are
// correlated within a lens) resampled with replacement kBootstrap times (a fixed seed, so runs
// repeat), the ratio zoomcal / lensfun of the q-quantiles of each resample; its 5 % and 95 %
// points. It says how far the figure could move on another set of lenses of the same kind.
constexpr int kBootstrap = 1000;
struct Interval {
    double lo, hi;
};

size_t lenses_in(const std::vector<Row> &rows, int half)
{
    std::vector<size_t> l;
    for (const Row &r : rows)
        if (half < 0 || r.a_to_m == (half == 0))
            l.push_back(r.lens);
    std::sort(l.begin(), l.end());
    return size_t(std::unique(l.begin(), l.end()) - l.begin());
}

Interval bootstrap_ratio(const std::vector<Row> &rows, int half, double q)
{
    std::map<size_t, std::vector<const Row *>> by_lens;
    for (const Row &r : rows)
        if (half < 0 || r.a_to_m == (half == 0))
            by_lens[r.lens].push_back(&r);
    std::vector<const std::vector<const Row *> *> lenses;
    for (const auto &[k, v] : by_lens)
        lenses.push_back(&v);
    if (lenses.empty())
        return {NAN, NAN};
    uint64_t state = 0x9e3779b97f4a7c15u; // splitmix64: the same sequence on every platform
    auto next = [&state]() {
        uint64_t z = (state += 0x9e3779b97f4a7c15u);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
        return z ^ (z >> 31);
    };
    std::vector<double> ratios;
    for (int b = 0; b < kBootstrap; b++) {
        std::vector<double> zc, lf;
        for (size_t i = 0; i < lenses.size(); i++)
            for (const Row *r : *lenses[size_t(next() % lenses.size())]) {
                zc.push_back(r->zc);
                lf.push_back(r->lf);
            }
        ratios.push_back(quantile(zc, q) / quantile(lf, q));
    }
    return {quantile(ratios, 0.05), quantile(ratios, 0.95)};
}

void print_half(const char *label, const std::vector<Row> &rows, int half)
{
    std::vector<double> zc, lf, ratio;
    size_t better = 0;
    for (const Row &r : rows)
        if (half < 0 || r.a_to_m == (half == 0)) {
            zc.push_back(r.zc);
            lf.push_back(r.lf);
            better += r.zc < r.lf;
            if (r.predicted > 0)
                ratio.push_back(r.zc / r.predicted);
        }
    const double zm = quantile(zc, 0.5), lm = quantile(lf, 0.5), z9 = quantile(zc, 0.9),
                 l9 = quantile(lf, 0.9);
    const Interval med = bootstrap_ratio(rows, half, 0.5), p90 = bootstrap_ratio(rows, half, 0.9);
    std::printf("%-5s n %4zu | zoomcal median %.3e p90 %.3e | lensfun median %.3e p90 %.3e | "
                "ratio median %.3fx p90 %.3fx | zoomcal better at %.1f %%",
                label, zc.size(), zm, z9, lm, l9, zm / lm, z9 / l9,
                zc.empty() ? 0.0 : 100.0 * double(better) / double(zc.size()));
    if (!ratio.empty())
        std::printf(" | actual/predicted median %.2f (p10 %.2f, p90 %.2f, n %zu)",
                    quantile(ratio, 0.5), quantile(ratio, 0.1), quantile(ratio, 0.9),
                    ratio.size());
    std::printf("\n      ratio's 90 %% bootstrap interval over lenses (%d resamples of %zu "
                "lenses): median %.3f .. %.3f, p90 %.3f .. %.3f\n",
                kBootstrap, lenses_in(rows, half), med.lo, med.hi, p90.lo, p90.hi);
}

// Table 10 of the paper: each interior zoom row / focus column left out, rebuilt, read back.
void table10_figures()
{
    const char *src = std::getenv("ZC_SOURCE_DIR");
    const std::string path = std::string(src ? src : ".") + "/tables/kth-table10.csv";
    Grid g;
    try {
        g = to_grid(parse_grid_csv(zc::read_text_file(path), path));
    } catch (const std::exception &e) {
        std::printf("Table 10: skipped (%s)\n", e.what());
        return;
    }
    for (Axis axis : {Axis::zoom, Axis::focus}) {
        std::vector<double> e;
        const size_t lines = axis == Axis::zoom ? g.nz() : g.nf();
        for (size_t k = 1; k + 1 < lines; k++) {
            const Grid rest = axis == Axis::zoom ? without_zoom_row(g, k) : without_focus_column(g, k);
            const TableImage img(build_table(rest, BuildOptions{}).image);
            const size_t across = axis == Axis::zoom ? g.nf() : g.nz();
            for (size_t m = 0; m < across; m++) {
                const size_t i = axis == Axis::zoom ? k : m, j = axis == Axis::zoom ? m : k;
                const double truth = g.values[0][g.node(i, j)];
                zc_real v = 0;
                zc_table_eval(&img.table(), 0, zc_real(g.zoom[i]), zc_real(g.focus[j]), &v);
                e.push_back(std::fabs(double(v) - truth) / truth);
            }
        }
        const ErrorStats s = error_stats(e);
        std::printf("Table 10 leave-one-out, %s: median %.2f %% max %.2f %% (n %zu; targets %s)\n",
                    axis == Axis::zoom ? "zoom rows" : "focus columns", 100 * s.median,
                    100 * s.max, s.n,
                    axis == Axis::zoom ? "0.8 % / 5 %" : "0.9 % / 5.5 %");
    }
}

} // namespace

int main()
{
    lfDatabase db;
    if (db.Load() != LF_NO_ERROR) {
        std::printf("bench_lensfun: skipped: lensfun's database did not load "
                    "(install liblensfun-data-v1)\n");
        table10_figures();
        return 0;
    }
    const std::vector<Case> cases = cases_of(db);
    std::vector<Row> rows;
    size_t failed = 0;
    for (const Case &cs : cases)
        for (size_t k = 1; k + 1 < cs.c.size(); k++) {
            const Calib &truth = cs.c[k];
            // lensfun
            lfLens lens;
            for (size_t i = 0; i < cs.c.size(); i++)
                if (i != k) {
                    lfLensCalibDistortion d{};
                    d.Model = cs.m;
                    d.Focal = float(cs.c[i].focal);
                    std::copy(cs.c[i].k, cs.c[i].k + 3, d.Terms);
                    lens.AddCalibDistortion(&d);
                }
            lfLensCalibDistortion lres{};
            if (!lens.InterpolateDistortion(float(truth.focal), lres)) {
                failed++;
                continue;
            }
            // zoomcal
            float zk[3] = {0, 0, 0};
            double predicted = -1;
            try {
                const Grid g = grid_without(cs, k);
                BuildOptions opt;
                opt.input_description = g.source;
                // ZC_BENCH_BASELINE=1: the protocol as a new user ran it (motor axis).
                opt.zoom_is_focal = !std::getenv("ZC_BENCH_BASELINE");
                const TableImage img(build_table(g, opt).image);
                double e[3] = {0, 0, 0};
                bool have_e = true;
                for (int t = 0; t < n_terms(cs.m); t++) {
                    zc_real v, ev;
                    if (zc_table_eval(&img.table(), t, zc_real(truth.focal), 0, &v) < 0)
                        throw std::runtime_error("lookup failed");
                    zk[t] = float(v);
                    have_e = have_e &&
                             zc_table_interp_error(&img.table(), t, zc_real(truth.focal), 0, &ev) >= 0;
                    e[t] = have_e ? double(ev) : 0;
                }
                // The terms' estimated errors as a displacement error: root sum of squares of
                // each term's error times its effect on r_d, the largest at the three radii.
                if (have_e) {
                    predicted = 0;
                    for (double r : {0.5, 0.8, 1.0}) {
                        double q = 0;
                        for (int t = 0; t < n_terms(cs.m); t++) {
                            float unit[3] = {0, 0, 0}, zero[3] = {0, 0, 0};
                            unit[t] = 1;
                            const double b = distorted(cs.m, unit, r) - distorted(cs.m, zero, r);
                            q += e[t] * b * e[t] * b;
                        }
                        predicted = std::max(predicted, std::sqrt(q));
                    }
                }
            } catch (const std::exception &e) {
                std::fprintf(stderr, "bench_lensfun: %s %s at %g mm: %s\n", cs.maker.c_str(),
                             cs.model.c_str(), truth.focal, e.what());
                failed++;
                continue;
            }
            rows.push_back({size_t(&cs - cases.data()), first_half(cs.maker), displacement_error(cs.m, zk, truth.k),
                            displacement_error(cs.m, lres.Terms, truth.k), predicted});
        }
    std::printf("leave-one-out on lensfun's database: %zu lenses with >= 6 distortion "
                "calibrations of one model, %zu held-out focal lengths (%zu failed)\n",
                cases.size(), rows.size(), failed);
    std::printf("error: largest |displacement error| at r = 0.5, 0.8, 1.0 (lensfun's normalised "
                "radius); ratio = zoomcal / lensfun (target: median <= 0.9x, p90 <= 1.0x)\n");
    print_half("A-M", rows, 0);
    // ZC_BENCH_DEV=1: development on A-M only (issue 12's data discipline: N-Z not printed).
    if (!std::getenv("ZC_BENCH_DEV")) {
        print_half("N-Z", rows, 1);
        print_half("all", rows, -1);
    }
    table10_figures();
    return 0;
}
