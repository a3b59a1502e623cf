#include "io/result_yaml.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "io/output_file.h"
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

void write_result_yaml(const std::string &path, const CalibrationReport &rep)
{
    io::write_file_atomic(path, format_result_yaml(rep), true);
}

std::string format_result_yaml(const CalibrationReport &rep)
{
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const Result &r = rep.result;
    const Statistics &st = r.statistics;
    fs << "zoomcal_version" << ZOOMCAL_VERSION_STRING;
    fs << "source" << rep.source;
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
        fs << w;
    fs << "]";
    fs << "images" << "[";
    for (size_t j = 0; j < rep.problem.images.size(); j++) {
        const Pose &p = r.parameters.poses[j];
        const Pose &s = st.sigma_poses[j];
        fs << "{" << "name" << rep.problem.images[j].name;
        fs << "Tx" << p(TX) << "Ty" << p(TY) << "Tz" << p(TZ);
        fs << "alpha" << to_deg(p(ALPHA)) << "beta" << to_deg(p(BETA)) << "gamma" << to_deg(p(GAMMA));
        fs << "sigma_Tx" << s(TX) << "sigma_Ty" << s(TY) << "sigma_Tz" << s(TZ);
        fs << "sigma_alpha" << to_deg(s(ALPHA)) << "sigma_beta" << to_deg(s(BETA)) << "sigma_gamma"
           << to_deg(s(GAMMA));
        fs << "rms" << st.rms_image[j] << "points" << int(rep.problem.images[j].points.size()) << "}";
    }
    fs << "]" << "residuals" << "[";
    for (size_t j = 0; j < rep.problem.images.size(); j++)
        for (size_t k = 0; k < rep.problem.images[j].points.size(); k++) {
            const auto &pt = rep.problem.images[j].points[k];
            const auto &ps = st.points[j][k];
            fs << "{:" << "image" << int(j) << "point" << pt.point << "line" << pt.line << "vx" << float(ps.residual(0))
               << "vy" << float(ps.residual(1)) << "redundancy_x" << float(ps.redundancy(0)) << "redundancy_y"
               << float(ps.redundancy(1)) << "w_x" << float(ps.w_test(0)) << "w_y" << float(ps.w_test(1)) << "}";
        }
    fs << "]" << "removed_blunders" << "[";
    for (const auto &b : rep.removed) {
        int index = -1;
        for (size_t j = 0; j < rep.problem.images.size() && index < 0; j++)
            if (rep.problem.images[j].name == b.image)
                index = int(j);
        fs << "{:" << "image" << index << "point" << b.point << "line" << b.line << "w" << b.w << "vx"
           << b.residual(0) << "vy" << b.residual(1) << "round" << b.round << "}";
    }
    fs << "]";
    if (st.correlation.size() > 0) {
        fs << "parameters" << "[";
        for (const auto &f : st.free)
            fs << parameter_name(rep.problem, f);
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
    return fs.releaseAndGetString();
}

} // namespace zc
