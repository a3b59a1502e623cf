// RESULT.yaml's residuals section is written by zoomcal itself (io/result_yaml.cpp), in the
// text cv::FileStorage writes: the same bytes as cv::FileStorage's own output for the same
// sequence of flow maps, for point ids that need quoting or escapes, for integral, tiny,
// huge and negative values, and for lines that wrap; and cv::FileStorage reads it back.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/result_yaml.h"

#include "cm.h"

using namespace zc;
using namespace zc::adjust;

namespace {

const std::vector<std::string> kIds = {
    "p0_0_0", "p 1", "1abc", "-a", "+b", ".c", " lead", "a'b", "q\"uote", "back\\slash", "x:y", "a,b", "c]",
    "d}", "#e", "tab\there", "new\nline", "(p)/q+r;s-t", "\xc3\xa9t\xc3\xa9", "'quoted'", "\"dq\"", "a",
    "a_very_long_point_identifier_that_alone_fills_most_of_a_line_of_seventy_one",
};

CalibrationReport report(const std::vector<std::string> &ids = kIds)
{
    CalibrationReport rep;
    rep.source = "obs.csv";
    Image im;
    im.name = "img1";
    for (size_t k = 0; k < ids.size(); k++) {
        ImagePoint pt;
        pt.point = ids[k];
        pt.line = int(k) + 2;
        im.points.push_back(pt);
    }
    rep.problem.images.push_back(im);
    Statistics &st = rep.result.statistics;
    st.cofactor_intrinsics.setIdentity();
    st.sigma_poses.assign(1, Pose::Zero());
    st.rms_image.assign(1, 0.3);
    rep.result.parameters.poses.assign(1, Pose::Zero());
    const double values[] = {0, 1, -1, 0.25, -1.8975581228733063e-01, 1e-20, -3.5e-12, 1.5e10, 123456789, 7.0 / 3,
                             1e30, -2147483648.0};
    st.points.assign(1, {});
    for (size_t k = 0; k < ids.size(); k++) {
        PointStatistics ps;
        const size_t n = sizeof values / sizeof values[0];
        ps.residual << values[k % n], values[(k + 3) % n];
        ps.redundancy << values[(k + 5) % n], 0.5;
        ps.w_test << values[(k + 7) % n], -values[(k + 1) % n];
        st.points[0].push_back(ps);
    }
    return rep;
}

// cv::FileStorage's own text of the residuals section.
std::string opencv_text(const CalibrationReport &rep)
{
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "residuals" << "[";
    const auto &st = rep.result.statistics;
    for (size_t k = 0; k < rep.problem.images[0].points.size(); k++) {
        const auto &pt = rep.problem.images[0].points[k];
        const auto &ps = st.points[0][k];
        fs << "{:" << "image" << 0 << "point" << pt.point << "line" << pt.line << "vx" << float(ps.residual(0)) << "vy"
           << float(ps.residual(1)) << "redundancy_x" << float(ps.redundancy(0)) << "redundancy_y"
           << float(ps.redundancy(1)) << "w_x" << float(ps.w_test(0)) << "w_y" << float(ps.w_test(1)) << "}";
    }
    fs << "]";
    std::string s = fs.releaseAndGetString();
    const std::string header = "%YAML:1.0\n---\n";
    assert_true(s.compare(0, header.size(), header) == 0);
    return s.substr(header.size());
}

void residuals_are_cv_file_storage_text(void **state)
{
    (void)state;
    const CalibrationReport rep = report();
    const std::string text = format_result_yaml(rep);
    const std::string section = result_yaml_residuals(rep);
    assert_true(section.compare(0, 11, "residuals:\n") == 0);
    std::string joined;
    for (const std::string &part : result_yaml_residual_parts(rep))
        joined += part;
    assert_true(joined == section);
    const size_t a = text.find("\nresiduals:\n"), b = text.find("\nremoved_blunders:");
    assert_true(a != std::string::npos && b != std::string::npos && a < b);
    assert_true(text.substr(a + 1, b - a) == section);
    const std::string ours = text.substr(a + 1, b - a);
    const std::string theirs = opencv_text(rep);
    if (ours != theirs) {
        std::printf("ours:\n%s\ncv::FileStorage:\n%s\n", ours.c_str(), theirs.c_str());
        fail();
    }
    // And the whole file reads back.
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    cv::FileNode res = in["residuals"];
    assert_int_equal(int(res.size()), int(kIds.size()));
    for (size_t k = 0; k < kIds.size(); k++) {
        // An id already in quotes ('quoted') is written as it is, so it reads back unquoted,
        // as cv::FileStorage's own file does.
        const std::string &id = kIds[k];
        const bool quoted = id.size() > 1 && id.front() == id.back() && (id[0] == '\'' || id[0] == '"');
        assert_string_equal(std::string(res[int(k)]["point"]).c_str(),
                            quoted ? id.substr(1, id.size() - 2).c_str() : id.c_str());
        assert_int_equal(int(res[int(k)]["line"]), int(k) + 2);
        const double vx = res[int(k)]["vx"];
        assert_true(vx == double(float(rep.result.statistics.points[0][k].residual(0))));
    }
}

// Ids that open with a bracket: cv::FileStorage's operator<< takes such a string for the start
// of a structure and throws; written here they are quoted, and read back as they were.
void bracketed_ids_read_back(void **state)
{
    (void)state;
    const std::vector<std::string> ids = {"[c]", "{d}", "]e", "}f", "[", "{"};
    const CalibrationReport rep = report(ids);
    cv::FileStorage in(format_result_yaml(rep), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    cv::FileNode res = in["residuals"];
    assert_int_equal(int(res.size()), int(ids.size()));
    for (size_t k = 0; k < ids.size(); k++)
        assert_string_equal(std::string(res[int(k)]["point"]).c_str(), ids[k].c_str());
}

// The same names where RESULT.yaml goes through cv::FileStorage: the source, an image name, a
// removed blunder's id and a warning. Before, such a name made the write throw after the
// whole adjustment (the result lost); now each is written quoted and reads back as it was.
void bracketed_names_elsewhere_read_back(void **state)
{
    (void)state;
    CalibrationReport rep = report({"a"});
    rep.source = "[obs].csv";
    rep.problem.images[0].name = "{img}";
    RemovedPoint b;
    b.image = "{img}";
    b.point = "[7";
    b.line = 9;
    rep.removed.push_back(b);
    rep.warnings.push_back("]odd");
    cv::FileStorage in(format_result_yaml(rep), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    assert_string_equal(std::string(in["source"]).c_str(), "[obs].csv");
    assert_string_equal(std::string(in["images"][0]["name"]).c_str(), "{img}");
    assert_string_equal(std::string(in["removed_blunders"][0]["point"]).c_str(), "[7");
    assert_int_equal(int(in["removed_blunders"][0]["image"]), 0);
    assert_string_equal(std::string(in["warnings"][0]).c_str(), "]odd");
}

// The helper the other FileStorage writers use (the OpenCV and ROS exports' source and view
// names, PP.yaml's source and line ids): any name goes in, the same name reads back.
void file_storage_string_round_trips(void **state)
{
    (void)state;
    std::vector<std::string> names = kIds;
    for (const char *b : {"[c]", "{d}", "]e", "}f", "[", "{", "plain"})
        names.push_back(b);
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "names" << "[";
    for (const auto &n : names)
        fs << file_storage_string(n);
    fs << "]";
    cv::FileStorage in(fs.releaseAndGetString(), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    cv::FileNode node = in["names"];
    assert_int_equal(int(node.size()), int(names.size()));
    for (size_t k = 0; k < names.size(); k++) {
        const std::string &id = names[k];
        const bool quoted = id.size() > 1 && id.front() == id.back() && (id[0] == '\'' || id[0] == '"');
        const std::string expect = quoted ? id.substr(1, id.size() - 2) : id;
        assert_string_equal(std::string(node[int(k)]).c_str(), expect.c_str());
    }
}

void no_points_is_an_empty_sequence(void **state)
{
    (void)state;
    CalibrationReport rep = report();
    rep.problem.images[0].points.clear();
    rep.result.statistics.points[0].clear();
    const std::string text = format_result_yaml(rep);
    const std::string section = result_yaml_residuals(rep);
    assert_true(section.compare(0, 11, "residuals:\n") == 0);
    std::string joined;
    for (const std::string &part : result_yaml_residual_parts(rep))
        joined += part;
    assert_true(joined == section);
    const size_t a = text.find("\nresiduals:\n"), b = text.find("\nremoved_blunders:");
    assert_true(a != std::string::npos && b != std::string::npos);
    assert_string_equal(text.substr(a + 1, b - a).c_str(), opencv_text(rep).c_str());
}

} // namespace

// calibrate writes the head and the residuals while OpenCV's model is re-adjusted, the tail
// after: the head and residuals of a report without the model, then the tail of the report with
// it, are the whole file of the report with it (neither of the first two reads the model).
void head_and_residuals_do_not_read_the_opencv_model(void **state)
{
    (void)state;
    CalibrationReport rep = report();
    rep.size = {640, 480};
    rep.size_known = true;
    const std::string early = result_yaml_head(rep) + result_yaml_residuals(rep);
    // calibrate writes the residuals part by part: the key, one part per image, the empty tail
    const std::vector<std::string> parts = result_yaml_residual_parts(rep);
    assert_int_equal(parts.size(), rep.problem.images.size() + 2);
    assert_string_equal(parts.front().c_str(), "residuals:\n");
    assert_true(parts.back().empty());
    std::string joined;
    for (const std::string &part : parts)
        joined += part;
    assert_true(joined == result_yaml_residuals(rep));
    assert_true(early.find("\nopencv:") == std::string::npos && early.find("camera_matrix") == std::string::npos);
    rep.opencv.adjusted = true;
    rep.opencv.camera_matrix << 500, 0, 319.5, 0, 501, 239.5, 0, 0, 1;
    rep.opencv.distortion = Eigen::VectorXd::Zero(5);
    rep.opencv.distortion(0) = -0.25;
    rep.opencv.rms = 0.125;
    rep.opencv.rvecs.assign(1, Eigen::Vector3d(0.1, -0.2, 0.3));
    rep.opencv.tvecs.assign(1, Eigen::Vector3d(10, 20, 500));
    rep.opencv.rms_view.assign(1, 0.125);
    rep.opencv.note = "a note";
    const std::string whole = format_result_yaml(rep);
    assert_true(early + result_yaml_tail(rep) == whole);
    const size_t at = whole.find("\nopencv:\n");
    assert_true(at != std::string::npos && at > early.size());
    // and OpenCV reads the export back from it
    cv::FileStorage in(whole, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    cv::Mat K;
    in["opencv"]["camera_matrix"] >> K;
    assert_true(K.rows == 3 && K.cols == 3 && K.at<double>(1, 1) == 501);
    assert_string_equal(std::string(in["opencv"]["note"]).c_str(), "a note");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(residuals_are_cv_file_storage_text),
        cmocka_unit_test(bracketed_ids_read_back),
        cmocka_unit_test(bracketed_names_elsewhere_read_back),
        cmocka_unit_test(file_storage_string_round_trips),
        cmocka_unit_test(no_points_is_an_empty_sequence),
        cmocka_unit_test(head_and_residuals_do_not_read_the_opencv_model),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
