#include "io/result_yaml.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "cli/parallel.h"
#include "zoomcal/zoomcal.h"

namespace zc {

using namespace adjust;

static cv::Mat to_mat(const Eigen::MatrixXd &m)
{
    cv::Mat out;
    cv::eigen2cv(m, out);
    return out;
}

cv::FileStorage open_yaml_for_writing(const std::string &path)
{
    cv::FileStorage fs;
    try {
        if (!fs.open(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML))
            throw InputError(path + ": cannot open for writing");
    } catch (const cv::Exception &e) {
        throw InputError(path + ": cannot open for writing (" + e.msg + ")");
    }
    return fs;
}

std::string beside_path(const std::string &path, const std::string &tag)
{
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    std::string stem = path;
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash + 1)) {
        const std::string ext = path.substr(dot);
        if (ext == ".yaml" || ext == ".yml")
            stem = path.substr(0, dot);
    }
    return stem + "." + tag + ".yaml";
}

namespace {

// The residuals section is the bulk of RESULT.yaml (one flow map of ten fields per observed
// point: 11,520 at 80 views of a 12 x 12 board) and cv::FileStorage takes ~10 us a map, longer
// than the adjustment. So it is written here, in the same text cv::FileStorage (OpenCV 4.6)
// writes, so a reader sees the same file: a block sequence at indent 3 ("   - "), each item a
// flow map "{ key:value, ... }" whose elements are separated by ", " or, when the line would
// pass column 71, by ",\n" and the flow indent (7); reals as "%.16e", or "%d." when integral;
// strings bare when they are identifiers, else double-quoted with \-escapes.
constexpr int kWrapMargin = 71;
constexpr int kFlowIndent = 7;

void real_text(double value, std::string &out)
{
    char buf[64];
    if (!std::isfinite(value)) {
        out += std::isnan(value) ? ".Nan" : value < 0 ? "-.Inf" : ".Inf";
        return;
    }
    // Integral values in the range of an int ("%d."), as cv::FileStorage writes them.
    if (value >= -2147483648.0 && value <= 2147483647.0 && value == double(long(value))) {
        const auto r = std::to_chars(buf, buf + sizeof buf, long(value));
        out.append(buf, r.ptr);
        out += '.';
        return;
    }
    const auto r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific, 16);
    out.append(buf, r.ptr);
}

bool plain_char(char c)
{
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

void string_text(const std::string &s, std::string &out)
{
    const size_t n = s.size();
    if (n > 0 && s[0] == s[n - 1] && (s[0] == '"' || s[0] == '\'')) {
        out += s; // already quoted: as cv::FileStorage leaves it
        return;
    }
    bool quote = n == 0 || s[0] == ' ';
    std::string body;
    for (char c : s) {
        if (!quote && !plain_char(c) && !std::strchr("_ -()/+;", c))
            quote = true;
        const bool printable = (unsigned char)c >= ' ';
        if (!plain_char(c) && (!printable || c == '\\' || c == '\'' || c == '"')) {
            body += '\\';
            if (printable)
                body += c;
            else if (c == '\n')
                body += 'n';
            else if (c == '\r')
                body += 'r';
            else if (c == '\t')
                body += 't';
            else {
                char hex[8];
                std::snprintf(hex, sizeof hex, "x%02x", unsigned((unsigned char)c));
                body += hex;
            }
        } else {
            body += c;
        }
    }
    if (!quote && n > 0 && ((s[0] >= '0' && s[0] <= '9') || s[0] == '+' || s[0] == '-' || s[0] == '.'))
        quote = true;
    if (quote)
        out += '"';
    out += body;
    if (quote)
        out += '"';
}

// One flow map of the sequence, as cv::FileStorage lays it out, built in `text` (cleared).
struct FlowMap {
    std::string &text;
    size_t line_start = 0;
    bool empty = true;
    explicit FlowMap(std::string &t) : text(t)
    {
        text.assign("   - {");
    }
    void element(const char *key, size_t key_len, const char *value, size_t value_len)
    {
        if (!empty)
            text += ',';
        const size_t offset = text.size() - line_start + key_len + value_len;
        if (offset > size_t(kWrapMargin) && offset - kFlowIndent > 10) {
            text += '\n';
            line_start = text.size();
            text.append(kFlowIndent, ' ');
        } else {
            text += ' ';
        }
        text.append(key, key_len);
        text += ':';
        text.append(value, value_len);
        empty = false;
    }
    void end()
    {
        if (text.size() - line_start > size_t(kFlowIndent) && !empty)
            text += ' ';
        text += "}\n";
    }
};

} // namespace

