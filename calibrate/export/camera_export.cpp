#include "export/camera_export.h"
#include "io/result_yaml.h"
#include "io/yaml_read.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "cli/command.h"

namespace zc::exporting {
namespace {

std::string num(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

cv::Mat read_mat(const cv::FileNode &node, const std::string &where)
{
    if (node.empty() || node.isNone())
        throw InputError(where + ": missing or empty");
    cv::Mat d = io::read_opencv_matrix(node, where); // io/yaml_read.h: checked before OpenCV reads it
    if (d.empty())
        throw InputError(where + ": missing or empty");
    return d;
}

} // namespace

void validate(const CameraExport &c)
{
    const std::string &s = c.source;
    if (c.width < 1 || c.height < 1 || c.width > 1000000 || c.height > 1000000)
        throw InputError(s + ": image size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                         " is not a real image's");
    if (!c.K.allFinite() || !(c.K(0, 0) > 0) || !(c.K(1, 1) > 0) || c.K(1, 0) != 0 || c.K(2, 0) != 0 ||
        c.K(2, 1) != 0 || c.K(2, 2) != 1)
        throw InputError(s + ": camera_matrix is not [fx s cx; 0 fy cy; 0 0 1] with finite fx, fy > 0");
    if (c.D.size() != 5 && c.D.size() != 8)
        throw InputError(s + ": distortion_coefficients has " + std::to_string(c.D.size()) +
                         " values, expected 5 (plumb_bob) or 8 (rational_polynomial)");
    if (!c.D.allFinite())
        throw InputError(s + ": distortion_coefficients are not finite");
    if (!c.extrinsics.empty() && (c.extrinsics.size() != c.rms_view.size() || c.extrinsics.size() != c.view_names.size()))
        throw InputError(s + ": " + std::to_string(c.extrinsics.size()) + " extrinsic rows, " +
                         std::to_string(c.rms_view.size()) + " per-view errors and " +
                         std::to_string(c.view_names.size()) + " image names do not match");
    for (const auto &e : c.extrinsics)
        if (!e.allFinite())
            throw InputError(s + ": extrinsic_parameters are not finite");
}

CameraExport read_result_export(const std::string &path)
{
    cv::FileStorage fs = io::open_yaml_file(path); // io/yaml_read.h
    CameraExport c;
    c.source = path;
    try {
        const cv::FileNode cvn = fs["opencv"];
        if (cvn.empty() || !cvn.isMap()) {
            if (!fs["image_size_known"].empty() && int(fs["image_size_known"]) == 0)
                throw InputError(path + ": no OpenCV block: the image size was unknown when it was calibrated "
                                        "(run calibrate with --image-size WxH)");
            throw InputError(path + ": no 'opencv' block (not a RESULT.yaml of zoomcal calibrate?)");
        }
        if (cvn["image_width"].empty() || cvn["image_height"].empty())
            throw InputError(path + ": opencv/image_width or image_height missing");
        c.width = int(cvn["image_width"]);
        c.height = int(cvn["image_height"]);
        cv::Mat K = read_mat(cvn["camera_matrix"], path + ": opencv/camera_matrix");
        if (K.rows != 3 || K.cols != 3)
            throw InputError(path + ": opencv/camera_matrix is not 3 x 3");
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++)
                c.K(r, k) = K.at<double>(r, k);
        cv::Mat D = read_mat(cvn["distortion_coefficients"], path + ": opencv/distortion_coefficients");
        if (D.rows != 1 && D.cols != 1)
            throw InputError(path + ": opencv/distortion_coefficients is not a vector");
        c.D.resize(long(D.total()));
        for (int k = 0; k < int(D.total()); k++)
            c.D(k) = D.at<double>(k);
        c.rms = double(cvn["avg_reprojection_error"]);
        c.flags = int(cvn["flags"]);
        cv::Mat pv = read_mat(cvn["per_view_reprojection_errors"], path + ": opencv/per_view_reprojection_errors");
        cv::Mat ext = read_mat(cvn["extrinsic_parameters"], path + ": opencv/extrinsic_parameters");
        if (ext.cols != 6)
            throw InputError(path + ": opencv/extrinsic_parameters is not m x 6");
        for (int k = 0; k < int(pv.total()); k++)
            c.rms_view.push_back(pv.at<double>(k));
        for (int j = 0; j < ext.rows; j++) {
            Eigen::Matrix<double, 1, 6> e;
            for (int k = 0; k < 6; k++)
                e(k) = ext.at<double>(j, k);
            c.extrinsics.push_back(e);
        }
        const cv::FileNode images = fs["images"];
        if (!images.isSeq())
            throw InputError(path + ": 'images' is not a list");
        for (const auto &im : images) {
            std::string name;
            im["name"] >> name;
            c.view_names.push_back(name);
        }
    } catch (const cv::Exception &e) {
        throw InputError(path + ": " + e.msg);
    }
    validate(c);
    return c;
}

std::string format_opencv(const CameraExport &c)
{
    validate(c);
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "calibration_source" << file_storage_string(c.source);
    fs << "nr_of_frames" << int(c.extrinsics.size());
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "flags" << c.flags;
    cv::Mat K(3, 3, CV_64F), D(int(c.D.size()), 1, CV_64F);
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            K.at<double>(r, k) = c.K(r, k);
    for (int k = 0; k < int(c.D.size()); k++)
        D.at<double>(k) = c.D(k);
    fs << "camera_matrix" << K << "distortion_coefficients" << D;
    if (c.rms >= 0)
        fs << "avg_reprojection_error" << c.rms;
    if (!c.extrinsics.empty()) {
        cv::Mat pv(int(c.rms_view.size()), 1, CV_64F), ext(int(c.extrinsics.size()), 6, CV_64F);
        for (size_t j = 0; j < c.extrinsics.size(); j++) {
            pv.at<double>(int(j)) = c.rms_view[j];
            for (int k = 0; k < 6; k++)
                ext.at<double>(int(j), k) = c.extrinsics[j](k);
        }
        fs << "per_view_reprojection_errors" << pv;
        fs.writeComment("a set of 6-tuples (rotation vector + translation vector, mm) for each view");
        fs << "extrinsic_parameters" << ext;
        fs << "view_names" << "[";
        for (const auto &n : c.view_names)
            fs << file_storage_string(n);
        fs << "]";
    }
    return fs.releaseAndGetString();
}

std::string format_ros(const CameraExport &c, const std::string &camera_name)
{
    validate(c);
    if (camera_name.empty())
        throw UsageError("--camera-name must not be empty");
    for (char ch : camera_name)
        if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'))
            throw UsageError("--camera-name '" + camera_name + "': only letters, digits and '_' (a ROS name)");
    auto matrix = [](const char *key, int rows, int cols, const std::vector<double> &data) {
        std::string s = std::string(key) + ":\n  rows: " + std::to_string(rows) + "\n  cols: " + std::to_string(cols) +
                        "\n  data: [";
        for (size_t k = 0; k < data.size(); k++)
            s += (k ? ", " : "") + num(data[k]);
        return s + "]\n";
    };
    std::vector<double> K, D(c.D.data(), c.D.data() + c.D.size()), P;
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            K.push_back(c.K(r, k));
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++)
            P.push_back(c.K(r, k));
        P.push_back(0);
    }
    std::string s;
    s += "image_width: " + std::to_string(c.width) + "\n";
    s += "image_height: " + std::to_string(c.height) + "\n";
    s += "camera_name: " + camera_name + "\n";
    s += matrix("camera_matrix", 3, 3, K);
    s += std::string("distortion_model: ") + (c.D.size() == 8 ? "rational_polynomial" : "plumb_bob") + "\n";
    s += matrix("distortion_coefficients", 1, int(D.size()), D);
    s += matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
    s += matrix("projection_matrix", 3, 4, P);
    return s;
}

