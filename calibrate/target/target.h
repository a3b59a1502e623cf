// Calibration targets (paper sections 4.3, 5, 6.1.2): their geometry, their appearance
// for the renderer, and the TARGET.yaml file that carries both.
//
// Kinds
//   cube        three orthogonal faces X=0, Y=0, Z=0, each [0,S]^2 mm, forming the inside
//               corner of a cube (the KTH cube: 0.4 m or 0.15 m). White lines on black, at
//               u = k*spacing (k = 0, 1, ...) on every face, the k = 0 lines running along the
//               cube's edges, so the three edges meet at the origin in a three-branch junction.
//               Control points: the interior crossings (k, l >= 1, inside the face), id
//               "<face>_<k>_<l>" with face XY (u=X, v=Y), YZ (u=Y, v=Z), ZX (u=Z, v=X).
//               The camera is expected in the positive octant (in front of all three faces).
//   grid        flat white line grid on black, rows x cols crossings at (j*s, i*s, 0), the lines
//               running one spacing past the outer crossings, on a plate 2 spacings wider; a white
//               dot in the centre of the cell whose lower-left crossing is (rows/2-1, cols/2-1)
//               (section 6.1.2). Id "<i>_<j>".
//   chessboard  rows x cols INNER corners at (j*s, i*s, 0), OpenCV's order (index i*cols+j,
//               patternSize (cols, rows)); the square between corners (0,0) and (1,1) is
//               black, a white margin of one square surrounds the board. Id "<i>_<j>".
//   circles     black circles on white, rows x cols at (j*s, i*s, 0), OpenCV's order.
//   acircles    OpenCV's asymmetric grid with patternSize (cols, rows): point (i, j) at
//               ((2j + i mod 2)*s, i*s, 0), index i*cols+j. Id "<i>_<j>".
// World coordinates in mm (right-handed, docs/model.md).
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

namespace zc {

enum class TargetKind { cube, grid, chessboard, circles, acircles };

// "cube", "grid", ... ; kind_from_name throws zc::UsageError for an unknown name.
const char *kind_name(TargetKind kind);
TargetKind kind_from_name(const std::string &name);

using Vec3 = std::array<double, 3>;

struct ControlPoint {
    std::string id;
    Vec3 X{};      // world, mm
    int face = 0;  // index into Target::faces
    int row = 0;   // grid row i (cube: l, along the face's v axis)
    int col = 0;   // grid column j (cube: k, along the face's u axis)
};

// A planar piece of the target: points O + u U + v V for u in [umin, umax], v in [vmin, vmax].
struct Face {
    std::string name;
    Vec3 O{}, U{}, V{};
    double umin = 0, umax = 0, vmin = 0, vmax = 0;
};

// Parameters of `zoomcal target` (mm). Zero means "the kind's default" (see make_target).
struct TargetParams {
    int rows = 0, cols = 0;
    double spacing = 0;     // line / square / circle spacing
    double line_width = 0;  // cube, grid: width of the white lines
    double feature = 0;     // grid: centre dot radius; circles, acircles: circle radius
    double size = 0;        // cube: edge length S
};

struct Target {
    TargetKind kind = TargetKind::grid;
    TargetParams params; // every field filled (defaults resolved)
    std::vector<Face> faces;
    std::vector<ControlPoint> points;

    // Reflectance (0 black .. 1 white) at face coordinates (u, v) of faces[face]; the
    // caller has checked that (u, v) is inside the face's extent.
    double reflectance(int face, double u, double v) const;
    // Index of the point with this id, or -1.
    int find(const std::string &id) const;
    // World point of face coordinates (u, v).
    Vec3 face_point(int face, double u, double v) const;
};

// Builds a target; unset parameters take these defaults:
//   cube: size 400, spacing 50, line width 4 (rows/cols ignored)
//   grid: 9 x 11, spacing 20, line width 2, dot radius spacing/4
//   chessboard: 6 x 9 inner corners, spacing 20
//   circles: 4 x 5, spacing 20, radius 0.3 spacing; acircles: 11 x 4, spacing 20, radius 0.35 spacing
// Throws zc::UsageError for a size that cannot be built (rows/cols < 2, or < 3 for the grid's
// dot; non-positive lengths; a line or circle wider than its spacing allows).
Target make_target(TargetKind kind, TargetParams params);

// TARGET.yaml (OpenCV FileStorage YAML): kind, the parameters, and every control point as
// {id, X, Y, Z} in mm. format_target/write_target produce it; write_target throws
// zc::InputError if the file cannot be written.
std::string format_target(const Target &target);
void write_target(const std::string &path, const Target &target);

// Parses TARGET.yaml text: the subset format_target writes (top-level "key: value" lines,
// "points:" with one "- { id: ..., X: ..., Y: ..., Z: ... }" line per point, comments),
// read by zoomcal's own line parser, not OpenCV's (which can loop forever on malformed
// input). The geometry is rebuilt from kind and parameters; the points listed in the file
// then override the coordinates of the points with those ids (so a measured target can be
// described). Throws zc::InputError naming `source`, the line and the field for: a line that
// is not of that form, an unknown or repeated field, a missing or unknown kind, a missing,
// non-numeric or out-of-range parameter, a point without id or with a missing or non-finite
// coordinate, an id the kind does not have, a repeated id.
Target parse_target(const std::string &text, const std::string &source);
Target read_target(const std::string &path);

} // namespace zc