// "residuals:" and its sequence, one map per observed point of the cleaned problem, in parts:
// the key, then each image's entries (an empty list when there are none).
std::vector<std::string> result_yaml_residual_parts(const CalibrationReport &rep)
{
    const Statistics &st = rep.result.statistics;
    size_t points = 0;
    for (const auto &im : rep.problem.images)
        points += im.points.size();
    // Each image's entries on every core (tens of thousands of numbers to format), kept in
    // image order: the same bytes as one thread's.
    const size_t m = rep.problem.images.size();
    std::vector<std::string> chunk(m + 2);
    chunk[0] = "residuals:\n";
    cli::parallel_for(m, cli::jobs_for_points(points), [&](size_t j) {
        std::string &text = chunk[j + 1];
        text.reserve(270 * rep.problem.images[j].points.size());
        std::string map_text, id, value;
        map_text.reserve(512);
        for (size_t k = 0; k < rep.problem.images[j].points.size(); k++) {
            const auto &pt = rep.problem.images[j].points[k];
            const auto &ps = st.points[j][k];
            FlowMap map(map_text);
            char buf[64];
            auto integer = [&](const char *key, size_t key_len, long x) {
                const auto r = std::to_chars(buf, buf + sizeof buf, x);
                map.element(key, key_len, buf, size_t(r.ptr - buf));
            };
            // The residuals, redundancy numbers and w are written in single precision (as
            // cv::FileStorage writes a float: its value as a double).
            auto single = [&](const char *key, size_t key_len, double x) {
                value.clear();
                real_text(double(float(x)), value);
                map.element(key, key_len, value.data(), value.size());
            };
            integer("image", 5, long(j));
            id.clear();
            string_text(pt.point, id);
            map.element("point", 5, id.data(), id.size());
            integer("line", 4, pt.line);
            single("vx", 2, ps.residual(0));
            single("vy", 2, ps.residual(1));
            single("redundancy_x", 12, ps.redundancy(0));
            single("redundancy_y", 12, ps.redundancy(1));
            single("w_x", 3, ps.w_test(0));
            single("w_y", 3, ps.w_test(1));
            map.end();
            text += map_text;
        }
    });
    if (points == 0)
        chunk[m + 1] = "   []\n";
    return chunk;
}

namespace {

void residuals_text(const CalibrationReport &rep, std::string &out)
{
    std::vector<std::string> parts = result_yaml_residual_parts(rep);
    size_t bytes = 0;
    for (const auto &c : parts)
        bytes += c.size();
    out.reserve(out.size() + bytes);
    for (auto &c : parts) {
        out += c;
        std::string().swap(c);
    }
}

} // namespace

std::string file_storage_string(const std::string &s)
{
    std::string out;
    string_text(s, out);
    return out;
}

std::string result_yaml_residuals(const CalibrationReport &rep)
{
    std::string text;
    residuals_text(rep, text);
    return text;
}

std::string format_result_yaml(const CalibrationReport &rep)
{
    std::string text = result_yaml_head(rep);
    residuals_text(rep, text);
    text += result_yaml_tail(rep);
    return text;
}

std::string result_yaml_head(const CalibrationReport &rep)
{
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const Result &r = rep.result;
    const Statistics &st = r.statistics;
    fs << "zoomcal_version" << ZOOMCAL_VERSION_STRING;
    fs << "source" << file_storage_string(rep.source);
    fs << "converged" << int(r.converged) << "iterations" << r.iterations;
    fs << "image_width" << rep.size.width << "image_height" << rep.size.height << "image_size_known"
       << int(rep.size_known) << "r0" << rep.problem.r0;
    fs << "intrinsics" << "{";
    for (int k = 0; k < kIntrinsics; k++)
        fs << intrinsic_name(k) << r.parameters.intrinsics(k);
    fs << "}" << "intrinsics_sigma" << "{";
    for (int k = 0; k < kIntrinsics; k++)
        fs << intrinsic_name(k) << st.sigma_intrinsics(k);
    fs << "}" << "fixed" << "[";
    for (int k = 0; k < kIntrinsics; k++)
        if (rep.fixed.intrinsics(k))
            fs << intrinsic_name(k);
    fs << "]";
    std::vector<int> free;
    for (int k = 0; k < kIntrinsics; k++)
        if (!rep.fixed.intrinsics(k))
            free.push_back(k);
    fs << "intrinsics_free" << "[";
    for (int k : free)
        fs << intrinsic_name(k);
    fs << "]";
    Eigen::MatrixXd corr(free.size(), free.size());
    for (size_t a = 0; a < free.size(); a++)
        for (size_t b = 0; b < free.size(); b++) {
            const auto &C = st.cofactor_intrinsics;
            const double d = std::sqrt(C(free[a], free[a]) * C(free[b], free[b]));
            corr(a, b) = d > 0 ? C(free[a], free[b]) / d : 0;
        }
    fs << "intrinsics_correlation" << to_mat(corr);
    int points = 0;
    for (const auto &im : rep.problem.images)
        points += int(im.points.size());
    fs << "sigma0" << st.sigma0 << "sigmas_given" << int(rep.sigmas_given) << "rms" << st.rms << "points" << points
       << "equations" << st.equations << "unknowns" << st.unknowns << "redundancy" << st.redundancy
       << "relative_redundancy" << st.relative_redundancy;
    fs << "snooping" << "{" << "enabled" << int(rep.snooping_enabled);
    if (rep.snooping_enabled) {
        fs << "family_wise" << int(rep.family_wise);
        if (rep.family_wise)
            fs << "alpha" << rep.alpha;
        fs << "tests" << rep.tests << "critical" << rep.critical << "rounds" << rep.rounds << "removed"
           << int(rep.removed.size());
        fs << "moved_in_sigmas" << "{";
        for (int k : free)
            fs << intrinsic_name(k) << rep.moved_in_sigmas(k);
        fs << "}";
    }
    fs << "}";
    fs << "warnings" << "[";
    for (const auto &w : rep.warnings)
        fs << file_storage_string(w);
    fs << "]";
    fs << "images" << "[";
    for (size_t j = 0; j < rep.problem.images.size(); j++) {
        const Pose &p = r.parameters.poses[j];
        const Pose &s = st.sigma_poses[j];
        fs << "{" << "name" << file_storage_string(rep.problem.images[j].name);
        fs << "Tx" << p(TX) << "Ty" << p(TY) << "Tz" << p(TZ);
        fs << "alpha" << to_deg(p(ALPHA)) << "beta" << to_deg(p(BETA)) << "gamma" << to_deg(p(GAMMA));
        fs << "sigma_Tx" << s(TX) << "sigma_Ty" << s(TY) << "sigma_Tz" << s(TZ);
        fs << "sigma_alpha" << to_deg(s(ALPHA)) << "sigma_beta" << to_deg(s(BETA)) << "sigma_gamma"
           << to_deg(s(GAMMA));
        fs << "rms" << st.rms_image[j] << "points" << int(rep.problem.images[j].points.size()) << "}";
    }
    fs << "]";
    return fs.releaseAndGetString();
}

