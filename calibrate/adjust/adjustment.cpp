#include "adjust/adjustment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "adjust/collinearity.h"
#include "cli/parallel.h"
#include "linalg/dense.h"

namespace zc::adjust {

namespace {

using Mat10 = Eigen::Matrix<double, kIntrinsics, kIntrinsics>;
using Mat6 = Eigen::Matrix<double, kExtrinsics, kExtrinsics>;
using Mat10x6 = Eigen::Matrix<double, kIntrinsics, kExtrinsics>;
using Mat6x10 = Eigen::Matrix<double, kExtrinsics, kIntrinsics>;
using Vec6 = Eigen::Matrix<double, kExtrinsics, 1>;

// Normal equations N d = b (b = -A'W v) in block form, and their Jacobi scaling.
struct NormalSystem {
    Mat10 U;
    Intrinsics bi;
    std::vector<Mat6> V;
    std::vector<Mat10x6> W;
    std::vector<Vec6> be;
    Intrinsics si;           // scale: d = s .* d_scaled
    std::vector<Vec6> se;
    double cost = 0;
};

// The Schur complement of the scaled system at damping lambda.
struct SchurSystem {
    Mat10 S;
    Intrinsics rhs;
    std::vector<Mat6> Vinv;     // (V_j + lambda I)^-1
    std::vector<Mat6x10> VinvWt; // V_j^-1 W_j'
    std::vector<Vec6> Vinvb;     // V_j^-1 b_j
};

std::string where(const Problem &p, const ImagePoint &pt)
{
    std::string s = p.source.empty() ? std::string("observations") : p.source;
    if (pt.line > 0)
        s += ":" + std::to_string(pt.line);
    return s;
}

struct EvalFailure {
    const ImagePoint *point = nullptr;
    size_t image = 0;
    int status = ZC_OK;
};

// Cost (and, with `normal`, the normal equations) at `params`. Returns false on the first
// point the model cannot evaluate (behind the camera, invalid intrinsics).
//
// The normal equations are accumulated per image: the weighted Jacobian rows of the image's
// points and their residuals, sqrt(w) [A_i A_e v] (2n x 17), are stacked and the image's
// 16 x 16 block of A'WA and its gradient A'Wv come out of one symmetric rank-2n update of
// the 17 x 17 product (one cache-friendly kernel instead of 10 x 10, 10 x 6 and 6 x 6 outer
// products per point; linalg::add_gram_lower, compiled once in linalg/dense.cpp).
//
// Large problems spread the images over the cores (cli::parallel_for, cli::jobs_for_points:
// from 2,000 points on). Each image's block and each point's weighted square come out of the
// same arithmetic on any thread, and they are summed afterwards in the serial order (the cost
// point by point, U image by image), so the result is bit-identical to a serial evaluation;
// the failure reported is the first in order.

bool evaluate(const Problem &problem, const Parameters &params,
              NormalSystem *normal, double *cost, EvalFailure *failure)
{
    constexpr int kBlock = kIntrinsics + kExtrinsics;
    using Stack = Eigen::Matrix<double, Eigen::Dynamic, kBlock + 1>;
    using Lower = Eigen::Matrix<double, kBlock + 1, kBlock + 1>;
    const size_t m = problem.images.size();
    const zc_intrinsics in = to_zc(params.intrinsics, problem.r0);
    std::vector<size_t> first(m + 1, 0); // the images' first point in `square`
    for (size_t j = 0; j < m; j++)
        first[j + 1] = first[j] + problem.images[j].points.size();
    std::vector<double> square(first[m]); // weight (v^2 + w^2) of each point
    std::vector<Lower> L(normal ? m : 0);
    std::vector<EvalFailure> failed(m); // status ZC_OK: the image evaluated
    auto image = [&](size_t j) {
        PoseFrame frame;
        int st = make_pose_frame(params.poses[j], &frame);
        if (st != ZC_OK) {
            failed[j] = {nullptr, j, st};
            return;
        }
        const auto &points = problem.images[j].points;
        Stack J;
        if (normal)
            J.resize(Eigen::Index(2 * points.size()), kBlock + 1);
        Eigen::Vector2d v;
        Jacobian2x10 Ji;
        Jacobian2x6 Je;
        Eigen::Index row = 0;
        for (size_t k = 0; k < points.size(); k++) {
            const ImagePoint &pt = points[k];
            st = collinearity(in, frame, pt.X, pt.x, &v, normal ? &Ji : nullptr, normal ? &Je : nullptr);
            if (st != ZC_OK) {
                failed[j] = {&pt, j, st};
                return;
            }
            square[first[j] + k] = pt.weight * v.squaredNorm();
            if (normal) {
                const double sw = std::sqrt(pt.weight);
                J.block<2, kIntrinsics>(row, 0) = sw * Ji;
                J.block<2, kExtrinsics>(row, kIntrinsics) = sw * Je;
                J.block<2, 1>(row, kBlock) = sw * v;
                row += 2;
            }
        }
        if (normal) {
            // Lower triangle of [A v]' W [A v]: A'WA in the top-left 16 x 16, v'WA in row 16.
            L[j].setZero();
            linalg::add_gram_lower(L[j], J.topRows(row));
        }
    };
    cli::parallel_for(m, cli::jobs_for_points(first[m]), image);
    for (size_t j = 0; j < m; j++)
        if (failed[j].status != ZC_OK) {
            *failure = failed[j];
            return false;
        }
    double total = 0;
    for (double q : square)
        total += q;
    if (normal) {
        normal->U.setZero();
        normal->bi.setZero();
        normal->V.resize(m);
        normal->W.resize(m);
        normal->be.resize(m);
        for (size_t j = 0; j < m; j++) {
            const Eigen::Matrix<double, kBlock, kBlock> H =
                L[j].topLeftCorner<kBlock, kBlock>().selfadjointView<Eigen::Lower>();
            normal->U += H.topLeftCorner<kIntrinsics, kIntrinsics>();
            normal->W[j] = H.topRightCorner<kIntrinsics, kExtrinsics>();
            normal->V[j] = H.bottomRightCorner<kExtrinsics, kExtrinsics>();
            normal->bi -= L[j].block<1, kIntrinsics>(kBlock, 0).transpose();
            normal->be[j] = -L[j].block<1, kExtrinsics>(kBlock, kIntrinsics).transpose();
        }
    }
    if (!std::isfinite(total)) {
        *failure = {nullptr, 0, ZC_ERR_INVAL};
        return false;
    }
    *cost = total;
    if (normal)
        normal->cost = total;
    return true;
}

// Removes fixed parameters (zero rows and columns) and scales to unit diagonal. Returns the
// name of a free parameter whose column is all zero (nothing observes it), or "".
std::string scale_system(const Problem &problem, const Options &options, NormalSystem *n)
{
    const auto &fx = options.fixed;
    for (int k = 0; k < kIntrinsics; k++) {
        if (!fx.intrinsics(k))
            continue;
        n->U.row(k).setZero();
        n->U.col(k).setZero();
        n->bi(k) = 0;
        for (auto &W : n->W)
            W.row(k).setZero();
    }
    for (size_t j = 0; j < n->V.size(); j++)
        for (int k = 0; k < kExtrinsics; k++) {
            if (!fx.pose_fixed(j, k))
                continue;
            n->V[j].row(k).setZero();
            n->V[j].col(k).setZero();
            n->W[j].col(k).setZero();
            n->be[j](k) = 0;
        }
    std::string unobserved;
    auto scale_of = [&](double diag, bool fixed, ParamRef ref) {
        if (fixed)
            return 1.0;
        if (!(diag > 0)) {
            if (unobserved.empty())
                unobserved = parameter_name(problem, ref);
            return 1.0;
        }
        return 1.0 / std::sqrt(diag);
    };
    for (int k = 0; k < kIntrinsics; k++)
        n->si(k) = scale_of(n->U(k, k), fx.intrinsics(k), {-1, k});
    n->se.resize(n->V.size());
    for (size_t j = 0; j < n->V.size(); j++)
        for (int k = 0; k < kExtrinsics; k++)
            n->se[j](k) = scale_of(n->V[j](k, k), fx.pose_fixed(j, k), {int(j), k});
    n->U = n->si.asDiagonal() * n->U * n->si.asDiagonal();
    n->bi = n->si.cwiseProduct(n->bi);
    for (int k = 0; k < kIntrinsics; k++)
        if (fx.intrinsics(k))
            n->U(k, k) = 1;
    for (size_t j = 0; j < n->V.size(); j++) {
        n->V[j] = n->se[j].asDiagonal() * n->V[j] * n->se[j].asDiagonal();
        n->W[j] = n->si.asDiagonal() * n->W[j] * n->se[j].asDiagonal();
        n->be[j] = n->se[j].cwiseProduct(n->be[j]);
        for (int k = 0; k < kExtrinsics; k++)
            if (fx.pose_fixed(j, k))
                n->V[j](k, k) = 1;
    }
    return unobserved;
}

// Eigenvalues below `threshold` of the free part of a scaled block M (dim x dim, the 10 x 10
// intrinsics or a 6 x 6 pose block), with their eigenvectors (zero at fixed parameters;
// `fixed` has dim flags); the smallest eigenvalue in *smallest. At dynamic size (one shared
// kernel, linalg::symmetric_eigen): it runs once per block per iteration.
std::vector<Eigen::VectorXd> null_directions(const Eigen::Ref<const Eigen::MatrixXd> &M, const bool *fixed,
                                             double threshold, double *smallest)
{
    // Fixed rows and columns are replaced by a diagonal dim + 1, above every eigenvalue of a
    // unit-diagonal positive semi-definite dim x dim matrix: the eigen-decomposition is then
    // that of the free part with its eigenvectors zero at fixed parameters, and the fixed
    // parameters' eigenvalues come last.
    const int dim = int(M.rows());
    std::vector<Eigen::VectorXd> out;
    *smallest = 1;
    if (std::all_of(fixed, fixed + dim, [](bool f) { return f; }))
        return out;
    Eigen::MatrixXd A = M;
    for (int k = 0; k < dim; k++)
        if (fixed[k]) {
            A.row(k).setZero();
            A.col(k).setZero();
            A(k, k) = dim + 1;
        }
    Eigen::VectorXd values;
    Eigen::MatrixXd vectors;
    linalg::symmetric_eigen(A, &values, &vectors);
    *smallest = values(0);
    for (int e = 0; e < dim && values(e) < threshold; e++) {
        Eigen::VectorXd v = vectors.col(e);
        for (int k = 0; k < dim; k++)
            if (fixed[k])
                v(k) = 0;
        out.push_back(v);
    }
    return out;
}

using Direction = std::vector<std::pair<ParamRef, double>>;

// Builds the message naming the parameters of the near-null directions (in each, the
// components of at least a quarter of its largest); extrinsics of many images are collapsed.
[[noreturn]] void refuse(const Problem &problem, const std::vector<Direction> &dirs, double eigenvalue)
{
    std::vector<ParamRef> named;
    for (const auto &dir : dirs) {
        double big = 0;
        for (const auto &d : dir)
            big = std::max(big, std::fabs(d.second));
        for (const auto &d : dir) {
            if (std::fabs(d.second) < 0.25 * big)
                continue;
            bool seen = false;
            for (const auto &n : named)
                seen = seen || (n.image == d.first.image && n.index == d.first.index);
            if (!seen)
                named.push_back(d.first);
        }
    }
    std::sort(named.begin(), named.end(), [](ParamRef a, ParamRef b) {
        return a.image != b.image ? a.image < b.image : a.index < b.index;
    });
    std::vector<std::string> names;
    std::map<int, std::vector<int>> per_extrinsic;
    std::string list;
    for (const auto &n : named) {
        names.push_back(parameter_name(problem, n));
        if (n.image >= 0)
            per_extrinsic[n.index].push_back(n.image);
        else
            list += (list.empty() ? "" : ", ") + names.back();
    }
    for (const auto &e : per_extrinsic) {
        if (e.second.size() > 3) {
            list += (list.empty() ? "" : ", ") + std::string(extrinsic_name(e.first)) + " (of " +
                    std::to_string(e.second.size()) + " images)";
            continue;
        }
        for (int img : e.second)
            list += (list.empty() ? "" : ", ") + parameter_name(problem, {img, e.first});
    }
    std::ostringstream msg;
    msg << (problem.source.empty() ? std::string("observations") : problem.source)
        << ": the geometry does not determine these parameters separately: " << list
        << " (normal matrix near-singular: smallest normalised eigenvalue " << eigenvalue
        << "); fix some of them (--fix) or add observations with a different geometry";
    throw SingularError(msg.str(), names);
}

SchurSystem schur(const NormalSystem &n, const Options &options, double lambda)
{
    SchurSystem s;
    const size_t m = n.V.size();
    s.S = n.U;
    s.rhs = n.bi;
    for (int k = 0; k < kIntrinsics; k++)
        if (!options.fixed.intrinsics(k))
            s.S(k, k) += lambda;
    s.Vinv.resize(m);
    s.VinvWt.resize(m);
    s.Vinvb.resize(m);
    for (size_t j = 0; j < m; j++) {
        Mat6 V = n.V[j];
        for (int k = 0; k < kExtrinsics; k++)
            if (!options.fixed.pose_fixed(j, k))
                V(k, k) += lambda;
        s.Vinv[j] = linalg::symmetric_inverse(V);
        s.VinvWt[j] = s.Vinv[j] * n.W[j].transpose();
        s.Vinvb[j] = s.Vinv[j] * n.be[j];
        s.S.noalias() -= n.W[j].lazyProduct(s.VinvWt[j]); // coefficient-based: no blocked kernel for 10 x 6 x 10
        s.rhs.noalias() -= n.W[j] * s.Vinvb[j];
    }
    return s;
}

// Refuses (SingularError) when a free parameter is unobserved or a scaled block is
// near-singular; otherwise returns the undamped Schur system.
SchurSystem checked_schur(const Problem &problem, const Options &options, const NormalSystem &n,
                          const std::string &unobserved)
{
    if (!unobserved.empty())
        throw SingularError((problem.source.empty() ? std::string("observations") : problem.source) +
                                ": no observation depends on " + unobserved +
                                " at these values; fix it (--fix)",
                            {unobserved});
    const size_t m = n.V.size();
    static const Eigen::Matrix<bool, kExtrinsics, 1> kAllFree = Eigen::Matrix<bool, kExtrinsics, 1>::Constant(false);
    for (size_t j = 0; j < m; j++) {
        const auto &mask = j < options.fixed.poses.size() ? options.fixed.poses[j] : kAllFree;
        double ev;
        auto null = null_directions(n.V[j], mask.data(), options.singular_threshold, &ev);
        if (!null.empty()) {
            std::vector<Direction> dirs;
            for (const auto &v : null) {
                dirs.emplace_back();
                for (int k = 0; k < kExtrinsics; k++)
                    dirs.back().push_back({{int(j), k}, v(k)});
            }
            refuse(problem, dirs, ev);
        }
    }
    SchurSystem s = schur(n, options, 0);
    double ev;
    auto null = null_directions(s.S, options.fixed.intrinsics.data(), options.singular_threshold, &ev);
    if (!null.empty()) {
        // Null directions of the full system: intrinsic part v, pose parts -V^-1 W' v.
        std::vector<Direction> dirs;
        for (const auto &vd : null) {
            const Intrinsics v = vd;
            dirs.emplace_back();
            for (int k = 0; k < kIntrinsics; k++)
                dirs.back().push_back({{-1, k}, v(k)});
            for (size_t j = 0; j < m; j++) {
                Vec6 e = -s.VinvWt[j].lazyProduct(v);
                for (int k = 0; k < kExtrinsics; k++)
                    dirs.back().push_back({{int(j), k}, e(k)});
            }
        }
        refuse(problem, dirs, ev);
    }
    return s;
}

struct Step {
    Intrinsics di;
    std::vector<Vec6> de;
    double max_scaled = 0;
    double mahalanobis2 = 0; // d'N d (undamped N): the step in units of the parameters' cofactors
    double descent = 0;      // d'b: minus half the derivative of the cost along d at d = 0
};

Step scaled_step(const Step &st, double a)
{
    Step out = st;
    out.di *= a;
    for (auto &e : out.de)
        e *= a;
    out.max_scaled *= a;
    out.mahalanobis2 *= a * a;
    out.descent *= a;
    return out;
}

// The step of the Schur system damped by `lambda` (the same lambda as schur()).
Step solve(const NormalSystem &n, const SchurSystem &s, double lambda)
{
    Step st;
    Intrinsics d = linalg::symmetric_solve(s.S, s.rhs);
    st.max_scaled = d.cwiseAbs().maxCoeff();
    // (N + lambda I) d = b  =>  d'N d = d'b - lambda d'd (fixed parameters have d = 0).
    double db = d.dot(n.bi), dd = d.squaredNorm();
    st.di = n.si.cwiseProduct(d);
    st.de.resize(n.V.size());
    for (size_t j = 0; j < n.V.size(); j++) {
        Vec6 e = s.Vinvb[j] - s.VinvWt[j].lazyProduct(d);
        st.max_scaled = std::max(st.max_scaled, e.cwiseAbs().maxCoeff());
        db += e.dot(n.be[j]);
        dd += e.squaredNorm();
        st.de[j] = n.se[j].cwiseProduct(e);
    }
    st.mahalanobis2 = std::max(0.0, db - lambda * dd);
    st.descent = db;
    return st;
}

Parameters apply(const Parameters &p, const Step &st)
{
    Parameters q = p;
    q.intrinsics += st.di;
    for (size_t j = 0; j < q.poses.size(); j++)
        q.poses[j] += st.de[j];
    return q;
}

NormalSystem build_normal(const Problem &problem, const Parameters &params)
{
    NormalSystem n;
    double cost;
    EvalFailure f;
    if (!evaluate(problem, params, &n, &cost, &f)) {
        std::string what = f.status == ZC_ERR_BEHIND ? "is behind the camera" : "cannot be projected";
        if (f.point)
            throw InputError(where(problem, *f.point) + ": point '" + f.point->point + "' of image '" +
                             problem.images[f.image].name + "' " + what +
                             " at the current parameter values (" + zc_status_str(f.status) + ")");
        throw InputError((problem.source.empty() ? std::string("observations") : problem.source) +
                         ": the model cannot be evaluated at the current parameter values (" +
                         zc_status_str(f.status) + ")");
    }
    return n;
}

// `at_result`: the unscaled normal equations at res->parameters when the caller has them
// (else they are rebuilt).
void compute_statistics(const Problem &problem, const Options &options, const NormalSystem *at_result, Result *res)
{
    const size_t m = problem.images.size();
    NormalSystem n = at_result ? *at_result : build_normal(problem, res->parameters);
    std::string unobserved = scale_system(problem, options, &n);
    SchurSystem s = checked_schur(problem, options, n, unobserved);
    Statistics &st = res->statistics;

    // Free parameters and the counts of section 3.4.
    st.free.clear();
    for (int k = 0; k < kIntrinsics; k++)
        if (!options.fixed.intrinsics(k))
            st.free.push_back({-1, k});
    for (size_t j = 0; j < m; j++)
        for (int k = 0; k < kExtrinsics; k++)
            if (!options.fixed.pose_fixed(j, k))
                st.free.push_back({int(j), k});
    int points = 0;
    for (const auto &im : problem.images)
        points += int(im.points.size());
    st.equations = 2 * points;
    st.unknowns = int(st.free.size());
    st.redundancy = st.equations - st.unknowns;
    st.relative_redundancy = double(st.redundancy) / st.equations;
    st.sigma0 = std::sqrt(res->cost / st.redundancy);

    // Cofactor blocks of the scaled system, then unscaled: C = D Cs D.
    Mat10 Sinv = linalg::symmetric_inverse(s.S);
    for (int k = 0; k < kIntrinsics; k++)
        if (options.fixed.intrinsics(k)) {
            Sinv.row(k).setZero();
            Sinv.col(k).setZero();
        }
    for (size_t j = 0; j < m; j++)
        for (int k = 0; k < kExtrinsics; k++)
            if (options.fixed.pose_fixed(j, k))
                s.Vinv[j](k, k) = 0;
    // C = D Cs D blockwise: Cs_ii = S^-1, Cs_ij = -S^-1 W_j V_j^-1, Cs_jj = V_j^-1 + V_j^-1 W_j' S^-1 W_j V_j^-1.
    // The small products are coefficient-based (lazyProduct): Eigen's blocked kernels, which a
    // plain product of these sizes instantiates too, are not worth their compile time here.
    st.cofactor_intrinsics = n.si.asDiagonal() * Sinv * n.si.asDiagonal();
    st.cofactor_intrinsics_pose.resize(m);
    st.cofactor_pose.resize(m);
    for (size_t j = 0; j < m; j++) {
        const Mat10x6 SWV = Sinv.lazyProduct(s.VinvWt[j].transpose());
        st.cofactor_intrinsics_pose[j] = -(n.si.asDiagonal() * SWV * n.se[j].asDiagonal());
        const Mat6 VWSWV = s.VinvWt[j].lazyProduct(SWV);
        st.cofactor_pose[j] = n.se[j].asDiagonal() * (s.Vinv[j] + VWSWV) * n.se[j].asDiagonal();
    }
    auto diag_of = [&](ParamRef r) {
        return r.image < 0 ? st.cofactor_intrinsics(r.index, r.index) : st.cofactor_pose[r.image](r.index, r.index);
    };
    const int u = st.unknowns;
    st.cofactor.resize(0, 0);
    st.correlation.resize(0, 0);
    if (options.full_covariance) {
        // Dense over the free parameters, pose-pose blocks of different images included.
        auto block = [&](ParamRef a, ParamRef b) -> double {
            if (a.image < 0 && b.image < 0)
                return st.cofactor_intrinsics(a.index, b.index);
            if (a.image < 0)
                return st.cofactor_intrinsics_pose[b.image](a.index, b.index);
            if (b.image < 0)
                return st.cofactor_intrinsics_pose[a.image](b.index, a.index);
            if (a.image == b.image)
                return st.cofactor_pose[a.image](a.index, b.index);
            const Intrinsics ra = s.VinvWt[a.image].row(a.index).transpose();
            const Intrinsics cb = s.VinvWt[b.image].row(b.index).transpose();
            const Intrinsics Scb = Sinv.lazyProduct(cb);
            return n.se[a.image](a.index) * ra.dot(Scb) * n.se[b.image](b.index);
        };
        st.cofactor.resize(u, u);
        for (int a = 0; a < u; a++)
            for (int b = a; b < u; b++)
                st.cofactor(a, b) = st.cofactor(b, a) = block(st.free[a], st.free[b]);
        st.correlation.resize(u, u);
        for (int a = 0; a < u; a++)
            for (int b = 0; b < u; b++)
                st.correlation(a, b) = st.cofactor(a, b) / std::sqrt(st.cofactor(a, a) * st.cofactor(b, b));
    }
    st.sigma_intrinsics.setZero();
    st.sigma_poses.assign(m, Pose::Zero());
    for (int a = 0; a < u; a++) {
        double sg = st.sigma0 * std::sqrt(std::max(0.0, diag_of(st.free[a])));
        if (st.free[a].image < 0)
            st.sigma_intrinsics(st.free[a].index) = sg;
        else
            st.sigma_poses[st.free[a].image](st.free[a].index) = sg;
    }

    // Per observation: residual, redundancy number, w-test; per image and overall rms.
    const zc_intrinsics in = to_zc(res->parameters.intrinsics, problem.r0);
    st.points.assign(m, {});
    st.rms_image.assign(m, 0);
    std::vector<double> sum_image(m, 0); // per image, summed afterwards in image order
    size_t n_points = 0;
    for (const auto &im : problem.images)
        n_points += im.points.size();
    cli::parallel_for(m, cli::jobs_for_points(n_points), [&](size_t j) {
        PoseFrame frame;
        make_pose_frame(res->parameters.poses[j], &frame);
        Eigen::Matrix<double, 16, 16> Csub;
        Csub.topLeftCorner<10, 10>() = st.cofactor_intrinsics;
        Csub.topRightCorner<10, 6>() = st.cofactor_intrinsics_pose[j];
        Csub.bottomLeftCorner<6, 10>() = st.cofactor_intrinsics_pose[j].transpose();
        Csub.bottomRightCorner<6, 6>() = st.cofactor_pose[j];
        double sum = 0;
        for (const ImagePoint &pt : problem.images[j].points) {
            Eigen::Vector2d v;
            Eigen::Matrix<double, 2, 16> A;
            Jacobian2x10 Ji;
            Jacobian2x6 Je;
            collinearity(in, frame, pt.X, pt.x, &v, &Ji, &Je);
            A << Ji, Je;
            PointStatistics ps;
            ps.residual = v;
            for (int c = 0; c < 2; c++) {
                const Eigen::Matrix<double, 16, 1> a = A.row(c).transpose();
                const Eigen::Matrix<double, 16, 1> Ca = Csub.lazyProduct(a);
                double h = pt.weight * a.dot(Ca);
                double r = std::min(1.0, std::max(0.0, 1 - h));
                ps.redundancy(c) = r;
                ps.w_test(c) = r > 1e-12 && st.sigma0 > 0 ? v(c) * std::sqrt(pt.weight) / (st.sigma0 * std::sqrt(r)) : 0;
            }
            sum += v.squaredNorm();
            st.points[j].push_back(ps);
        }
        st.rms_image[j] = problem.images[j].points.empty() ? 0 : std::sqrt(sum / problem.images[j].points.size());
        sum_image[j] = sum;
    });
    double sum_all = 0;
    for (double sum : sum_image)
        sum_all += sum;
    st.rms = std::sqrt(sum_all / points);
}

} // namespace

std::string parameter_name(const Problem &problem, ParamRef ref)
{
    if (ref.image < 0)
        return intrinsic_name(ref.index);
    const std::string img = size_t(ref.image) < problem.images.size() ? problem.images[ref.image].name
                                                                       : std::to_string(ref.image);
    return std::string(extrinsic_name(ref.index)) + "[" + img + "]";
}

namespace {

// Writes X as Eigen's operator<< writes X.transpose() (the coordinates in the stream's format,
// separated by a space, each right-aligned to the widest), without instantiating its printer.
void put_row(std::ostream &os, const Eigen::Vector3d &X)
{
    std::string text[3];
    size_t width = 0;
    for (int k = 0; k < 3; k++) {
        std::ostringstream one;
        one.copyfmt(os);
        one << X(k);
        text[k] = one.str();
        width = std::max(width, text[k].size());
    }
    for (int k = 0; k < 3; k++)
        os << (k ? " " : "") << std::string(width - text[k].size(), ' ') << text[k];
}

// validate(), with or without the point-id check (`ids`).
void validate_problem(const Problem &problem, const Options &options, bool ids)
{
    const std::string src = problem.source.empty() ? std::string("observations") : problem.source;
    if (problem.images.empty())
        throw InputError(src + ": no observations");
    if (!(problem.r0 > 0) || !std::isfinite(problem.r0))
        throw InputError(src + ": r0 must be a positive number of pixels");
    // The first occurrence of each point id (the problem outlives the map).
    size_t total = 0;
    for (const Image &im : problem.images)
        total += im.points.size();
    std::unordered_map<std::string_view, const ImagePoint *> world;
    if (ids)
        world.reserve(std::min<size_t>(total, 1 << 16));
    int points = 0;
    for (const Image &im : problem.images) {
        if (im.points.size() < 3)
            throw InputError(src + ": image '" + im.name + "' has " + std::to_string(im.points.size()) +
                             " points; a pose needs at least 3");
        {
            // The world points of one image on one line determine no pose.
            Eigen::Vector3d c = Eigen::Vector3d::Zero();
            for (const ImagePoint &pt : im.points)
                c += pt.X;
            c /= double(im.points.size());
            Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
            for (const ImagePoint &pt : im.points)
                S += (pt.X - c) * (pt.X - c).transpose();
            Eigen::VectorXd ev; // ascending
            linalg::symmetric_eigen(S, &ev, nullptr);
            if (S.allFinite() && !(ev(1) > 1e-12 * ev(2)))
                throw InputError(src + ": image '" + im.name + "' (from line " +
                                 std::to_string(im.points.front().line) + "): its " +
                                 std::to_string(im.points.size()) +
                                 " world points are collinear (or all one point); a pose needs a plane or more");
        }
        for (const ImagePoint &pt : im.points) {
            if (!pt.X.allFinite() || !pt.x.allFinite())
                throw InputError(where(problem, pt) + ": point '" + pt.point + "' has a non-finite coordinate");
            // Beyond these the products of the normal equations lose every digit (or overflow):
            // no camera has 1e7 px, no target 1e9 mm (1000 km).
            if (pt.x.cwiseAbs().maxCoeff() > 1e7)
                throw InputError(where(problem, pt) + ": point '" + pt.point +
                                 "': pixel coordinate beyond +-1e7 px, not an image position");
            if (pt.X.cwiseAbs().maxCoeff() > 1e9)
                throw InputError(where(problem, pt) + ": point '" + pt.point +
                                 "': world coordinate beyond +-1e9 mm, not a target");
            if (!(pt.weight > 0) || !std::isfinite(pt.weight))
                throw InputError(where(problem, pt) + ": point '" + pt.point +
                                 "' has a weight that is not a positive finite number (sigma must be > 0)");
            if (!ids) {
                points++;
                continue;
            }
            const auto [it, first] = world.emplace(std::string_view(pt.point), &pt);
            if (!first && (it->second->X - pt.X).norm() > 1e-9 * (1 + pt.X.norm())) {
                std::ostringstream m;
                m.precision(10);
                m << where(problem, pt) << ": point '" << pt.point << "' has X,Y,Z = ";
                put_row(m, pt.X);
                m << " but " << where(problem, *it->second) << " gave ";
                put_row(m, it->second->X);
                m
                  << " for the same point id";
                throw InputError(m.str());
            }
            points++;
        }
    }
    int free = 0;
    for (int k = 0; k < kIntrinsics; k++)
        free += !options.fixed.intrinsics(k);
    for (size_t j = 0; j < problem.images.size(); j++)
        for (int k = 0; k < kExtrinsics; k++)
            free += !options.fixed.pose_fixed(j, k);
    if (2 * points <= free)
        throw InputError(src + ": " + std::to_string(points) + " observed points give " +
                         std::to_string(2 * points) + " equations for " + std::to_string(free) +
                         " free unknowns; need more equations than unknowns");
}

} // namespace

void validate(const Problem &problem, const Options &options) { validate_problem(problem, options, true); }

namespace {

// The Gauss-Newton step `full` from `at` (cost f0) increased the cost. In an ill-conditioned,
// curved valley its direction is still good but it is too long; Marquardt's damping would
// instead shrink it most along the poorly determined directions, which are the valley, and
// the iteration would creep. So shorter steps along the same direction first: each length
// the minimum of the parabola through f0, the slope -2 d'b at 0 and the last cost, kept
// within [0.1, 0.5] of the last length (f1: the cost at the full step, infinite when the
// model cannot be evaluated there). True with *step, *next and *cost set when one decreases
// the cost.
bool backtrack(const Problem &problem, const Parameters &at, double f0, double f1, const Step &full, Step *step,
               Parameters *next, double *next_cost)
{
    double a = 1, fa = f1;
    EvalFailure f;
    for (int k = 0; k < 6; k++) {
        const double c = std::isfinite(fa) ? (fa - f0 + 2 * a * full.descent) / (a * a) : 0;
        double an = c > 0 ? full.descent / c : 0.5 * a;
        an = std::min(0.5 * a, std::max(0.1 * a, an));
        Step s = scaled_step(full, an);
        Parameters p = apply(at, s);
        double cost = std::numeric_limits<double>::infinity();
        if (!evaluate(problem, p, nullptr, &cost, &f))
            cost = std::numeric_limits<double>::infinity();
        if (cost < f0) {
            *step = s;
            *next = p;
            *next_cost = cost;
            return true;
        }
        a = an;
        fa = cost;
    }
    return false;
}

Result gauss_newton(const Problem &problem, const Parameters &initial, const Options &options)
{
    Result res;
    res.parameters = initial;
    int redundancy = 0; // N - u > 0 (validate())
    for (const Image &im : problem.images)
        redundancy += 2 * int(im.points.size());
    for (int k = 0; k < kIntrinsics; k++)
        redundancy -= !options.fixed.intrinsics(k);
    for (size_t j = 0; j < problem.images.size(); j++)
        for (int k = 0; k < kExtrinsics; k++)
            redundancy -= !options.fixed.pose_fixed(j, k);
    // Trial points are judged by their cost alone (no Jacobian: a fifth of the work); the
    // normal equations are built at the accepted point when another step follows, or for the
    // statistics.
    NormalSystem n = build_normal(problem, res.parameters);
    bool n_current = true; // n is the system at res.parameters
    bool n_scaled = false; // n is scaled in place by scale_system before each step
    double current = n.cost;
    double lambda = 0;
    for (res.iterations = 0; res.iterations < options.max_iterations;) {
        if (!n_current) {
            n = build_normal(problem, res.parameters);
            n_current = true;
        }
        std::string unobserved = scale_system(problem, options, &n);
        n_scaled = true;
        (void)checked_schur(problem, options, n, unobserved);
        res.iterations++;
        bool accepted = false;
        double trial = lambda;
        Step step;
        Parameters next;
        double next_cost = std::numeric_limits<double>::infinity();
        for (;;) {
            step = solve(n, schur(n, options, trial), trial);
            next = apply(res.parameters, step);
            double cost = std::numeric_limits<double>::infinity();
            EvalFailure f;
            if (!evaluate(problem, next, nullptr, &cost, &f))
                cost = std::numeric_limits<double>::infinity();
            if (cost < current) {
                // Along d the cost is about the parabola f0 - 2 a d'b + c a^2 through f(1):
                // its minimum a* = d'b / c. Gauss-Newton's a = 1 is right where the linear
                // model holds; in a curved, ill-conditioned valley (a free principal point at
                // long focal lengths) a* departs from 1 and steps at 1 zig-zag or creep.
                const double c = cost - current + 2 * step.descent;
                const double a = c > 0 ? step.descent / c : 1;
                if (std::fabs(a - 1) > 0.25 && a > 0 && a < 4) {
                    Step sa = scaled_step(step, a);
                    Parameters pa = apply(res.parameters, sa);
                    double ca = std::numeric_limits<double>::infinity();
                    if (evaluate(problem, pa, nullptr, &ca, &f) && ca < cost) {
                        step = sa;
                        next = pa;
                        cost = ca;
                    }
                }
                next_cost = cost;
                accepted = true;
                lambda = trial < 1e-7 ? 0 : trial / 10;
                break;
            }
            if (trial == 0 && backtrack(problem, res.parameters, current, cost, step, &step, &next, &next_cost)) {
                accepted = true;
                break;
            }
            trial = trial == 0 ? 1e-4 : trial * 10;
            if (trial > 1e10)
                break;
        }
        if (!accepted) {
            // No step reduces the cost any more: the minimum within floating-point precision.
            res.converged = true;
            break;
        }
        res.parameters = next;
        current = next_cost;
        n_current = false;
        // Converged when the step is negligible in the scaled system, or when it moves every
        // parameter by less than sigma_tolerance of its standard deviation: d'N d bounds
        // (e'd)^2 / (e'N^-1 e) for every direction e, so |delta_i| <= sqrt(d'N d / sigma0^2)
        // sigma_i, however large sigma_i is (a free principal point at the tele end).
        const double sigma0_sq = current / redundancy;
        if (step.max_scaled < options.step_tolerance ||
            step.mahalanobis2 <= options.sigma_tolerance * options.sigma_tolerance * sigma0_sq) {
            res.converged = true;
            break;
        }
    }
    res.cost = current;
    if (options.statistics)
        compute_statistics(problem, options, n_current && !n_scaled ? &n : nullptr, &res);
    return res;
}

} // namespace

namespace {

Result adjust_checked(const Problem &problem, const Parameters &initial, const Options &options, bool ids)
{
    validate_problem(problem, options, ids);
    if (initial.poses.size() != problem.images.size())
        throw std::invalid_argument("adjust: one initial pose per image is required");
    if (!initial.intrinsics.allFinite())
        throw InputError("adjust: non-finite initial intrinsics");
    // p3 scales the decentring terms (eq. 6): at p1 = p2 = 0 nothing depends on it. When it is
    // free and starts there, a first pass holds it until p1, p2 have values, then frees it.
    const auto &fx = options.fixed.intrinsics;
    if (!fx(P3) && initial.intrinsics(P1) == 0 && initial.intrinsics(P2) == 0 && !(fx(P1) && fx(P2))) {
        Options first = options;
        first.fixed.intrinsics(P3) = true;
        first.statistics = false;
        Result r1 = gauss_newton(problem, initial, first);
        Result r2 = gauss_newton(problem, r1.parameters, options);
        r2.iterations += r1.iterations;
        return r2;
    }
    return gauss_newton(problem, initial, options);
}

} // namespace

Result adjust(const Problem &problem, const Parameters &initial, const Options &options)
{
    return adjust_checked(problem, initial, options, true);
}

Result adjust_known_ids(const Problem &problem, const Parameters &initial, const Options &options)
{
    return adjust_checked(problem, initial, options, false);
}

} // namespace zc::adjust
