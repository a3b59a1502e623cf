#include "zoom/zoom_grid.h"
#include "adjust/robust.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "adjust/from_observations.h"
#include "cli/command.h"
#include "cli/parallel.h"
#include "io/csv.h"
#include "zcfw/manifest.h"

namespace zc::zoom {

namespace {

std::string at(const std::string &source, int line) { return source + ":" + std::to_string(line); }

std::string base_name(const std::string &path)
{
    auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string number(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

} // namespace

std::vector<Capture> parse_manifest(const std::string &text, const std::string &source)
{
    // Records by the host tool's one CSV reader (io/csv.h: RFC 4180, bounded), fields checked
    // by the firmware's own rules (zcfw/manifest.h).
    const io::CsvDocument doc = io::parse_csv(text, source);
    if (doc.records.empty())
        throw InputError(source + ": empty manifest (expected the header " ZCFW_MANIFEST_HEADER ")");
    static const char *const names[ZCFW_MF_COUNT] = {"file", "zoom", "focus", "iris", "frames", "timestamp"};
    const io::CsvRecord &head = doc.records.front();
    bool is_header = head.fields.size() == ZCFW_MF_COUNT;
    for (size_t k = 0; is_header && k < ZCFW_MF_COUNT; k++)
        is_header = head.fields[k] == names[k];
    if (!is_header)
        throw InputError(at(source, head.line) + ": header must be " ZCFW_MANIFEST_HEADER);
    std::vector<Capture> out;
    std::set<std::string> files;
    for (size_t r = 1; r < doc.records.size(); r++) {
        const io::CsvRecord &rec = doc.records[r];
        const auto column = [&](int field) {
            return io::csv_position(source, rec.line,
                                    field >= 0 && size_t(field) < rec.columns.size() ? rec.columns[size_t(field)] : 1);
        };
        if (rec.fields.size() != ZCFW_MF_COUNT)
            throw InputError(column(-1) + ": " + std::to_string(rec.fields.size()) +
                             " fields, expected 6 (" ZCFW_MANIFEST_HEADER ")");
        const char *f[ZCFW_MF_COUNT];
        size_t len[ZCFW_MF_COUNT];
        for (size_t k = 0; k < ZCFW_MF_COUNT; k++) {
            f[k] = rec.fields[k].data();
            len[k] = rec.fields[k].size();
        }
        zcfw_manifest_row row;
        zcfw_manifest_error err = {-1, "unknown"};
        if (zcfw_manifest_parse_fields(f, len, ZCFW_MF_COUNT, &row, &err) != ZCFW_OK)
            throw InputError(column(err.field) + ": field '" + zcfw_manifest_field_name(err.field) + "': " + err.what);
        if (!row.has_pos[0] || !row.has_pos[1])
            throw InputError(column(row.has_pos[0] ? ZCFW_MF_FOCUS : ZCFW_MF_ZOOM) + ": field '" +
                             (row.has_pos[0] ? "focus" : "zoom") +
                             "': empty, but calibration over zoom and focus needs both positions");
        Capture c;
        c.file = row.file;
        c.zoom = row.pos[0];
        c.focus = row.pos[1];
        c.frames = int(row.frames);
        c.line = rec.line;
        if (!files.insert(c.file).second)
            throw InputError(column(ZCFW_MF_FILE) + ": field 'file': '" + c.file + "' is listed twice");
        out.push_back(c);
    }
    return out;
}

namespace {

// The capture an observation's image refers to: the same name, or the same base name.
const Capture *find_capture(const std::map<std::string, const Capture *> &by_file,
                            const std::map<std::string, std::vector<const Capture *>> &by_base,
                            const Observation &o, const std::string &obs_source)
{
    auto it = by_file.find(o.image);
    if (it != by_file.end())
        return it->second;
    auto b = by_base.find(base_name(o.image));
    if (b == by_base.end())
        throw InputError(at(obs_source, o.line) + ": column 'image': '" + o.image +
                         "' is not a file of the manifest");
    if (b->second.size() > 1)
        throw InputError(at(obs_source, o.line) + ": column 'image': '" + o.image +
                         "' matches several manifest files by base name; use the manifest's path");
    return b->second.front();
}

SettingResult calibrate_setting(double zoom, double focus, const std::vector<Observation> &obs,
                                const std::string &obs_source, const GridOptions &options)
{
    const std::string where = obs_source + " (zoom " + number(zoom) + ", focus " + number(focus) + ")";
    adjust::Problem problem = adjust::problem_from_observations(obs, obs_source, options.r0);
    adjust::Options opt;
    opt.fixed = options.fixed;
    if (options.principal_point)
        opt.fixed.intrinsics(adjust::X0) = opt.fixed.intrinsics(adjust::Y0) = true;
    adjust::SnoopingResult sr;
    try {
        adjust::validate(problem, opt);
        const adjust::ImageSize size = adjust::image_size_or_extent(problem, options.size);
        adjust::Parameters init = adjust::initial_values(problem, size);
        if (options.principal_point) {
            init.intrinsics(adjust::X0) = (*options.principal_point)(0);
            init.intrinsics(adjust::Y0) = (*options.principal_point)(1);
        }
        sr = adjust::adjust_robustly(problem, init, opt, options.snooping);
    } catch (const InputError &e) {
        throw InputError(where + ": " + e.what());
    }
    if (!sr.result.converged)
        throw InputError(where + ": the adjustment did not converge in " +
                         std::to_string(sr.result.iterations) + " iterations");
    SettingResult r;
    r.zoom = zoom;
    r.focus = focus;
    for (const auto &im : problem.images)
        r.images.push_back(im.name);
    r.value = sr.result.parameters.intrinsics;
    r.sigma = sr.result.statistics.sigma_intrinsics;
    r.sigma0 = sr.result.statistics.sigma0;
    r.rms = sr.result.statistics.rms;
    r.redundancy = sr.result.statistics.redundancy;
    r.removed = sr.removed.size();
    r.converged = sr.result.converged;
    if (options.size.width > 0) {
        try {
            r.opencv = adjust::adjust_opencv(sr.cleaned, sr.result.parameters, opt.fixed, options.size);
        } catch (const InputError &e) {
            throw InputError(where + ": OpenCV's model: " + e.what());
        }
    }
    return r;
}

} // namespace

GridResult calibrate_grid(const std::vector<Observation> &obs, const std::string &obs_source,
                          const std::vector<Capture> &captures, const std::string &manifest_source,
                          const GridOptions &options)
{
    std::map<std::string, const Capture *> by_file;
    std::map<std::string, std::vector<const Capture *>> by_base;
    for (const auto &c : captures) {
        by_file[c.file] = &c;
        by_base[base_name(c.file)].push_back(&c);
    }
    if (captures.empty())
        throw InputError(manifest_source + ": no captures");
    std::map<std::pair<double, double>, std::vector<Observation>> groups;
    std::set<const Capture *> seen;
    for (const auto &o : obs) {
        const Capture *c = find_capture(by_file, by_base, o, obs_source);
        seen.insert(c);
        groups[{c->zoom, c->focus}].push_back(o);
    }
    GridResult out;
    for (const auto &c : captures)
        if (!seen.count(&c))
            out.unobserved.push_back(c.file);
    std::vector<const std::pair<const std::pair<double, double>, std::vector<Observation>> *> todo;
    for (const auto &g : groups)
        todo.push_back(&g);
    const size_t n = todo.size();
    std::vector<std::optional<SettingResult>> results(n);
    std::mutex report;
    size_t done = 0;
    // In parallel (cli::parallel_for): the first failing setting in zoom, focus order is the one
    // reported, whatever the number of jobs, and results are stored by index.
    const int jobs = options.jobs > 0 ? options.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
    cli::parallel_for(n, jobs, [&](size_t i) {
        results[i] = calibrate_setting(todo[i]->first.first, todo[i]->first.second, todo[i]->second, obs_source,
                                       options);
        std::lock_guard<std::mutex> lock(report);
        done++;
        if (options.progress)
            options.progress(done, n);
    });
    for (auto &r : results)
        out.settings.push_back(std::move(*r));
    return out;
}

std::string format_grid_csv(const GridResult &grid, const GridOptions &options)
{
    // The table's channels in the order users read them; an intrinsic fixed at zero at
    // every setting (p3 by default) carries nothing and is left out.
    static const int order[] = {adjust::FX, adjust::FY, adjust::X0, adjust::Y0, adjust::A1,
                                adjust::A2, adjust::A3, adjust::P1, adjust::P2, adjust::P3};
    std::vector<int> channels, with_sigma;
    for (int k : order) {
        bool all_zero = true;
        for (const auto &s : grid.settings)
            all_zero = all_zero && s.value(k) == 0;
        bool fixed = options.fixed.intrinsics(k) ||
                     (options.principal_point && (k == adjust::X0 || k == adjust::Y0));
        if (fixed && all_zero)
            continue;
        channels.push_back(k);
        if (!fixed)
            with_sigma.push_back(k);
    }
    // The image size travels with the grid (as OBS.csv's does), for `table build`.
    std::string s = options.size.width > 0 ? "# image_size: " + std::to_string(options.size.width) + "x" +
                                                 std::to_string(options.size.height) + "\n"
                                           : std::string();
    s += "zoom,focus";
    for (int k : channels)
        s += std::string(",") + adjust::intrinsic_name(k);
    for (int k : with_sigma)
        s += std::string(",sigma_") + adjust::intrinsic_name(k);
    bool cv = !grid.settings.empty(), rational = false;
    for (const auto &r : grid.settings) {
        cv = cv && r.opencv.has_value();
        rational = rational || (r.opencv && r.opencv->rational());
    }
    if (cv)
        for (const std::string &n : opencv_channel_names(rational))
            s += "," + n;
    s += "\n";
    for (const auto &r : grid.settings) {
        s += number(r.zoom) + "," + number(r.focus);
        for (int k : channels)
            s += "," + number(r.value(k));
        for (int k : with_sigma)
            s += "," + number(r.sigma(k));
        if (cv) {
            const adjust::OpenCvModel &m = *r.opencv;
            const Eigen::Matrix3d &K = m.camera_matrix;
            s += "," + number(K(0, 0)) + "," + number(K(1, 1)) + "," + number(K(0, 2)) + "," + number(K(1, 2));
            for (int k = 0; k < (rational ? 8 : 5); k++)
                s += "," + number(k < m.distortion.size() ? m.distortion(k) : 0.0);
            s += "," + number(m.rms);
        }
        s += "\n";
    }
    return s;
}

std::vector<std::string> opencv_channel_names(bool rational)
{
    std::vector<std::string> n = {"cv_fx", "cv_fy", "cv_cx", "cv_cy", "cv_k1", "cv_k2", "cv_p1", "cv_p2", "cv_k3"};
    if (rational)
        n.insert(n.end(), {"cv_k4", "cv_k5", "cv_k6"});
    n.push_back("cv_rms");
    return n;
}

} // namespace zc::zoom
