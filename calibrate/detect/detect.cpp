#include "detect/detect.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sys/stat.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "detect/cells.h"
#include "detect/opencv_targets.h"

namespace zc {

cv::Mat detection_grey(const cv::Mat &image, const std::string &name)
{
    if (image.empty())
        throw InputError(name + ": empty image");
    cv::Mat g = image;
    if (g.channels() == 3)
        cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
    else if (g.channels() == 4)
        cv::cvtColor(g, g, cv::COLOR_BGRA2GRAY);
    else if (g.channels() != 1)
        throw InputError(name + ": unsupported number of channels");
    if (g.depth() == CV_16U)
        g.convertTo(g, CV_8U, 1.0 / 256);
    else if (g.depth() != CV_8U)
        throw InputError(name + ": unsupported pixel depth (8- or 16-bit images only)");
    return g;
}

cv::Mat read_image(const std::string &path)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        throw InputError(path + ": cannot open (no such file)");
    if (!S_ISREG(st.st_mode))
        throw InputError(path + ": not a regular file");
    if (st.st_size == 0)
        throw InputError(path + ": empty file");
    std::ifstream probe(path, std::ios::binary);
    if (!probe)
        throw InputError(path + ": cannot open for reading");
    cv::Mat img;
    try {
        img = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception &e) {
        throw InputError(path + ": image decoder error: " + e.err);
    }
    if (img.empty())
        throw InputError(path + ": cannot decode image (truncated, corrupt or not an image)");
    return img;
}

