#include "detect/cells.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>

#include <opencv2/calib3d.hpp>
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

// The corner between sides k-1 and k of a quadrilateral contour: the intersection of lines
// fitted to the middle 60 % of each side's contour points. approxPolyDP's vertices are
// contour points, and blur rounds a cell's corners: at the acute corners of an oblique face
// the vertex sits several pixels back along the bisector, further from the crossing than
// the corners of the neighbouring cells and so not clustered with them. Falls back to the
// vertex when a side has too few points or the lines are nearly parallel.
struct SideLine {
    cv::Point2d p, d; // a point and the unit direction
    bool ok = false;
};

SideLine fit_side(const std::vector<cv::Point> &contour, int from, int to)
{
    const int n = static_cast<int>(contour.size());
    int len = (to - from + n) % n;
    SideLine s;
    if (len < 5)
        return s;
    int a = from + len / 5, b = from + len - len / 5;
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int m = 0;
    for (int i = a; i <= b; i++, m++) {
        const cv::Point &q = contour[i % n];
        sx += q.x;
        sy += q.y;
        sxx += double(q.x) * q.x;
        syy += double(q.y) * q.y;
        sxy += double(q.x) * q.y;
    }
    double mx = sx / m, my = sy / m, cxx = sxx / m - mx * mx, cyy = syy / m - my * my, cxy = sxy / m - mx * my;
    double phi = 0.5 * std::atan2(2 * cxy, cxx - cyy); // principal direction
    s.p = cv::Point2d(mx, my);
    s.d = cv::Point2d(std::cos(phi), std::sin(phi));
    s.ok = true;
    return s;
}

std::array<cv::Point2d, 4> refined_corners(const std::vector<cv::Point> &contour, const std::vector<cv::Point> &poly)
{
    std::array<cv::Point2d, 4> out;
    int idx[4];
    for (int k = 0; k < 4; k++) {
        out[k] = cv::Point2d(poly[k].x, poly[k].y);
        idx[k] = static_cast<int>(std::find(contour.begin(), contour.end(), poly[k]) - contour.begin());
        if (idx[k] >= static_cast<int>(contour.size()))
            return out;
    }
    // approxPolyDP keeps the contour's order; the sides run between consecutive vertices.
    SideLine side[4];
    for (int k = 0; k < 4; k++)
        side[k] = fit_side(contour, idx[k], idx[(k + 1) % 4]);
    for (int k = 0; k < 4; k++) {
        const SideLine &l1 = side[(k + 3) % 4], &l2 = side[k];
        double det = l1.d.x * (-l2.d.y) + l2.d.x * l1.d.y; // [d1 -d2] t = p2 - p1
        if (!l1.ok || !l2.ok || std::fabs(det) < 0.2)
            continue;
        cv::Point2d r = l2.p - l1.p;
        double t = (r.x * (-l2.d.y) + l2.d.x * r.y) / det;
        cv::Point2d c = l1.p + t * l1.d;
        double side_len = std::min(cv::norm(out[k] - out[(k + 1) % 4]), cv::norm(out[k] - out[(k + 3) % 4]));
        if (cv::norm(c - out[k]) < 0.5 * side_len)
            out[k] = c;
    }
    return out;
}

