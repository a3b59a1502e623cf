#include "detect/cells.h"

#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

namespace zc {

namespace {

int find_root(std::vector<int> &parent, int i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

} // namespace

CellGraph find_cells(const cv::Mat &grey, double min_area)
{
    CellGraph g;
    // Bright = above the local mean by a tenth of the image's contrast: thin blurred lines
    // stay connected whatever the background, flat regions of any grey are dark.
    cv::Mat sorted = grey.reshape(1, 1).clone();
    cv::sort(sorted, sorted, cv::SORT_ASCENDING);
    const int N = sorted.cols;
    double contrast = sorted.at<uint8_t>(N * 98 / 100) - sorted.at<uint8_t>(N * 2 / 100);
    int block = 2 * std::max(5, std::min(grey.rows, grey.cols) / 24) + 1;
    cv::Mat dark;
    cv::adaptiveThreshold(grey, dark, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, block,
                          -std::max(5.0, 0.1 * contrast));
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hier;
    cv::findContours(dark, contours, hier, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
    const int H = grey.rows;
    const double max_area = 0.25 * grey.rows * grey.cols;
    std::vector<std::array<cv::Point2d, 4>> quads;
    for (size_t i = 0; i < contours.size(); i++) {
        if (hier[i][3] >= 0)
            continue; // a hole (bright region inside a dark one), not a cell
        double area = cv::contourArea(contours[i]);
        if (area < min_area || area > max_area)
            continue;
        std::vector<cv::Point> poly;
        cv::approxPolyDP(contours[i], poly, 0.06 * cv::arcLength(contours[i], true), true);
        if (poly.size() != 4 || !cv::isContourConvex(poly))
            continue;
        // the quadrilateral must fill its contour (rejects notched or merged regions)
        if (cv::contourArea(poly) < 0.8 * area || cv::contourArea(poly) > 1.25 * area)
            continue;
        std::array<cv::Point2d, 4> q;
        for (int k = 0; k < 4; k++)
            q[k] = cv::Point2d(poly[k].x, (H - 1) - poly[k].y);
        double signed_area = 0;
        for (int k = 0; k < 4; k++)
            signed_area += q[k].x * q[(k + 1) % 4].y - q[(k + 1) % 4].x * q[k].y;
        if (signed_area < 0)
            std::swap(q[1], q[3]); // counter-clockwise in o-xy
        // A centre dot: a bright hole of 1-50 % of the cell (the plate around the whole grid
        // also has a hole, the line network, nearly as large as itself).
        bool hole = false;
        for (int c = hier[i][2]; c >= 0; c = hier[c][0]) {
            double ha = cv::contourArea(contours[c]);
            if (ha > 0.01 * area && ha < 0.5 * area)
                hole = true;
        }
        quads.push_back(q);
        g.has_hole.push_back(hole);
    }
    // Cluster corners: two corners of different cells closer than 0.6 x the shorter of
    // their cells' edges meet at one crossing (corners of one cell are a cell apart, those
    // around a crossing a line width plus the corners. rounding apart, any other corner at
    // least a cell edge plus a line width).
    const int n = static_cast<int>(quads.size()) * 4;
    std::vector<double> scale(quads.size());
    for (size_t c = 0; c < quads.size(); c++) {
        double s = 1e30;
        for (int k = 0; k < 4; k++)
            s = std::min(s, cv::norm(quads[c][k] - quads[c][(k + 1) % 4]));
        scale[c] = s;
    }
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++) {
            if (a / 4 == b / 4)
                continue;
            double lim = 0.6 * std::min(scale[a / 4], scale[b / 4]);
            if (cv::norm(quads[a / 4][a % 4] - quads[b / 4][b % 4]) < lim)
                parent[find_root(parent, a)] = find_root(parent, b);
        }
    std::map<int, int> index;
    g.cells.resize(quads.size());
    for (int a = 0; a < n; a++) {
        int r = find_root(parent, a);
        auto it = index.find(r);
        if (it == index.end()) {
            it = index.emplace(r, static_cast<int>(g.crossings.size())).first;
            g.crossings.emplace_back(0, 0);
            g.corner_count.push_back(0);
        }
        g.cells[a / 4][a % 4] = it->second;
        g.crossings[it->second] += quads[a / 4][a % 4];
        g.corner_count[it->second]++;
    }
    for (size_t c = 0; c < g.crossings.size(); c++)
        g.crossings[c] /= g.corner_count[c];
    return g;
}

void propagate_labels(const CellGraph &graph, FaceLabels &labels, int max_u, int max_v)
{
    bool changed = true;
    while (changed && !labels.conflict) {
        changed = false;
        for (const std::array<int, 4> &cell : graph.cells) {
            for (int k = 0; k < 4; k++) {
                auto a = labels.assign.find(cell[k]), b = labels.assign.find(cell[(k + 1) % 4]);
                if (a == labels.assign.end() || b == labels.assign.end())
                    continue;
                cv::Point d = b->second - a->second;
                if (std::abs(d.x) + std::abs(d.y) != 1)
                    continue;
                cv::Point nrm(-d.y, d.x);
                cv::Point g2 = b->second + nrm, g3 = a->second + nrm;
                if (g2.x < 0 || g2.y < 0 || g3.x < 0 || g3.y < 0 || g2.x > max_u || g3.x > max_u ||
                    g2.y > max_v || g3.y > max_v)
                    continue;
                const int c2 = cell[(k + 2) % 4], c3 = cell[(k + 3) % 4];
                for (auto [c, gl] : {std::pair<int, cv::Point>{c2, g2}, std::pair<int, cv::Point>{c3, g3}}) {
                    auto it = labels.assign.find(c);
                    if (it == labels.assign.end()) {
                        labels.assign[c] = gl;
                        changed = true;
                    } else if (it->second != gl) {
                        labels.conflict = true;
                    }
                }
                break;
            }
        }
    }
}

} // namespace zc