namespace {

// Crossing spacing around crossing c: the shortest edge of the cells meeting there.
std::vector<double> crossing_scales(const CellGraph &g)
{
    std::vector<double> s(g.crossings.size(), 1e30);
    for (const auto &cell : g.cells)
        for (int k = 0; k < 4; k++) {
            double L = cv::norm(g.crossings[cell[k]] - g.crossings[cell[(k + 1) % 4]]);
            s[cell[k]] = std::min(s[cell[k]], L);
            s[cell[(k + 1) % 4]] = std::min(s[cell[(k + 1) % 4]], L);
        }
    return s;
}

// A labelling may give two crossings the same label only when they are one crossing whose
// corners did not cluster (closer than 0.8 x the local cell edge: two crossings really one
// step apart are a whole edge apart); otherwise the walk is wrong.
bool labels_consistent(const CellGraph &g, const FaceLabels &f)
{
    std::vector<double> scale = crossing_scales(g);
    std::map<std::pair<int, int>, int> seen;
    for (const auto &kv : f.assign) {
        auto [it, fresh] = seen.insert({{kv.second.x, kv.second.y}, kv.first});
        if (!fresh && cv::norm(g.crossings[it->second] - g.crossings[kv.first]) >
                          std::max(3.0, 0.8 * std::max(scale[it->second], scale[kv.first])))
            return false;
    }
    return true;
}

// Fits every labelled crossing of one face that is a control point, in two passes: first
// the crossings seen by all four cells (their start, the mean of the cells' corners, is
// within ~1 px), then the others (at the target's border the corners are up to a line width
// off): those start from, and must land near, the position predicted by a homography of
// the fitted crossings within two steps (label space), when there are four of them.
void fit_face(const cv::Mat &image, const Target &t, int face, const CellGraph &g, const FaceLabels &labels,
              const std::string &name, const DetectOptions &opt, std::map<int, Observation> &found, Detection &det)
{
    std::vector<double> scale = crossing_scales(g);
    // A crossing split in two (labels_consistent) starts from the mean of its parts.
    struct Parts {
        cv::Point2d sum;
        int n = 0, corners = 0;
        double scale = 1e30;
    };
    std::map<std::pair<int, int>, Parts> parts;
    for (const auto &kv : labels.assign) {
        Parts &pc = parts[{kv.second.x, kv.second.y}];
        pc.sum += g.crossings[kv.first];
        pc.n++;
        pc.corners += g.corner_count[kv.first];
        pc.scale = std::min(pc.scale, scale[kv.first]);
    }
    std::map<std::pair<int, int>, cv::Point2d> fitted; // label -> fitted centre
    for (int pass = 0; pass < 2; pass++)
        for (const auto &[label, pc] : parts) {
            if ((pass == 0) != (pc.corners >= 4))
                continue;
            std::string id = t.kind == TargetKind::cube
                                 ? t.faces[face].name + "_" + std::to_string(label.first) + "_" + std::to_string(label.second)
                                 : std::to_string(label.second) + "_" + std::to_string(label.first);
            int k = t.find(id);
            if (k < 0)
                continue; // an edge or border crossing, not a control point
            cv::Point2d start = pc.sum / pc.n;
            double allowed = std::max(1.5, 0.1 * pc.scale);
            bool predicted = pass == 0;
            if (pass == 1) {
                std::vector<cv::Point2d> uv, xy;
                for (const auto &[l2, p2] : fitted)
                    if (std::abs(l2.first - label.first) <= 2 && std::abs(l2.second - label.second) <= 2) {
                        uv.emplace_back(l2.first, l2.second);
                        xy.push_back(p2);
                    }
                if (uv.size() >= 4) {
                    cv::Mat H = cv::findHomography(uv, xy, 0);
                    if (!H.empty()) {
                        std::vector<cv::Point2d> in{cv::Point2d(label.first, label.second)}, out;
                        cv::perspectiveTransform(in, out, H);
                        start = out[0];
                        predicted = true;
                    }
                }
            }
            Observation o;
            o.image = name;
            o.point = id;
            o.X = t.points[k].X[0];
            o.Y = t.points[k].X[1];
            o.Z = t.points[k].X[2];
            o.x = start.x;
            o.y = start.y;
            if (opt.refine) {
                CrossFitOptions fo = opt.fit;
                fo.half_window = std::min(fo.half_window, std::max(4, static_cast<int>(0.8 * pc.scale - 1)));
                CrossFit f = fit_cross(image, start.x, start.y, fo);
                // Accepted near the (predicted) crossing, with a sigma a cross fit reaches
                // (0.002-0.1 px; a window holding other lines or a fold: 0.3 px and more).
                bool near = predicted && std::hypot(f.x - start.x, f.y - start.y) <= allowed;
                if (!f.ok || !near || f.sigma > 0.25) {
                    det.rejected.push_back(start);
                    det.rejected_why.push_back(id + ": " + (!f.ok ? f.why : !predicted ? "no fitted neighbours to check it"
                                                                   : !near ? "fit far from the crossing"
                                                                           : "fit too uncertain"));
                    continue;
                }
                o.x = f.x;
                o.y = f.y;
                o.sigma = std::max(f.sigma, 1e-6);
                fitted[label] = cv::Point2d(f.x, f.y);
            }
            found[k] = o;
        }
}

void detect_grid(const cv::Mat &image, const cv::Mat &grey, const Target &t, const std::string &name,
                 const DetectOptions &opt, std::map<int, Observation> &found, Detection &det)
{
    CellGraph g = find_cells(grey);
    int dot = -1, dots = 0;
    for (size_t c = 0; c < g.cells.size(); c++)
        if (g.has_hole[c]) {
            dot = static_cast<int>(c);
            dots++;
        }
    if (dots != 1)
        throw InputError(name + ": no target found (" + std::to_string(dots) +
                         " candidate centre-dot cells, expected exactly one)");
    // The dot cell's lower edge: the counter-clockwise edge closest to the image's +x.
    const auto &cell = g.cells[dot];
    int k0 = 0;
    double best = -2;
    for (int k = 0; k < 4; k++) {
        cv::Point2d d = g.crossings[cell[(k + 1) % 4]] - g.crossings[cell[k]];
        double c = d.x / std::max(1e-9, cv::norm(d));
        if (c > best) {
            best = c;
            k0 = k;
        }
    }
    const int ic = t.params.rows / 2 - 1, jc = t.params.cols / 2 - 1;
    FaceLabels labels;
    const cv::Point seed[4] = {{jc, ic}, {jc + 1, ic}, {jc + 1, ic + 1}, {jc, ic + 1}};
    for (int k = 0; k < 4; k++)
        labels.assign[cell[(k0 + k) % 4]] = seed[k];
    propagate_labels(g, labels, t.params.cols - 1, t.params.rows - 1);
    if (labels.conflict || !labels_consistent(g, labels))
        throw InputError(name + ": no target found (inconsistent grid identification)");
    fit_face(image, t, 0, g, labels, name, opt, found, det);
}

void detect_cube(const cv::Mat &image, const cv::Mat &grey, const Target &t, const std::string &name,
                 const DetectOptions &opt, std::map<int, Observation> &found, Detection &det)
{
    CellGraph g = find_cells(grey);
    std::vector<std::vector<int>> cells_at(g.crossings.size());
    for (size_t c = 0; c < g.cells.size(); c++)
        for (int k = 0; k < 4; k++)
            cells_at[g.cells[c][k]].push_back(static_cast<int>(c));
    // The crossing next to J in cell c along its edges: the corners before and after J.
    auto neighbours = [&](int c, int J, int &a, int &b) {
        for (int k = 0; k < 4; k++)
            if (g.cells[c][k] == J) {
                a = g.cells[c][(k + 1) % 4];
                b = g.cells[c][(k + 3) % 4];
                return true;
            }
        return false;
    };
    const cv::Point2d centre((grey.cols - 1) / 2.0, (grey.rows - 1) / 2.0);
    int J = -1;
    int edge[3] = {-1, -1, -1}; // crossings along the three edges, in the order of cells (0,1), (1,2), (2,0)
    std::vector<int> jcells;
    double best = 1e30;
    for (size_t x = 0; x < g.crossings.size(); x++) {
        if (cells_at[x].size() != 3)
            continue;
        const std::vector<int> &cs = cells_at[x];
        int e[3];
        bool ok = true;
        for (int p = 0; p < 3 && ok; p++) {
            int a1 = -1, b1 = -2, a2 = -3, b2 = -4;
            neighbours(cs[p], static_cast<int>(x), a1, b1);
            neighbours(cs[(p + 1) % 3], static_cast<int>(x), a2, b2);
            e[p] = (a1 == a2 || a1 == b2) ? a1 : ((b1 == a2 || b1 == b2) ? b1 : -1);
            ok = e[p] >= 0;
        }
        double d = cv::norm(g.crossings[x] - centre);
        if (ok && d < best) {
            best = d;
            J = static_cast<int>(x);
            jcells = cs;
            for (int p = 0; p < 3; p++)
                edge[p] = e[p];
        }
    }
    if (J < 0)
        throw InputError(name + ": no target found (no three-branch central point of a cube)");
    // Z: the edge pointing most upward; X and Y follow counter-clockwise.
    double ang[3], up[3];
    int z = 0;
    for (int p = 0; p < 3; p++) {
        cv::Point2d d = g.crossings[edge[p]] - g.crossings[J];
        ang[p] = std::atan2(d.y, d.x);
        up[p] = d.y / std::max(1e-9, cv::norm(d));
        if (up[p] > up[z])
            z = p;
    }
    auto ccw_from = [&](int from, int p) {
        double a = ang[p] - ang[from];
        while (a <= 0)
            a += 2 * M_PI;
        return a;
    };
    int o1 = (z + 1) % 3, o2 = (z + 2) % 3;
    int ex = ccw_from(z, o1) < ccw_from(z, o2) ? o1 : o2, ey = ex == o1 ? o2 : o1;
    const int EX = edge[ex], EY = edge[ey], EZ = edge[z];
    const int nmax = static_cast<int>(std::floor(t.params.size / t.params.spacing + 1e-9));
    // faces XY (u=X, v=Y), YZ (u=Y, v=Z), ZX (u=Z, v=X)
    const int seeds[3][2] = {{EX, EY}, {EY, EZ}, {EZ, EX}};
    // World axis (0 X, 1 Y, 2 Z) of each face's u and v.
    const int axis_u[3] = {0, 1, 2}, axis_v[3] = {1, 2, 0};
    FaceLabels labels[3];
    for (int f = 0; f < 3; f++) {
        labels[f].assign[J] = {0, 0};
        labels[f].assign[seeds[f][0]] = {1, 0};
        labels[f].assign[seeds[f][1]] = {0, 1};
    }
    // Walk each face; then hand the crossings on the cube's edges over to the faces that
    // share them (a face seen at a grazing angle may be reached only from its edges), and
    // walk again. A crossing with world index i (i[normal] = 0 on face f) is (i[u_f], i[v_f]).
    for (int round = 0; round < 3; round++) {
        for (int f = 0; f < 3; f++)
            propagate_labels(g, labels[f], nmax, nmax);
        for (int f = 0; f < 3; f++)
            for (int h = 0; h < 3; h++) {
                if (h == f)
                    continue;
                const int normal_f = 3 - axis_u[f] - axis_v[f];
                for (const auto &[c, l] : std::map<int, cv::Point>(labels[h].assign)) {
                    int idx[3] = {0, 0, 0};
                    idx[axis_u[h]] = l.x;
                    idx[axis_v[h]] = l.y;
                    if (idx[normal_f] != 0)
                        continue;
                    cv::Point lf(idx[axis_u[f]], idx[axis_v[f]]);
                    auto it = labels[f].assign.find(c);
                    if (it == labels[f].assign.end())
                        labels[f].assign[c] = lf;
                    else if (it->second != lf)
                        labels[f].conflict = true;
                }
            }
    }
    for (int f = 0; f < 3; f++) {
        if (labels[f].conflict || !labels_consistent(g, labels[f])) {
            det.rejected_why.push_back("face " + t.faces[f].name + ": inconsistent identification, dropped");
            continue;
        }
        fit_face(image, t, f, g, labels[f], name, opt, found, det);
    }
}

// Control points of each face predicted through the homography of the identified ones, in
// view and not identified.
void find_missing(const Target &t, const std::map<int, Observation> &found, const cv::Size &size, Detection &det)
{
    for (size_t f = 0; f < t.faces.size(); f++) {
        std::vector<cv::Point2d> uv, xy;
        const Face &face = t.faces[f];
        auto face_uv = [&](const Vec3 &X) {
            double u = 0, v = 0;
            for (int a = 0; a < 3; a++) {
                u += (X[a] - face.O[a]) * face.U[a];
                v += (X[a] - face.O[a]) * face.V[a];
            }
            return cv::Point2d(u, v);
        };
        for (const auto &kv : found)
            if (t.points[kv.first].face == static_cast<int>(f)) {
                uv.push_back(face_uv(t.points[kv.first].X));
                xy.emplace_back(kv.second.x, kv.second.y);
            }
        if (uv.size() < 4)
            continue;
        cv::Mat H = cv::findHomography(uv, xy, 0);
        if (H.empty())
            continue;
        std::vector<cv::Point2d> all, proj;
        std::vector<int> idx;
        for (size_t k = 0; k < t.points.size(); k++)
            if (t.points[k].face == static_cast<int>(f) && !found.count(static_cast<int>(k))) {
                all.push_back(face_uv(t.points[k].X));
                idx.push_back(static_cast<int>(k));
            }
        if (all.empty())
            continue;
        cv::perspectiveTransform(all, proj, H);
        for (const cv::Point2d &p : proj)
            if (p.x >= 0 && p.y >= 0 && p.x <= size.width - 1 && p.y <= size.height - 1)
                det.missing.push_back(p);
    }
}

} // namespace