std::string format_mrcal(const CameraExport &c)
{
    validate(c);
    if (c.K(0, 1) != 0)
        throw InputError(c.source + ": camera_matrix has a skew, which mrcal's OpenCV models do not");
    std::string s = "# generated by zoomcal export";
    if (!c.source.empty()) {
        std::string src;
        for (char ch : c.source)
            src += (ch == '\n' || ch == '\r') ? ' ' : ch;
        s += " from " + src;
    }
    s += "\n{\n    'lensmodel':  'LENSMODEL_OPENCV" + std::to_string(c.D.size()) + "',\n";
    s += "    # intrinsics are fx,fy,cx,cy,distortion0,distortion1,....\n";
    s += "    'intrinsics': [ " + num(c.K(0, 0)) + ", " + num(c.K(1, 1)) + ", " + num(c.K(0, 2)) + ", " +
         num(c.K(1, 2));
    for (int k = 0; k < c.D.size(); k++)
        s += ", " + num(c.D(k));
    s += ",],\n";
    s += "    'imagersize': [ " + std::to_string(c.width) + ", " + std::to_string(c.height) + " ],\n";
    s += "    # extrinsics are rt_fromref\n";
    s += "    'extrinsics': [ 0, 0, 0, 0, 0, 0,],\n}\n";
    return s;
}

} // namespace zc::exporting
