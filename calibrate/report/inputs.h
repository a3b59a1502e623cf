// The report's inputs, each read by one function that tolerates missing optional keys:
//
//   RESULT.yaml of `zoomcal calibrate` (cv::FileStorage). Keys read:
//     required  intrinsics {fx fy x0 y0} (a1 a2 a3 p1 p2 p3 default 0), image_width and
//               image_height (or opencv.image_width / opencv.image_height)
//     optional  zoomcal_version, source, converged, iterations, r0 (default 200),
//               intrinsics_sigma {...}, fixed [...], sigma0, rms, equations, unknowns,
//               redundancy, relative_redundancy, parameters [...], correlation (matrix),
//               images [{name, Tx Ty Tz, alpha beta gamma (deg), rms, points}],
//               residuals [{image, point, vx, vy, redundancy_x, redundancy_y, w_x, w_y}],
//               removed_blunders [{image, point, w, vx, vy}]
//   PP.yaml of `zoomcal principal-point`: x0, y0 (required); sigma_x0, sigma_y0, covariance
//               (2 x 2 px^2), sigma0, source (optional).
//   OBS.csv, GRID.csv and the .zct table through their own parsers (io/observations.h,
//   table/grid.h, lib's zoomcal/table.h).
// Pixels in the paper's o-xy (origin lower-left, y up), world coordinates in mm.
// Every error is a zc::InputError naming the file and the key (or line) and what is wrong.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <map>
#include <string>
#include <vector>

#include "io/observations.h"
#include "table/grid.h"

namespace zc::report {

struct ResultImage {
    std::string name;
    double T[3] = {0, 0, 0};      // optical centre, world mm
    double angles[3] = {0, 0, 0}; // alpha, beta, gamma, degrees
    bool has_pose = false;
    double rms = NAN;             // px
    int points = 0;
};

struct ResultResidual {
    std::string image, point;
    double vx = 0, vy = 0;             // px
    double rx = NAN, ry = NAN;         // redundancy numbers (0..1), NaN when absent
    double wx = NAN, wy = NAN;         // w-test statistics
};

struct ResultBlunder {
    std::string image, point;
    double w = NAN, vx = NAN, vy = NAN;
};

struct Result {
    std::string path, version, source;
    bool has_converged = false, converged = false;
    int iterations = -1;
    int width = 0, height = 0; // px
    double r0 = 200;           // px
    std::map<std::string, double> intrinsics, sigma; // by name (x0 y0 a1 a2 a3 p1 p2 p3 fx fy)
    std::vector<std::string> fixed;
    double sigma0 = NAN, rms = NAN, relative_redundancy = NAN;
    int equations = -1, unknowns = -1, redundancy = -1;
    std::vector<std::string> parameters; // free parameters, the order of `correlation`
    Eigen::MatrixXd correlation;         // empty when absent
    std::vector<ResultImage> images;
    std::vector<ResultResidual> residuals;
    std::vector<ResultBlunder> blunders;
    bool has_residuals = false, has_blunders = false;

    double value(const std::string &name) const; // intrinsic by name, 0 when absent
    double sigma_of(const std::string &name) const; // NaN when absent
    bool is_fixed(const std::string &name) const;
};

// Reads RESULT.yaml as above.
Result read_result(const std::string &path);

struct PrincipalPointResult {
    std::string path, source;
    double x0 = 0, y0 = 0;             // px
    double sigma_x0 = NAN, sigma_y0 = NAN;
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Constant(NAN); // px^2, NaN when absent
    double sigma0 = NAN;               // px, rms distance to the lines
};

PrincipalPointResult read_principal_point(const std::string &path);

// GRID.csv as a rectilinear grid (table/grid.h's parse_grid_csv + to_grid); one zoom or one
// focus value is allowed.
table::Grid read_grid(const std::string &path);

// A .zct table's contents for plotting: its axes and every channel evaluated through lib.
struct TableInput {
    std::string path;
    std::vector<double> zoom, focus;   // node axes, motor units
    std::vector<std::string> channels; // names
    double width = 0, height = 0;      // image size from the header, px (0: unknown)
    double r0 = 200;                   // px
    std::vector<unsigned char> bytes;  // the image (for evaluation)
};

// Reads and validates (zc_table_open) a table; InputError naming the file and lib's reason.
TableInput read_table(const std::string &path);

// Channel `channel` of the table at (zoom, focus) (clamped to the axes by lib); NaN on error.
double table_value(const TableInput &t, int channel, double zoom, double focus);

} // namespace zc::report
