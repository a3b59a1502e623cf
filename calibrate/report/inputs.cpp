#include "report/inputs.h"
#include "io/yaml_read.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "cli/command.h"
#include "zoomcal/zoomcal.h"

namespace zc::report {

namespace {

cv::FileStorage open_yaml(const std::string &path)
{
    return io::open_yaml_file(path); // io/yaml_read.h: checked, bounded, from memory
}

struct Reader {
    std::string path;

    bool number(const cv::FileNode &n, const std::string &key, double *out, bool required = false) const
    {
        if (n.empty() || n.isNone()) {
            if (required)
                throw InputError(path + ": key '" + key + "' is missing");
            return false;
        }
        if (!n.isReal() && !n.isInt())
            throw InputError(path + ": key '" + key + "' must be a number");
        const double v = double(n);
        if (!std::isfinite(v))
            throw InputError(path + ": key '" + key + "' is not finite");
        *out = v;
        return true;
    }
    bool integer(const cv::FileNode &n, const std::string &key, int *out) const
    {
        double v = 0;
        if (!number(n, key, &v))
            return false;
        if (v != std::floor(v) || std::fabs(v) > 1e9)
            throw InputError(path + ": key '" + key + "' must be an integer");
        *out = int(v);
        return true;
    }
    std::string text(const cv::FileNode &n, const std::string &key) const
    {
        if (n.empty() || n.isNone())
            return "";
        if (n.isString())
            return std::string(n);
        if (n.isInt())
            return std::to_string(int(n));
        if (n.isReal()) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.10g", double(n));
            return buf;
        }
        throw InputError(path + ": key '" + key + "' must be text");
    }
    cv::FileNode seq(const cv::FileNode &n, const std::string &key) const
    {
        if (!n.empty() && !n.isNone() && !n.isSeq())
            throw InputError(path + ": key '" + key + "' must be a list");
        return n;
    }
    cv::FileNode map(const cv::FileNode &n, const std::string &key) const
    {
        if (!n.empty() && !n.isNone() && !n.isMap())
            throw InputError(path + ": key '" + key + "' must be a mapping");
        return n;
    }
};

const char *const kIntrinsicNames[] = {"x0", "y0", "a1", "a2", "a3", "p1", "p2", "p3", "fx", "fy"};

} // namespace

double Result::value(const std::string &name) const
{
    auto it = intrinsics.find(name);
    return it == intrinsics.end() ? 0.0 : it->second;
}

double Result::sigma_of(const std::string &name) const
{
    auto it = sigma.find(name);
    return it == sigma.end() ? NAN : it->second;
}

bool Result::is_fixed(const std::string &name) const
{
    return std::find(fixed.begin(), fixed.end(), name) != fixed.end();
}