Detection detect_target(const cv::Mat &image, const Target &t, const std::string &name, const DetectOptions &opt)
{
    cv::Mat grey = detection_grey(image, name);
    cv::Mat fit_image = image.channels() == 1 ? image : grey;
    Detection det;
    std::map<int, Observation> found;
    switch (t.kind) {
    case TargetKind::grid:
        detect_grid(fit_image, grey, t, name, opt, found, det);
        break;
    case TargetKind::cube:
        detect_cube(fit_image, grey, t, name, opt, found, det);
        break;
    case TargetKind::chessboard:
        detect_chessboard(fit_image, grey, t, name, opt.refine, found);
        break;
    case TargetKind::circles:
    case TargetKind::acircles:
        detect_circle_grid(grey, t, name, opt.refine, found);
        break;
    }
    if (found.empty())
        throw InputError(name + ": no target found (no control point identified)");
    for (const auto &kv : found)
        det.points.push_back(kv.second);
    find_missing(t, found, grey.size(), det);
    return det;
}

void write_overlay(const std::string &path, const cv::Mat &image, const Detection &det)
{
    cv::Mat g = detection_grey(image, path), out;
    cv::cvtColor(g, out, cv::COLOR_GRAY2BGR);
    const int H = out.rows;
    auto pix = [H](double x, double y) { return cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround((H - 1) - y))); };
    for (const Observation &o : det.points) {
        cv::drawMarker(out, pix(o.x, o.y), cv::Scalar(0, 255, 0), cv::MARKER_CROSS, 9, 1);
        cv::putText(out, o.point, pix(o.x, o.y) + cv::Point(3, -3), cv::FONT_HERSHEY_PLAIN, 0.6, cv::Scalar(0, 200, 0));
    }
    for (const cv::Point2d &p : det.rejected)
        cv::circle(out, pix(p.x, p.y), 5, cv::Scalar(0, 0, 255), 1);
    for (const cv::Point2d &p : det.missing)
        cv::drawMarker(out, pix(p.x, p.y), cv::Scalar(0, 255, 255), cv::MARKER_SQUARE, 8, 1);
    bool ok = false;
    try {
        ok = cv::imwrite(path, out);
    } catch (const cv::Exception &e) {
        throw InputError(path + ": cannot write overlay: " + e.err);
    }
    if (!ok)
        throw InputError(path + ": cannot write overlay");
}

} // namespace zc