// After the residuals (see residuals_text), the rest in a second document whose header is
// dropped: at the top level a document's text does not depend on what came before.
std::string result_yaml_tail(const CalibrationReport &rep)
{
    const Statistics &st = rep.result.statistics;
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "removed_blunders" << "[";
    for (const auto &b : rep.removed) {
        int index = -1;
        for (size_t j = 0; j < rep.problem.images.size() && index < 0; j++)
            if (rep.problem.images[j].name == b.image)
                index = int(j);
        fs << "{:" << "image" << index << "point" << file_storage_string(b.point) << "line" << b.line << "w" << b.w
           << "vx" << b.residual(0) << "vy" << b.residual(1) << "round" << b.round << "}";
    }
    fs << "]";
    if (st.correlation.size() > 0) {
        fs << "parameters" << "[";
        for (const auto &f : st.free)
            fs << file_storage_string(parameter_name(rep.problem, f));
        fs << "]" << "correlation" << to_mat(st.correlation);
    }
    const OpenCvModel &cvm = rep.opencv;
    if (cvm.adjusted) {
        fs << "opencv" << "{";
        fs << "camera_matrix" << to_mat(cvm.camera_matrix);
        fs << "distortion_model" << (cvm.rational() ? "rational_polynomial" : "plumb_bob");
        fs << "distortion_coefficients" << to_mat(cvm.distortion.transpose());
        fs << "image_width" << rep.size.width << "image_height" << rep.size.height;
        fs << "avg_reprojection_error" << cvm.rms;
        Eigen::MatrixXd pv(cvm.rms_view.size(), 1), ext(cvm.rvecs.size(), 6);
        for (size_t j = 0; j < cvm.rvecs.size(); j++) {
            pv(j, 0) = cvm.rms_view[j];
            ext.row(j) << cvm.rvecs[j].transpose(), cvm.tvecs[j].transpose();
        }
        fs << "per_view_reprojection_errors" << to_mat(pv);
        fs << "extrinsic_parameters" << to_mat(ext);
        fs << "flags" << cvm.flags << "points" << cvm.points;
        fs << "start_rms" << cvm.start_rms;
        fs << "vs_zoomcal_rms" << cvm.vs_zoomcal_rms << "vs_zoomcal_max" << cvm.vs_zoomcal_max;
        fs << "over_image_rms" << cvm.image_rms << "over_image_max" << cvm.image_max;
        fs << "over_image_unaligned_rms" << cvm.raw_image_rms << "over_image_unaligned_max" << cvm.raw_image_max;
        fs << "follows" << int(cvm.follows) << "note" << cvm.note;
        fs << "}";
    }
    const std::string rest = fs.releaseAndGetString();
    const std::string header = "%YAML:1.0\n---\n";
    if (rest.compare(0, header.size(), header) != 0)
        throw std::logic_error("result_yaml_tail: cv::FileStorage wrote no YAML header");
    return rest.substr(header.size());
}

} // namespace zc
