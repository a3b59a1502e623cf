#include "detect/detect.h"
#include "io/image_codec.h"
#include "io/limits.h"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sys/stat.h>

#include <opencv2/calib3d.hpp>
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
    if (size_t(st.st_size) > io::input_limits().max_input_bytes)
        throw InputError(path + ": " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                         std::to_string(io::input_limits().max_input_bytes) + " (raise it with --max-input-bytes)");
    // libpng / libjpeg-turbo / PGM (io/image_codec.h): the pixel count is checked from the
    // header before anything is decoded (a 20000 x 20000 image would take seconds and gigabytes).
    return io::read_grey_image(path, io::input_limits().max_image_pixels);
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
// off), which start from the position predicted by the homography of the fitted crossings
// within two steps (label space). Every fit is kept only when it lands within 0.3 steps, in
// label space, of its label as seen through the homography of its neighbours within two
// steps (itself left out: the detected crossings in the first pass, the fitted ones in the
// second): a crossing given a wrong label is a whole step off its neighbours' prediction,
// so this is what keeps a labelling error, or a fit caught by a neighbouring line, from
// becoming a misidentified point. A point with too few neighbours to check is rejected.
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
    LabelPositions detected, fitted; // label -> detected crossing / fitted centre
    for (const auto &[label, pc] : parts)
        detected[label] = pc.sum / pc.n;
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
            const cv::Point l(label.first, label.second);
            cv::Mat H = local_homography(pass == 0 ? detected : fitted, l);
            cv::Point2d start = pc.sum / pc.n;
            if (pass == 1 && !H.empty())
                start = label_to_image(H, l);
            Observation o;
            o.image = name;
            o.point = id;
            o.X = t.points[k].X[0];
            o.Y = t.points[k].X[1];
            o.Z = t.points[k].X[2];
            o.x = start.x;
            o.y = start.y;
            const char *why = H.empty() ? "no labelled neighbours to check it" : nullptr;
            CrossFit f;
            if (!why && opt.refine) {
                CrossFitOptions fo = opt.fit;
                fo.half_window = std::min(fo.half_window, std::max(4, static_cast<int>(0.8 * pc.scale - 1)));
                f = fit_cross(image, start.x, start.y, fo);
                // Accepted near the crossing, with a sigma a cross fit reaches (0.002-0.1 px;
                // a window holding other lines or a fold: 0.3 px and more).
                bool near = std::hypot(f.x - start.x, f.y - start.y) <= std::max(1.5, 0.1 * pc.scale);
                why = !f.ok          ? f.why.c_str()
                      : !near        ? "fit far from the crossing"
                      : f.sigma > 0.25 ? "fit too uncertain"
                                     : nullptr;
                o.x = f.x;
                o.y = f.y;
                o.sigma = std::max(f.sigma, 1e-6);
            }
            if (!why && cv::norm(image_to_label(H, cv::Point2d(o.x, o.y)) - cv::Point2d(l.x, l.y)) > 0.3)
                why = "off its neighbours' grid";
            if (why) {
                det.rejected.push_back(start);
                det.rejected_why.push_back(id + ": " + why);
                continue;
            }
            fitted[label] = cv::Point2d(o.x, o.y);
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

