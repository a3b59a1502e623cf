// Multi-image least-squares adjustment (paper section 3.2-3.4) with full statistics.
//
// Unknowns: the ten intrinsics once and six extrinsics per image (parameters.h), any subset
// fixed. Observations: pixels in o-xy with a weight each (1/sigma^2, or 1 when unknown).
// Gauss-Newton on the normal equations of eq. 9-11, as the paper does, with a line search
// along the Gauss-Newton direction (the minimum of a parabola in the step length, when the
// full step's cost says the model is off by more than 25 %, and backtracking when the full
// step increases the cost), and Marquardt damping (N_ii (1 + lambda)) only when no length
// of that direction reduces the cost. The line search is what makes an ill-conditioned,
// curved problem converge: a free principal point at the tele end (fx 11000 px), where x0
// trades against beta and y0 against alpha at |r| > 0.99; damping would shrink the step most
// along exactly those poorly determined directions and the iteration would creep for
// hundreds of steps. Convergence is judged against the parameters' own sigmas (Options),
// so such a result stops at the minimum and reports its huge sigma and correlations.
//
// Block structure: the normal matrix is
//     [ U    W_1 ... W_m ]        U   = sum A_i' W A_i            (10 x 10, intrinsics)
//     [ W_1' V_1         ]        V_j = sum over image j of A_e' W A_e   (6 x 6)
//     [ ...       ...    ]        W_j = sum over image j of A_i' W A_e   (10 x 6)
// and the per-image blocks are eliminated (Schur complement) so a step costs
// O(points) + O(m) 6x6 solves + one 10x10 solve:
//     S = U - sum W_j V_j^-1 W_j',  S d_i = b_i - sum W_j V_j^-1 b_j,  d_j = V_j^-1 (b_j - W_j' d_i).
// Trial points of the iteration are judged by their cost alone (no Jacobian); the normal
// equations are built only at accepted points. A problem of 2000 points or more evaluates its
// images on every core, summed in the serial order: the results are bit-identical to one
// thread's.
// The system is first scaled to unit diagonal (Jacobi) for conditioning; a free parameter with
// a zero column, or a scaled block with an eigenvalue below Options::singular_threshold,
// means the geometry does not determine the parameters: SingularError names them.
//
// Statistics (section 3.4, docs/model.md): sigma0^2 = V'WV/(N - u), the cofactor matrix
// C = (A'WA)^-1 (from the same blocks), sigma_i = sigma0 sqrt(c_ii), correlations
// c_ij/sqrt(c_ii c_jj), redundancy r = N - u, q = r/N, and per observation the residual,
// its redundancy number r_k = 1 - (A C A' W)_kk and Baarda's w = v sqrt(w_k)/(sigma0 sqrt(r_k)).
//
// The core does no I/O; bad input throws zc::InputError (file and line from the observations).
#pragma once

#include "adjust/eigen.h"
#include <string>
#include <vector>

#include "adjust/parameters.h"
#include "cli/command.h"

