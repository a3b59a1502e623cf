#include "detect/opencv_targets.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "detect/crossfit.h"
#include "detect/levmar.h"
#include "linalg/dense.h"
#include "detect/lines.h"

namespace zc {

namespace {

Observation observation_of(const Target &t, int k, const std::string &name, double x, double y, double sigma)
{
    Observation o;
    o.image = name;
    o.point = t.points[k].id;
    o.X = t.points[k].X[0];
    o.Y = t.points[k].X[1];
    o.Z = t.points[k].X[2];
    o.x = x;
    o.y = y;
    o.sigma = sigma;
    return o;
}

double sample_grey(const cv::Mat &grey, cv::Point2f p)
{
    cv::Mat patch;
    cv::getRectSubPix(grey, cv::Size(3, 3), p, patch, CV_32F);
    return cv::mean(patch)[0];
}

} // namespace

SaddleFit fit_saddle(const cv::Mat &image, double x0, double y0, cv::Point2d dir1, cv::Point2d dir2, int h)
{
    SaddleFit out;
    const int cx = static_cast<int>(std::lround(x0)), cy = static_cast<int>(std::lround(y0));
    cv::Mat w = grey_window(image, cx, (image.rows - 1) - cy, h);
    if (w.empty() || cv::norm(dir1) == 0 || cv::norm(dir2) == 0)
        return out;
    const double px = x0 - cx, py = y0 - cy;
    double lo, hi;
    cv::minMaxLoc(w, &lo, &hi);
    if (!(hi - lo > 8))
        return out;
    const int m = w.rows * w.cols;
    Eigen::VectorXd p(9);
    p(0) = cv::mean(w)[0];
    p(1) = p(2) = 0;
    p(4) = 0.7; // erf(e s) of a step blurred by ~1 px
    const cv::Point2d dirs[2] = {dir1 / cv::norm(dir1), dir2 / cv::norm(dir2)};
    for (int i = 0; i < 2; i++) {
        double t = std::atan2(dirs[i].y, dirs[i].x) + M_PI / 2;
        p(5 + 2 * i) = -(px * std::cos(t) + py * std::sin(t));
        p(6 + 2 * i) = t;
    }
    // Sign of k from the quadrant between the two edge directions.
    cv::Point2d q = cv::Point2d(px, py) + 0.5 * h * (dirs[0] + dirs[1]);
    double s1 = q.x * std::cos(p(6)) + q.y * std::sin(p(6)) + p(5), s2 = q.x * std::cos(p(8)) + q.y * std::sin(p(8)) + p(7);
    double iq = w.at<double>(std::clamp(static_cast<int>(std::lround(h - q.y)), 0, 2 * h),
                             std::clamp(static_cast<int>(std::lround(h + q.x)), 0, 2 * h));
    p(3) = (hi - lo) / 2 * ((iq - p(0)) * s1 * s2 >= 0 ? 1 : -1);
    const double k2pi = 2 / std::sqrt(M_PI);
    LmModel model = [&](const Eigen::VectorXd &v, Eigen::VectorXd &r, Eigen::MatrixXd *J) {
        r.resize(m);
        if (J)
            J->resize(m, 9);
        const double c[2] = {std::cos(v(6)), std::cos(v(8))}, s[2] = {std::sin(v(6)), std::sin(v(8))};
        int k = 0;
        for (int row = 0; row < w.rows; row++)
            for (int col = 0; col < w.cols; col++, k++) {
                double x = col - h, y = h - row, E[2], dEs[2], dEe[2], sd[2];
                for (int i = 0; i < 2; i++) {
                    sd[i] = x * c[i] + y * s[i] + v(5 + 2 * i);
                    E[i] = std::erf(v(4) * sd[i]);
                    double g = k2pi * std::exp(-v(4) * v(4) * sd[i] * sd[i]);
                    dEs[i] = v(4) * g;
                    dEe[i] = sd[i] * g;
                }
                double F = v(0) + v(1) * x + v(2) * y + v(3) * E[0] * E[1];
                r(k) = w.at<double>(row, col) - F;
                if (!J)
                    continue;
                (*J)(k, 0) = -1;
                (*J)(k, 1) = -x;
                (*J)(k, 2) = -y;
                (*J)(k, 3) = -E[0] * E[1];
                (*J)(k, 4) = -v(3) * (dEe[0] * E[1] + E[0] * dEe[1]);
                for (int i = 0; i < 2; i++) {
                    double dl = -v(3) * dEs[i] * E[1 - i];
                    (*J)(k, 5 + 2 * i) = dl;
                    (*J)(k, 6 + 2 * i) = dl * (-x * s[i] + y * c[i]);
                }
            }
        return true;
    };
    LmResult lm = levenberg_marquardt(model, p, 100);
    if (!lm.converged || !p.allFinite() || !(p(4) > 0))
        return out;
    Eigen::MatrixXd C = lm.cost / std::max(1, m - 9) * linalg::symmetric_inverse(lm.JtJ);
    LineIntersection li = intersect_fitted_lines(p, C, 5, 6, 7, 8);
    if (!li.ok || std::hypot(li.x - px, li.y - py) > 0.5 * h)
        return out;
    out.ok = true;
    out.x = cx + li.x;
    out.y = cy + li.y;
    out.sigma = std::sqrt(std::max(1e-12, (li.cov(0, 0) + li.cov(1, 1)) / 2));
    return out;
}

void detect_chessboard(const cv::Mat &image, const cv::Mat &grey, const Target &t, const std::string &name,
                       bool refine, std::map<int, Observation> &found)
{
    const int R = t.params.rows, C = t.params.cols, H = grey.rows;
    std::vector<cv::Point2f> corners;
    int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
    if (!cv::findChessboardCorners(grey, cv::Size(C, R), corners, flags) ||
        corners.size() != static_cast<size_t>(R * C))
        throw InputError(name + ": no target found (OpenCV found no " + std::to_string(R) + " x " +
                         std::to_string(C) + " chessboard)");
    cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
    if ((R + C) % 2 == 1) {
        // The square between corners (0,0) and (1,1) is black; a 180-degree relabelling makes
        // it the white square between the last two.
        cv::Point2f mid = (corners[0] + corners[1] + corners[C] + corners[C + 1]) * 0.25f;
        double corner_grey = 0;
        for (int k : {0, 1, C, C + 1})
            corner_grey += sample_grey(grey, corners[k]) / 4;
        if (sample_grey(grey, mid) > corner_grey)
            std::reverse(corners.begin(), corners.end());
    } else if (corners[C - 1].x < corners[0].x) {
        // colours cannot tell the two orders apart: rows run to the right (as circle grids)
        std::reverse(corners.begin(), corners.end());
    }
    auto at = [&](int i, int j) { return cv::Point2d(corners[i * C + j].x, (H - 1) - corners[i * C + j].y); };
    for (int i = 0; i < R; i++)
        for (int j = 0; j < C; j++) {
            cv::Point2d p = at(i, j);
            double sigma = 0;
            if (refine) {
                cv::Point2d d1 = at(i, std::min(j + 1, C - 1)) - at(i, std::max(j - 1, 0));
                cv::Point2d d2 = at(std::min(i + 1, R - 1), j) - at(std::max(i - 1, 0), j);
                double sq = std::min(cv::norm(d1) / (j > 0 && j < C - 1 ? 2 : 1),
                                     cv::norm(d2) / (i > 0 && i < R - 1 ? 2 : 1));
                int h = std::clamp(static_cast<int>(0.4 * sq), 3, 10);
                SaddleFit f = fit_saddle(image, p.x, p.y, d1, d2, h);
                if (f.ok) {
                    p = cv::Point2d(f.x, f.y);
                    sigma = f.sigma;
                }
            }
            found[i * C + j] = observation_of(t, i * C + j, name, p.x, p.y, sigma);
        }
}

std::vector<cv::Point2d> circle_centre_offsets(const cv::Matx33d &H, const std::vector<cv::Point2d> &uv, double r)
{
    auto apply = [&H](double u, double v) {
        cv::Vec3d q = H * cv::Vec3d(u, v, 1);
        return cv::Point2d(q[0] / q[2], q[1] / q[2]);
    };
    const int n = 128;
    std::vector<cv::Point2d> out;
    for (const cv::Point2d &c : uv) {
        double A = 0, cx = 0, cy = 0;
        cv::Point2d prev = apply(c.x + r, c.y);
        for (int k = 1; k <= n; k++) {
            double a = 2 * M_PI * k / n;
            cv::Point2d cur = apply(c.x + r * std::cos(a), c.y + r * std::sin(a));
            double cr = prev.x * cur.y - cur.x * prev.y;
            A += cr;
            cx += (prev.x + cur.x) * cr;
            cy += (prev.y + cur.y) * cr;
            prev = cur;
        }
        out.push_back(apply(c.x, c.y) - cv::Point2d(cx / (3 * A), cy / (3 * A)));
    }
    return out;
}

void detect_circle_grid(const cv::Mat &grey, const Target &t, const std::string &name, bool refine,
                        std::map<int, Observation> &found)
{
    const int R = t.params.rows, C = t.params.cols, H = grey.rows;
    std::vector<cv::Point2f> centres;
    int flags = t.kind == TargetKind::acircles ? cv::CALIB_CB_ASYMMETRIC_GRID : cv::CALIB_CB_SYMMETRIC_GRID;
    bool ok = false;
    try {
        ok = cv::findCirclesGrid(grey, cv::Size(C, R), centres, flags);
    } catch (const cv::Exception &) {
        ok = false;
    }
    if (!ok || centres.size() != static_cast<size_t>(R * C))
        throw InputError(name + ": no target found (OpenCV found no " + std::to_string(R) + " x " +
                         std::to_string(C) + (t.kind == TargetKind::acircles ? " asymmetric" : "") + " circle grid)");
    // A symmetric grid looks the same turned by 180 degrees: take the order whose rows run
    // to the right in the image (OpenCV's usual view: X right, Y down).
    if (t.kind == TargetKind::circles && centres[C - 1].x < centres[0].x)
        std::reverse(centres.begin(), centres.end());
    std::vector<cv::Point2d> xy, uv;
    for (int k = 0; k < R * C; k++) {
        xy.emplace_back(centres[k].x, (H - 1) - centres[k].y);
        uv.emplace_back(t.points[k].X[0], t.points[k].X[1]);
    }
    std::vector<cv::Point2d> corrected = xy;
    if (refine) {
        for (int pass = 0; pass < 2; pass++) {
            cv::Mat Hm = cv::findHomography(uv, corrected, 0);
            if (Hm.empty())
                break;
            std::vector<cv::Point2d> off = circle_centre_offsets(cv::Matx33d(Hm), uv, t.params.feature);
            for (size_t k = 0; k < xy.size(); k++)
                corrected[k] = xy[k] + off[k];
        }
    }
    for (int k = 0; k < R * C; k++)
        found[k] = observation_of(t, k, name, corrected[k].x, corrected[k].y, 0);
}

} // namespace zc