Result read_result(const std::string &path)
{
    cv::FileStorage fs;
    Result r;
    r.path = path;
    Reader rd{path};
    try {
        fs = open_yaml(path);
        cv::FileNode root = fs.root();
        if (!root.isMap())
            throw InputError(path + ": not a RESULT.yaml (the top level is not a mapping)");
        r.version = rd.text(fs["zoomcal_version"], "zoomcal_version");
        r.source = rd.text(fs["source"], "source");
        int conv = 0;
        if (rd.integer(fs["converged"], "converged", &conv)) {
            r.has_converged = true;
            r.converged = conv != 0;
        }
        rd.integer(fs["iterations"], "iterations", &r.iterations);
        cv::FileNode ocv = rd.map(fs["opencv"], "opencv");
        if (!rd.integer(fs["image_width"], "image_width", &r.width) && !ocv.empty())
            rd.integer(ocv["image_width"], "opencv.image_width", &r.width);
        if (!rd.integer(fs["image_height"], "image_height", &r.height) && !ocv.empty())
            rd.integer(ocv["image_height"], "opencv.image_height", &r.height);
        if (r.width <= 0 || r.height <= 0 || r.width > 100000 || r.height > 100000)
            throw InputError(path + ": keys 'image_width' and 'image_height' are missing or not a positive size");
        rd.number(fs["r0"], "r0", &r.r0);
        if (!(r.r0 > 0))
            throw InputError(path + ": key 'r0' must be > 0");
        cv::FileNode in = rd.map(fs["intrinsics"], "intrinsics");
        if (in.empty())
            throw InputError(path + ": key 'intrinsics' is missing");
        cv::FileNode sg = rd.map(fs["intrinsics_sigma"], "intrinsics_sigma");
        for (const char *name : kIntrinsicNames) {
            const std::string n = name;
            const bool required = n == "fx" || n == "fy" || n == "x0" || n == "y0";
            double v = 0;
            rd.number(in[name], "intrinsics." + n, &v, required);
            r.intrinsics[n] = v;
            if (!sg.empty() && rd.number(sg[name], "intrinsics_sigma." + n, &v)) {
                if (v < 0)
                    throw InputError(path + ": key 'intrinsics_sigma." + n + "' is negative");
                r.sigma[n] = v;
            }
        }
        if (!(r.intrinsics["fx"] > 0) || !(r.intrinsics["fy"] > 0))
            throw InputError(path + ": keys 'intrinsics.fx' and 'intrinsics.fy' must be > 0");
        for (const auto &n : rd.seq(fs["fixed"], "fixed"))
            r.fixed.push_back(rd.text(n, "fixed"));
        rd.number(fs["sigma0"], "sigma0", &r.sigma0);
        rd.number(fs["rms"], "rms", &r.rms);
        rd.number(fs["relative_redundancy"], "relative_redundancy", &r.relative_redundancy);
        rd.integer(fs["equations"], "equations", &r.equations);
        rd.integer(fs["unknowns"], "unknowns", &r.unknowns);
        rd.integer(fs["redundancy"], "redundancy", &r.redundancy);
        // The correlation of every free parameter (calibrate --full-covariance), else that of the
        // free intrinsics, which RESULT.yaml always has.
        const bool full = !fs["correlation"].empty() && !fs["correlation"].isNone();
        const char *names_key = full ? "parameters" : "intrinsics_free";
        const char *corr_key = full ? "correlation" : "intrinsics_correlation";
        for (const auto &n : rd.seq(fs[names_key], names_key))
            r.parameters.push_back(rd.text(n, names_key));
        cv::FileNode cn = fs[corr_key];
        if (!cn.empty() && !cn.isNone()) {
            cv::Mat m = io::read_opencv_matrix(cn, path + ": key '" + corr_key + "'");
            if (m.empty() || m.rows != m.cols || int(r.parameters.size()) != m.rows)
                throw InputError(path + ": key '" + corr_key + "' must be a square matrix over '" + names_key + "' (" +
                                 std::to_string(r.parameters.size()) + " names)");
            m.convertTo(m, CV_64F);
            r.correlation.resize(m.rows, m.cols);
            for (int a = 0; a < m.rows; a++)
                for (int b = 0; b < m.cols; b++) {
                    const double v = m.at<double>(a, b);
                    if (!std::isfinite(v) || std::fabs(v) > 1 + 1e-6)
                        throw InputError(path + ": key 'correlation' holds " + std::to_string(v) +
                                         " (not a correlation in [-1, 1])");
                    r.correlation(a, b) = v;
                }
        }
        int k = 0;
        for (const auto &n : rd.seq(fs["images"], "images")) {
            const std::string key = "images[" + std::to_string(k++) + "]";
            ResultImage im;
            im.name = rd.text(n["name"], key + ".name");
            static const char *tk[] = {"Tx", "Ty", "Tz"}, *ak[] = {"alpha", "beta", "gamma"};
            int have = 0;
            for (int c = 0; c < 3; c++) {
                have += rd.number(n[tk[c]], key + "." + tk[c], &im.T[c]);
                have += rd.number(n[ak[c]], key + "." + ak[c], &im.angles[c]);
            }
            im.has_pose = have == 6;
            rd.number(n["rms"], key + ".rms", &im.rms);
            rd.integer(n["points"], key + ".points", &im.points);
            r.images.push_back(im);
        }
        // Residuals and blunders name their image by its index into `images` (or, in files
        // written before, by its name).
        auto image_of = [&](const cv::FileNode &n, const std::string &key) {
            if (n.isInt()) {
                const int j = int(n);
                if (j < 0 || j >= int(r.images.size()))
                    throw InputError(path + ": key '" + key + "' is image " + std::to_string(j) + ", but 'images' has " +
                                     std::to_string(r.images.size()));
                return r.images[size_t(j)].name;
            }
            return rd.text(n, key);
        };
        cv::FileNode res = rd.seq(fs["residuals"], "residuals");
        r.has_residuals = !res.empty() && !res.isNone();
        k = 0;
        for (const auto &n : res) {
            const std::string key = "residuals[" + std::to_string(k++) + "]";
            ResultResidual v;
            v.image = image_of(n["image"], key + ".image");
            v.point = rd.text(n["point"], key + ".point");
            rd.number(n["vx"], key + ".vx", &v.vx, true);
            rd.number(n["vy"], key + ".vy", &v.vy, true);
            rd.number(n["redundancy_x"], key + ".redundancy_x", &v.rx);
            rd.number(n["redundancy_y"], key + ".redundancy_y", &v.ry);
            rd.number(n["w_x"], key + ".w_x", &v.wx);
            rd.number(n["w_y"], key + ".w_y", &v.wy);
            r.residuals.push_back(v);
        }
        cv::FileNode bl = rd.seq(fs["removed_blunders"], "removed_blunders");
        r.has_blunders = !bl.empty() && !bl.isNone();
        k = 0;
        for (const auto &n : bl) {
            const std::string key = "removed_blunders[" + std::to_string(k++) + "]";
            ResultBlunder b;
            b.image = image_of(n["image"], key + ".image");
            b.point = rd.text(n["point"], key + ".point");
            rd.number(n["w"], key + ".w", &b.w);
            rd.number(n["vx"], key + ".vx", &b.vx);
            rd.number(n["vy"], key + ".vy", &b.vy);
            r.blunders.push_back(b);
        }
    } catch (const cv::Exception &e) {
        throw InputError(path + ": not a readable RESULT.yaml (" + e.msg + ")");
    }
    return r;
}