namespace zc::adjust {

// One observed control point.
struct ImagePoint {
    Eigen::Vector3d X = Eigen::Vector3d::Zero(); // world, mm
    Eigen::Vector2d x = Eigen::Vector2d::Zero(); // observed pixel, o-xy
    double weight = 1;                           // 1/sigma^2 (1/px^2); 1 when sigma unknown
    std::string point;                           // control point id
    int line = 0;                                // line in the source file, 0 if none
};

struct Image {
    std::string name;
    std::vector<ImagePoint> points;
};

struct Problem {
    std::vector<Image> images;
    double r0 = 200;    // px, radius of zero radial distortion (eq. 7)
    std::string source; // names the input in error messages (a file name)
};

struct Options {
    FixedMask fixed;
    int max_iterations = 100;
    // Converged when a step changes no parameter by more than this, in units of the scaled
    // system (the parameter's effect on the weighted residuals, sqrt(N_ii) |delta_i|).
    double step_tolerance = 1e-9;
    // Also converged when a step moves every parameter by less than this fraction of its
    // standard deviation (d'N d <= tol^2 sigma0^2, sigma0 from the current cost): further
    // steps are statistically meaningless, and a parameter the geometry determines poorly
    // (huge sigma, a flat valley of the cost) is judged on its own scale.
    double sigma_tolerance = 1e-3;
    // Smallest eigenvalue, relative to the unit diagonal, of a scaled block of the normal
    // matrix below which the parameters are refused as not separable.
    double singular_threshold = 1e-10;
    bool statistics = true; // compute the cofactor blocks and everything derived from them
    // Also the dense cofactor and correlation matrices over all free parameters, including
    // the pose-pose blocks between different images: O(m^2) time and memory. Without it the
    // statistics cost O(m) (per-image blocks, sigmas, redundancy numbers).
    bool full_covariance = false;
};

// A parameter of the full vector: image < 0 for an intrinsic (index 0-9), else the pose of
// that image (index 0-5).
struct ParamRef {
    int image;
    int index;
};

struct PointStatistics {
    Eigen::Vector2d residual = Eigen::Vector2d::Zero();   // (v, w) of eq. 8, px
    Eigen::Vector2d redundancy = Eigen::Vector2d::Zero(); // redundancy numbers, in [0, 1]
    Eigen::Vector2d w_test = Eigen::Vector2d::Zero();     // Baarda's normalised residuals
};

struct Statistics {
    int equations = 0;               // N = 2 x observed points
    int unknowns = 0;                // u, free parameters
    int redundancy = 0;              // r = N - u
    double relative_redundancy = 0;  // q = r / N
    double sigma0 = 0;               // standard error of unit weight (px when weights are 1)
    double rms = 0;                  // sqrt(mean over points of v^2 + w^2), px (OpenCV's rms)
    std::vector<double> rms_image;   // the same per image
    std::vector<ParamRef> free;      // free parameters in vector order
    // Blocks of C = (A'WA)^-1 in the units of the parameters (zero rows/columns for fixed
    // ones): intrinsics, intrinsics x pose j, pose j x pose j.
    Eigen::Matrix<double, kIntrinsics, kIntrinsics> cofactor_intrinsics;
    std::vector<Eigen::Matrix<double, kIntrinsics, kExtrinsics>> cofactor_intrinsics_pose;
    std::vector<Eigen::Matrix<double, kExtrinsics, kExtrinsics>> cofactor_pose;
    // Only with Options::full_covariance (else empty): C and the correlation matrix over the
    // free parameters, in `free` order.
    Eigen::MatrixXd cofactor;
    Eigen::MatrixXd correlation;
    Intrinsics sigma_intrinsics = Intrinsics::Zero(); // 0 for fixed parameters
    std::vector<Pose> sigma_poses;
    std::vector<std::vector<PointStatistics>> points; // per image, per point
};

struct Result {
    Parameters parameters;
    Statistics statistics;
    int iterations = 0;
    bool converged = false;
    double cost = 0; // sum weight (v^2 + w^2)
};

// The geometry does not determine some parameters (rank-deficient or near-singular normal
// matrix). what() names them; parameters() lists them.
struct SingularError : InputError {
    SingularError(const std::string &message, std::vector<std::string> names)
        : InputError(message), names_(std::move(names)) {}
    const std::vector<std::string> &parameters() const { return names_; }

  private:
    std::vector<std::string> names_;
};

// Name of a parameter for reports: "fx", or "Tz[image]".
std::string parameter_name(const Problem &problem, ParamRef ref);

// Checks the problem's input (throws InputError naming source and line): finite coordinates,
// positive finite weights, at least 3 points per image, at least as many equations as free
// unknowns, and every point id naming one world point (same X, Y, Z in every image).
void validate(const Problem &problem, const Options &options);

// Runs the adjustment from `initial` (one pose per image). Throws InputError from validate(),
// when a point is behind the camera at the initial values, and SingularError.
Result adjust(const Problem &problem, const Parameters &initial, const Options &options);

// adjust() for a problem whose points are those (or some) of a problem that passed validate()
// with their ids and world coordinates unchanged (a reweighted copy, data snooping's subsets):
// every check of validate() but the one of the point ids (one world point per id, an
// O(points) hash of every id), the same result and errors otherwise.
Result adjust_known_ids(const Problem &problem, const Parameters &initial, const Options &options);

} // namespace zc::adjust
