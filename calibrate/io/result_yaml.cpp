#include "io/result_yaml.h"

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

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

void write_result_yaml(const std::string &path, const CalibrationReport &rep)
{
    cv::FileStorage fs = open_yaml_for_writing(path);
    const Result &r = rep.result;
    const Statistics &st = r.statistics;
    fs << "zoomcal_version" << ZOOMCAL_VERSION_STRING;
    fs << "source" << rep.source;
    fs << "converged" << int(r.converged) << "iterations" << r.iterations;
    fs << "image_width" << rep.size.width << "image_height" << rep.size.height << "r0" << rep.problem.r0;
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
    fs << "sigma0" << st.sigma0 << "rms" << st.rms << "equations" << st.equations << "unknowns" << st.unknowns
       << "redundancy" << st.redundancy << "relative_redundancy" << st.relative_redundancy;
    fs << "parameters" << "[";
    for (const auto &f : st.free)
        fs << parameter_name(rep.problem, f);
    fs << "]" << "correlation" << to_mat(st.correlation);
    fs << "images" << "[";
    for (size_t j = 0; j < rep.problem.images.size(); j++) {
        const Pose &p = r.parameters.poses[j];
        const Pose &s = st.sigma_poses[j];
        fs << "{" << "name" << rep.problem.images[j].name;
        fs << "Tx" << p(TX) << "Ty" << p(TY) << "Tz" << p(TZ);
        fs << "alpha" << to_deg(p(ALPHA)) << "beta" << to_deg(p(BETA)) << "gamma"
           << to_deg(p(GAMMA));
        fs << "sigma_Tx" << s(TX) << "sigma_Ty" << s(TY) << "sigma_Tz" << s(TZ);
        fs << "sigma_alpha" << to_deg(s(ALPHA)) << "sigma_beta" << to_deg(s(BETA))
           << "sigma_gamma" << to_deg(s(GAMMA));
        fs << "rms" << st.rms_image[j] << "points" << int(rep.problem.images[j].points.size()) << "}";
    }
    fs << "]" << "residuals" << "[";
    for (size_t j = 0; j < rep.problem.images.size(); j++)
        for (size_t k = 0; k < rep.problem.images[j].points.size(); k++) {
            const auto &pt = rep.problem.images[j].points[k];
            const auto &ps = st.points[j][k];
            fs << "{:" << "image" << rep.problem.images[j].name << "point" << pt.point << "line" << pt.line
               << "vx" << ps.residual(0) << "vy" << ps.residual(1) << "redundancy_x" << ps.redundancy(0)
               << "redundancy_y" << ps.redundancy(1) << "w_x" << ps.w_test(0) << "w_y" << ps.w_test(1) << "}";
        }
    fs << "]" << "removed_blunders" << "[";
    for (const auto &b : rep.removed)
        fs << "{:" << "image" << b.image << "point" << b.point << "line" << b.line << "w" << b.w << "vx"
           << b.residual(0) << "vy" << b.residual(1) << "}";
    fs << "]";
    const OpenCvModel &cvm = rep.opencv;
    fs << "opencv" << "{";
    fs << "camera_matrix" << to_mat(cvm.camera_matrix);
    fs << "distortion_coefficients" << to_mat(cvm.distortion.transpose());
    fs << "image_width" << rep.size.width << "image_height" << rep.size.height;
    Eigen::MatrixXd rv(cvm.rvecs.size(), 3), tv(cvm.tvecs.size(), 3);
    for (size_t j = 0; j < cvm.rvecs.size(); j++) {
        rv.row(j) = cvm.rvecs[j].transpose();
        tv.row(j) = cvm.tvecs[j].transpose();
    }
    fs << "rvecs" << to_mat(rv) << "tvecs" << to_mat(tv);
    fs << "distortion_fit_rms_px" << cvm.fit_rms << "distortion_fit_max_px" << cvm.fit_max;
    fs << "}";
    fs.release();
}

} // namespace zc