PrincipalPointResult read_principal_point(const std::string &path)
{
    PrincipalPointResult p;
    p.path = path;
    Reader rd{path};
    try {
        cv::FileStorage fs = open_yaml(path);
        if (!fs.root().isMap())
            throw InputError(path + ": not a principal-point YAML (the top level is not a mapping)");
        rd.number(fs["x0"], "x0", &p.x0, true);
        rd.number(fs["y0"], "y0", &p.y0, true);
        rd.number(fs["sigma_x0"], "sigma_x0", &p.sigma_x0);
        rd.number(fs["sigma_y0"], "sigma_y0", &p.sigma_y0);
        rd.number(fs["sigma0"], "sigma0", &p.sigma0);
        p.source = rd.text(fs["source"], "source");
        cv::FileNode c = fs["covariance"];
        if (!c.empty() && !c.isNone()) {
            cv::Mat m = io::read_opencv_matrix(c, path + ": key 'covariance'");
            if (m.rows != 2 || m.cols != 2)
                throw InputError(path + ": key 'covariance' must be a 2 x 2 matrix");
            m.convertTo(m, CV_64F);
            for (int a = 0; a < 2; a++)
                for (int b = 0; b < 2; b++)
                    p.covariance(a, b) = m.at<double>(a, b);
            const Eigen::Matrix2d &C = p.covariance;
            if (!C.allFinite() || C(0, 0) < 0 || C(1, 1) < 0 || std::fabs(C(0, 1) - C(1, 0)) > 1e-9 * C.norm() ||
                C.determinant() < -1e-12 * C.squaredNorm())
                throw InputError(path + ": key 'covariance' is not a covariance (symmetric, positive)");
        }
    } catch (const cv::Exception &e) {
        throw InputError(path + ": not a readable principal-point YAML (" + e.msg + ")");
    }
    return p;
}

table::Grid read_grid(const std::string &path)
{
    return table::to_grid(table::parse_grid_csv(read_text_file(path), path));
}

TableInput read_table(const std::string &path)
{
    TableInput t;
    t.path = path;
    const std::string bytes = read_text_file(path);
    t.bytes.assign(bytes.begin(), bytes.end());
    zc_table tab;
    int st = zc_table_open(&tab, t.bytes.data(), t.bytes.size());
    if (st != ZC_OK)
        throw InputError(path + ": not a valid zoomcal table (" + zc_status_str(st) + ")");
    const double *z = nullptr, *f = nullptr;
    size_t nz = 0, nf = 0;
    zc_table_axes(&tab, &z, &nz, &f, &nf);
    t.zoom.assign(z, z + nz);
    t.focus.assign(f, f + nf);
    t.width = double(tab.image_width);
    t.height = double(tab.image_height);
    t.r0 = double(tab.r0);
    for (int c = 0;; c++) {
        const char *name = nullptr;
        if (zc_table_channel_info(&tab, c, &name, nullptr, nullptr) != ZC_OK)
            break;
        t.channels.push_back(name ? name : "");
    }
    return t;
}

double table_value(const TableInput &t, int channel, double zoom, double focus)
{
    zc_table tab;
    if (zc_table_open(&tab, t.bytes.data(), t.bytes.size()) != ZC_OK)
        return NAN;
    zc_real v = 0;
    const int st = zc_table_eval(&tab, channel, zc_real(zoom), zc_real(focus), &v);
    return st < 0 ? NAN : double(v);
}

} // namespace zc::report