// Second clustering pass over the crossings fewer than four cells meet at. Where a thin
// cell (a face seen obliquely) meets fat ones (another face, across the cube's edge), the
// gap between their corners is set by the fat face's line width and can exceed 0.6 x the
// thin cell's edge, the first pass's bound, so the central point or an edge crossing is
// split in two. Two such clusters are joined when each is the other's nearest, they are
// closer than 0.6 x the larger of their cells' shortest edges, no cell has a corner in
// both (a cell's own corners are distinct crossings) and together they hold at most four
// corners (a grid crossing has four cells).
void join_incomplete_crossings(const std::vector<std::array<cv::Point2d, 4>> &quads, const std::vector<double> &scale,
                               std::vector<int> &parent)
{
    struct Cluster {
        cv::Point2d sum;
        int n = 0;
        double scale = 1e30;
        std::vector<int> cells;
    };
    std::map<int, Cluster> roots;
    for (int a = 0; a < static_cast<int>(parent.size()); a++) {
        Cluster &c = roots[find_root(parent, a)];
        c.sum += quads[a / 4][a % 4];
        c.n++;
        c.scale = std::min(c.scale, scale[a / 4]);
        c.cells.push_back(a / 4);
    }
    std::vector<int> open;
    for (const auto &[r, c] : roots)
        if (c.n < 4)
            open.push_back(r);
    auto dist = [&](int a, int b) { return cv::norm(roots[a].sum / roots[a].n - roots[b].sum / roots[b].n); };
    std::vector<int> nearest(open.size(), -1);
    for (size_t i = 0; i < open.size(); i++) {
        double best = 1e30;
        for (size_t j = 0; j < open.size(); j++)
            if (j != i && dist(open[i], open[j]) < best) {
                best = dist(open[i], open[j]);
                nearest[i] = static_cast<int>(j);
            }
    }
    for (size_t i = 0; i < open.size(); i++) {
        int j = nearest[i];
        if (j < static_cast<int>(i) || nearest[j] != static_cast<int>(i))
            continue; // each mutual pair once
        const Cluster &A = roots[open[i]], &B = roots[open[j]];
        bool shared_cell = false;
        for (int c : A.cells)
            shared_cell = shared_cell || std::find(B.cells.begin(), B.cells.end(), c) != B.cells.end();
        if (!shared_cell && A.n + B.n <= 4 && dist(open[i], open[j]) < 0.6 * std::max(A.scale, B.scale))
            parent[find_root(parent, open[i])] = find_root(parent, open[j]);
    }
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
    cv::findContours(dark, contours, hier, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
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
        std::array<cv::Point2d, 4> q = refined_corners(contours[i], poly);
        for (int k = 0; k < 4; k++)
            q[k].y = (H - 1) - q[k].y;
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
    join_incomplete_crossings(quads, scale, parent);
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

cv::Mat local_homography(const LabelPositions &pos, cv::Point label, int reach)
{
    std::vector<cv::Point2d> uv, xy;
    int umin = INT_MAX, umax = INT_MIN, vmin = INT_MAX, vmax = INT_MIN;
    for (auto it = pos.lower_bound({label.x - reach, INT_MIN}); it != pos.end() && it->first.first <= label.x + reach;
         ++it) {
        const auto &[u, v] = it->first;
        if (std::abs(v - label.y) > reach || (u == label.x && v == label.y))
            continue;
        uv.emplace_back(u, v);
        xy.push_back(it->second);
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
    }
    if (uv.size() < 3 || umin == umax || vmin == vmax)
        return cv::Mat();
    if (uv.size() == 3) { // not on one grid line, so not collinear: the affine map
        cv::Point2f a[3], b[3];
        for (int i = 0; i < 3; i++) {
            a[i] = cv::Point2f(static_cast<float>(uv[i].x), static_cast<float>(uv[i].y));
            b[i] = cv::Point2f(static_cast<float>(xy[i].x), static_cast<float>(xy[i].y));
        }
        cv::Mat A = cv::getAffineTransform(a, b), H = cv::Mat::eye(3, 3, CV_64F);
        A.copyTo(H.rowRange(0, 2));
        return H;
    }
    return cv::findHomography(uv, xy, 0);
}

cv::Point2d label_to_image(const cv::Mat &H, cv::Point2d l)
{
    const double *h = H.ptr<double>();
    double w = h[6] * l.x + h[7] * l.y + h[8];
    return cv::Point2d((h[0] * l.x + h[1] * l.y + h[2]) / w, (h[3] * l.x + h[4] * l.y + h[5]) / w);
}

cv::Point2d image_to_label(const cv::Mat &H, cv::Point2d xy)
{
    cv::Mat Hi = H.inv();
    return label_to_image(Hi, xy);
}

void propagate_labels(const CellGraph &graph, FaceLabels &labels, int max_u, int max_v)
{
    LabelPositions pos;
    for (const auto &[c, l] : labels.assign)
        pos.emplace(std::make_pair(l.x, l.y), graph.crossings[c]);
    bool changed = true;
    while (changed) {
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
                const cv::Point g[2] = {b->second + nrm, a->second + nrm};
                const int c[2] = {cell[(k + 2) % 4], cell[(k + 3) % 4]};
                bool inside = true, fresh = false, consistent = true;
                for (int i = 0; i < 2; i++) {
                    inside = inside && g[i].x >= 0 && g[i].y >= 0 && g[i].x <= max_u && g[i].y <= max_v;
                    auto it = labels.assign.find(c[i]);
                    if (it == labels.assign.end())
                        fresh = true;
                    else if (it->second != g[i])
                        consistent = false;
                }
                if (!inside || !fresh || !consistent)
                    break;
                bool checked = true;
                for (int i = 0; i < 2 && checked; i++) {
                    if (labels.assign.count(c[i]))
                        continue; // already labelled g[i]
                    cv::Mat H = local_homography(pos, g[i]);
                    checked = !H.empty() && cv::norm(image_to_label(H, graph.crossings[c[i]]) -
                                                      cv::Point2d(g[i].x, g[i].y)) < 0.3;
                }
                if (!checked)
                    break;
                for (int i = 0; i < 2; i++)
                    if (labels.assign.emplace(c[i], g[i]).second) {
                        pos.emplace(std::make_pair(g[i].x, g[i].y), graph.crossings[c[i]]);
                        changed = true;
                    }
                break;
            }
        }
    }
}

} // namespace zc