// One face's cell at the central point J is sometimes not found (bounded there by the
// half-width edge lines, its corner at J is the most rounded by the blur) while its
// neighbours on that face are. J then keeps two cells, A and B, on both sides of their
// shared edge, and the lost cell's other corners are still there: A's and B's other
// neighbours of J, e1 and e2, and the crossing Q next to e1 or e2 through cells not at J
// (that face's cells along the two edges) where the parallelogram J, e1, e2 puts it. The
// cell (J, e1, Q, e2) is restored when it is a convex quadrilateral and e1, e2 and Q are
// each a corner of at least two found cells (real crossings of that face: around a second
// oblique face, poorly clustered single corners could otherwise complete a false
// junction). On the target's straight outline, where two cells also share an edge at one
// crossing, e1 and e2 lie on opposite sides of J along the outline and the parallelogram
// puts its fourth corner back on J itself, so nothing is made up there. Only a single
// candidate in the image is restored, and only when no three-cell junction was found.
void restore_lost_junction_cell(CellGraph &g, std::vector<std::vector<int>> &cells_at)
{
    auto corner = [&](int c, int x) {
        for (int k = 0; k < 4; k++)
            if (g.cells[c][k] == x)
                return k;
        return -1;
    };
    std::vector<std::array<int, 4>> found;
    for (size_t x = 0; x < g.crossings.size(); x++) {
        if (cells_at[x].size() != 2)
            continue;
        const int X = static_cast<int>(x), A = cells_at[x][0], B = cells_at[x][1];
        const int ka = corner(A, X), kb = corner(B, X);
        // counter-clockwise cells on both sides of the shared edge: the corner after J in
        // one is the corner before J in the other
        int e1, e2;
        if (g.cells[A][(ka + 1) % 4] == g.cells[B][(kb + 3) % 4]) {
            e1 = g.cells[A][(ka + 3) % 4];
            e2 = g.cells[B][(kb + 1) % 4];
        } else if (g.cells[A][(ka + 3) % 4] == g.cells[B][(kb + 1) % 4]) {
            e1 = g.cells[A][(ka + 1) % 4];
            e2 = g.cells[B][(kb + 3) % 4];
        } else {
            continue;
        }
        auto next_to = [&](int e) {
            std::set<int> out;
            for (int c : cells_at[e]) {
                if (corner(c, X) >= 0)
                    continue;
                int k = corner(c, e);
                out.insert(g.cells[c][(k + 1) % 4]);
                out.insert(g.cells[c][(k + 3) % 4]);
            }
            return out;
        };
        // Q: next to e1 or e2 (the lost cell's neighbour on one side may be lost too) and
        // where the parallelogram on J, e1, e2 puts it, within 0.35 of its shorter side
        std::set<int> next = next_to(e1), n2 = next_to(e2);
        next.insert(n2.begin(), n2.end());
        const cv::Point2d pj = g.crossings[X], p1 = g.crossings[e1], p2 = g.crossings[e2];
        const double tol = 0.35 * std::min(cv::norm(p1 - pj), cv::norm(p2 - pj));
        std::vector<int> common;
        for (int q : next)
            if (q != X && q != e1 && q != e2 && cv::norm(g.crossings[q] - (p1 + p2 - pj)) < tol &&
                g.corner_count[q] >= 2 && g.corner_count[e1] >= 2 && g.corner_count[e2] >= 2)
                common.push_back(q);
        if (common.size() != 1)
            continue;
        std::array<int, 4> cell = {X, e1, common[0], e2};
        double cross[4];
        for (int k = 0; k < 4; k++) {
            cv::Point2d u = g.crossings[cell[(k + 1) % 4]] - g.crossings[cell[k]],
                        v = g.crossings[cell[(k + 2) % 4]] - g.crossings[cell[(k + 1) % 4]];
            cross[k] = u.x * v.y - u.y * v.x;
        }
        bool ccw = cross[0] > 0 && cross[1] > 0 && cross[2] > 0 && cross[3] > 0;
        bool cw = cross[0] < 0 && cross[1] < 0 && cross[2] < 0 && cross[3] < 0;
        if (!ccw && !cw)
            continue;
        if (cw)
            std::swap(cell[1], cell[3]);
        found.push_back(cell);
    }
    // Only a single, unambiguous one: around a second face seen obliquely, unclustered
    // corners make other two-cell crossings that could be completed into a false junction.
    if (found.size() != 1)
        return;
    g.cells.push_back(found[0]);
    g.has_hole.push_back(false);
    for (int k = 0; k < 4; k++) {
        cells_at[found[0][k]].push_back(static_cast<int>(g.cells.size() - 1));
        g.corner_count[found[0][k]]++;
    }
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
    // The central point: a crossing of three cells that pairwise share a second crossing
    // (the first crossing along each edge), the one nearest the image centre; when there
    // is none, once more after restore_lost_junction_cell. A face seen so obliquely that
    // all its cells near J are lost leaves two cells there, as on the outline of the
    // target and around lost cells inside a face: the central point is then not told apart
    // safely from those (tried: the sector left by the lost face, under 180 degrees,
    // overlaps the straight outline's once corners are off by a pixel), so the image is
    // reported as "no target found" rather than risk a wrong identification.
    int J = -1;
    int edge[3] = {-1, -1, -1}; // the crossings next to J along the three edges
    for (int attempt = 0; attempt < 2 && J < 0; attempt++) {
        if (attempt == 1)
            restore_lost_junction_cell(g, cells_at);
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
                for (int p = 0; p < 3; p++)
                    edge[p] = e[p];
            }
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

} // namespace zc
