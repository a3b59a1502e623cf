#include "detect/overlay.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "io/image_codec.h"
#include "io/output_file.h"

namespace zc {

namespace {

// Row colours (BGR), a rainbow as drawChessboardCorners uses, darkened enough to read on white.
const cv::Scalar kRowColours[] = {{0, 0, 230},   {0, 128, 255}, {0, 200, 200}, {0, 180, 0},
                                  {200, 200, 0}, {255, 80, 0},  {220, 0, 160}};

void outlined_text(cv::Mat &img, const std::string &text, cv::Point at, double scale, const cv::Scalar &fg)
{
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, fg, 1, cv::LINE_AA);
}

} // namespace

cv::Mat draw_overlay(const cv::Mat &image, const Detection &det, const Target *target, const std::string &name)
{
    cv::Mat g = detection_grey(image, name), base;
    const double k = g.cols < 1000 ? 2.0 : 1.0;
    if (k != 1.0)
        cv::resize(g, g, cv::Size(), k, k, cv::INTER_NEAREST);
    const int H = image.rows, strip = 76;
    cv::cvtColor(g, base, cv::COLOR_GRAY2BGR);
    cv::Mat out(base.rows + strip, base.cols, CV_8UC3, cv::Scalar(255, 255, 255));
    base.copyTo(out(cv::Rect(0, 0, base.cols, base.rows)));
    // o-xy (y up, pixel centres at integers) to the overlay's pixel (row 0 on top), scaled.
    auto pix = [H, k](double x, double y) {
        return cv::Point2d((x + 0.5) * k - 0.5, ((H - 1) - y + 0.5) * k - 0.5);
    };
    const int shift = 4; // sub-pixel drawing
    auto fixed = [](cv::Point2d p) { return cv::Point(int(std::lround(p.x * 16)), int(std::lround(p.y * 16))); };

    // The identified points in the target's order: (face, row, col), or file order without a target.
    struct P {
        int face, row, col;
        cv::Point2d at;
        std::string id;
    };
    std::vector<P> pts;
    for (size_t n = 0; n < det.points.size(); n++) {
        const Observation &o = det.points[n];
        P p{0, 0, int(n), pix(o.x, o.y), o.point};
        if (target) {
            const int t = target->find(o.point);
            if (t >= 0) {
                p.face = target->points[size_t(t)].face;
                p.row = target->points[size_t(t)].row;
                p.col = target->points[size_t(t)].col;
            }
        }
        pts.push_back(p);
    }
    std::sort(pts.begin(), pts.end(),
              [](const P &a, const P &b) { return std::tie(a.face, a.row, a.col) < std::tie(b.face, b.row, b.col); });
    // Typical spacing of neighbours in the overlay: the median distance between consecutive points of a row.
    std::vector<double> gaps;
    for (size_t n = 1; n < pts.size(); n++)
        if (pts[n].face == pts[n - 1].face && pts[n].row == pts[n - 1].row)
            gaps.push_back(cv::norm(pts[n].at - pts[n - 1].at) / std::max(1, pts[n].col - pts[n - 1].col));
    double spacing = 48;
    if (!gaps.empty()) {
        std::nth_element(gaps.begin(), gaps.begin() + long(gaps.size() / 2), gaps.end());
        spacing = std::max(1.0, gaps[gaps.size() / 2]);
    }
    const int every = std::max(1, int(std::ceil(48.0 / spacing)));
    const int radius = int(std::clamp(spacing * 0.18, 2.0, 6.0));
    // Ordering lines, then the marks, then the labels (on top).
    for (size_t n = 1; n < pts.size(); n++) {
        if (pts[n].face != pts[n - 1].face)
            continue;
        const cv::Scalar c = kRowColours[size_t(pts[n - 1].row) % 7];
        cv::line(out, fixed(pts[n - 1].at), fixed(pts[n].at), c, 1, cv::LINE_AA, shift);
    }
    for (const P &p : pts) {
        const cv::Scalar c = kRowColours[size_t(p.row) % 7];
        cv::circle(out, fixed(p.at), radius * 16, c, 2, cv::LINE_AA, shift);
    }
    int labelled = 0;
    for (const P &p : pts) {
        if (target ? (p.row % every != 0 || p.col % every != 0) : (p.col % (every * every) != 0))
            continue;
        outlined_text(out, p.id, cv::Point(int(p.at.x) + radius + 2, int(p.at.y) - radius - 2), 0.42,
                      cv::Scalar(255, 255, 255));
        labelled++;
    }
    for (const cv::Point2d &q : det.rejected)
        cv::drawMarker(out, pix(q.x, q.y), cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 4 * radius + 4, 2,
                       cv::LINE_AA);
    for (const cv::Point2d &q : det.missing)
        cv::drawMarker(out, pix(q.x, q.y), cv::Scalar(0, 215, 255), cv::MARKER_SQUARE, 4 * radius + 4, 2,
                       cv::LINE_AA);
    // The strip: counts and the marks' meaning.
    const size_t expected = det.points.size() + det.rejected.size() + det.missing.size();
    const int y0 = base.rows;
    char line1[256];
    std::snprintf(line1, sizeof line1, "found %zu of %zu expected in view%s%s   rejected %zu   missing %zu",
                  det.points.size(), expected, target ? " (target: " : "",
                  target ? (std::to_string(target->points.size()) + " points)").c_str() : "", det.rejected.size(),
                  det.missing.size());
    cv::putText(out, line1, cv::Point(10, y0 + 26), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    int x = 10;
    const int ly = y0 + 56;
    cv::circle(out, cv::Point(x + 6, ly - 5), 6, kRowColours[0], 2, cv::LINE_AA);
    cv::line(out, cv::Point(x + 12, ly - 5), cv::Point(x + 30, ly - 5), kRowColours[0], 1, cv::LINE_AA);
    cv::circle(out, cv::Point(x + 36, ly - 5), 6, kRowColours[0], 2, cv::LINE_AA);
    x += 50;
    const std::string found_text = "identified, in target order (colour: row); ids on every " +
                                   std::string(every == 1 ? "" : std::to_string(every) + "th ") + "row/column";
    cv::putText(out, found_text, cv::Point(x, ly), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += cv::getTextSize(found_text, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, nullptr).width + 24;
    if (x + 260 < out.cols) {
        cv::drawMarker(out, cv::Point(x + 6, ly - 5), cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 14, 2, cv::LINE_AA);
        cv::putText(out, "rejected", cv::Point(x + 18, ly), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                    cv::LINE_AA);
        x += 110;
        cv::drawMarker(out, cv::Point(x + 6, ly - 5), cv::Scalar(0, 170, 230), cv::MARKER_SQUARE, 12, 2, cv::LINE_AA);
        cv::putText(out, "missing", cv::Point(x + 18, ly), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                    cv::LINE_AA);
    }
    (void)labelled;
    return out;
}

void write_overlay(const std::string &path, const cv::Mat &image, const Detection &det, const Target *target)
{
    const cv::Mat out = draw_overlay(image, det, target, path);
    io::write_file_atomic(path, io::encode_png(out, path));
}

void make_directories(const std::string &path)
{
    if (path.empty())
        throw InputError("overlay folder: empty path");
    struct stat st;
    if (::stat(path.c_str(), &st) == 0) {
        if (!S_ISDIR(st.st_mode))
            throw InputError(path + ": exists and is not a folder");
        return;
    }
    const size_t slash = path.find_last_of('/', path.size() > 1 ? path.size() - 2 : 0);
    if (slash != std::string::npos && slash > 0)
        make_directories(path.substr(0, slash));
    if (::mkdir(path.c_str(), 0777) != 0 && errno != EEXIST)
        throw InputError(path + ": cannot create the folder (" + std::strerror(errno) + ")");
    if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw InputError(path + ": cannot create the folder");
}

} // namespace zc
