// The adjustment's block solver (Schur complement on the intrinsics, per-image pose blocks,
// adjust/adjustment.h) against a dense reference on the same problem: the normal matrix
// N = A'WA over every free parameter assembled densely from the analytic Jacobians of
// collinearity() at the adjusted values, and C = N^-1 inverted as a whole. The cofactor
// blocks (intrinsics, intrinsics x pose j, pose j), the dense cofactor and correlation
// matrices of --full-covariance, the sigmas, sigma0, the gradient at the minimum, and per
// observation the redundancy numbers r_k = 1 - w_k (A C A')_kk and Baarda's w must agree.
// Two problems: a small one (3 images, one thread) and one of 2880 points (the evaluation
// then runs on every core), each with per-point weights, a fixed intrinsic (p3) and a fixed
// pose parameter, so that a block written to the wrong image, a parameter index shifted by
// one or a fixed parameter counted as free fails.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "adjust/adjustment.h"
#include "adjust/collinearity.h"
#include "adjust/initial.h"
#include "linalg/dense.h"
#include "simulate/scenarios.h"

#include "cm.h"

using namespace zc;
using namespace zc::adjust;

namespace {

// Index of each parameter in the dense free vector (-1 when fixed), in the order of
// Statistics::free: the free intrinsics, then image by image the free pose parameters.
struct Layout {
    int intrinsic[kIntrinsics];
    std::vector<std::array<int, kExtrinsics>> pose;
    int size = 0;
};

Layout layout_of(const Problem &p, const FixedMask &fixed)
{
    Layout l;
    for (int k = 0; k < kIntrinsics; k++)
        l.intrinsic[k] = fixed.intrinsics(k) ? -1 : l.size++;
    l.pose.resize(p.images.size());
    for (size_t j = 0; j < p.images.size(); j++)
        for (int k = 0; k < kExtrinsics; k++)
            l.pose[j][k] = fixed.pose_fixed(j, k) ? -1 : l.size++;
    return l;
}

// Row c (0: x, 1: y) of the dense design matrix for a point of image j: its Jacobian columns
// placed at the free parameters' places in the layout.
Eigen::VectorXd dense_row(const Layout &l, size_t j, const Jacobian2x10 &Ji, const Jacobian2x6 &Je, int c)
{
    Eigen::VectorXd a = Eigen::VectorXd::Zero(l.size);
    for (int k = 0; k < kIntrinsics; k++)
        if (l.intrinsic[k] >= 0)
            a(l.intrinsic[k]) = Ji(c, k);
    for (int k = 0; k < kExtrinsics; k++)
        if (l.pose[j][k] >= 0)
            a(l.pose[j][k]) = Je(c, k);
    return a;
}

struct Dense {
    Eigen::MatrixXd N, C;
    Eigen::VectorXd gradient; // A'W v
    double cost = 0;
    int equations = 0;
};

// The dense normal matrix and its inverse at `params`.
Dense dense_reference(const Problem &p, const Parameters &params, const Layout &l)
{
    Dense d;
    d.N = Eigen::MatrixXd::Zero(l.size, l.size);
    d.gradient = Eigen::VectorXd::Zero(l.size);
    const zc_intrinsics in = to_zc(params.intrinsics, p.r0);
    for (size_t j = 0; j < p.images.size(); j++) {
        PoseFrame frame;
        assert_int_equal(make_pose_frame(params.poses[j], &frame), ZC_OK);
        for (const ImagePoint &pt : p.images[j].points) {
            Eigen::Vector2d v;
            Jacobian2x10 Ji;
            Jacobian2x6 Je;
            assert_int_equal(collinearity(in, frame, pt.X, pt.x, &v, &Ji, &Je), ZC_OK);
            // The point's row in the dense free vector.
            for (int c = 0; c < 2; c++) {
                const Eigen::VectorXd a = dense_row(l, j, Ji, Je, c);
                d.N.noalias() += pt.weight * a * a.transpose();
                d.gradient += pt.weight * v(c) * a;
            }
            d.cost += pt.weight * v.squaredNorm();
            d.equations += 2;
        }
    }
    d.C = linalg::symmetric_inverse(d.N); // LDLT of the whole system (linalg's shared kernel)
    return d;
}

// |a - b| within `tol` of the scale sqrt(C_ii C_jj) of the entry (cofactors of parameters of
// very different units: mm, rad, px, and distortion coefficients of 1e-9).
void expect_cofactor(const char *what, double a, double b, double cii, double cjj, double tol)
{
    const double scale = std::sqrt(cii * cjj);
    if (!(std::fabs(a - b) <= tol * scale)) {
        std::printf("%s: block %.12g dense %.12g (scale %.3g)\n", what, a, b, scale);
        fail();
    }
}

void compare_with_dense(const Problem &p, const Options &opt, const Result &r)
{
    const Statistics &st = r.statistics;
    const Layout l = layout_of(p, opt.fixed);
    const Dense d = dense_reference(p, r.parameters, l);
    // Both sides invert the same matrix in double precision; its condition number after unit
    // diagonal scaling is below 1e7 here, so the two inverses agree to ~1e-9 of each entry's
    // scale. 1e-6 leaves margin; an entry taken from the wrong block or image differs by the
    // size of the correlations themselves (1e-2 .. 1).
    const double tol = 1e-6;
    assert_int_equal(st.unknowns, l.size);
    assert_int_equal(st.equations, d.equations);
    assert_int_equal(st.redundancy, d.equations - l.size);
    assert_int_equal(int(st.free.size()), l.size);
    // The minimum: the gradient is ~0 against its scale sqrt(N_ii cost).
    for (int a = 0; a < l.size; a++)
        assert_true(std::fabs(d.gradient(a)) <= 1e-3 * std::sqrt(d.N(a, a) * d.cost));
    // sigma0 from the same cost.
    assert_true(std::fabs(st.sigma0 - std::sqrt(d.cost / (d.equations - l.size))) <= 1e-9 * st.sigma0);
    // Statistics::free names the dense order.
    {
        int a = 0;
        for (int k = 0; k < kIntrinsics; k++)
            if (l.intrinsic[k] >= 0) {
                assert_int_equal(st.free[a].image, -1);
                assert_int_equal(st.free[a].index, k);
                a++;
            }
        for (size_t j = 0; j < p.images.size(); j++)
            for (int k = 0; k < kExtrinsics; k++)
                if (l.pose[j][k] >= 0) {
                    assert_int_equal(st.free[a].image, int(j));
                    assert_int_equal(st.free[a].index, k);
                    a++;
                }
    }
    auto dense_c = [&](int a, int b) { return a < 0 || b < 0 ? 0.0 : d.C(a, b); };
    auto diag = [&](int a) { return a < 0 ? 0.0 : d.C(a, a); };
    // Intrinsics block; fixed rows and columns zero.
    for (int k = 0; k < kIntrinsics; k++)
        for (int q = 0; q < kIntrinsics; q++) {
            const int a = l.intrinsic[k], b = l.intrinsic[q];
            if (a < 0 || b < 0) {
                assert_true(st.cofactor_intrinsics(k, q) == 0);
                continue;
            }
            expect_cofactor("cofactor_intrinsics", st.cofactor_intrinsics(k, q), dense_c(a, b), diag(a), diag(b), tol);
        }
    for (size_t j = 0; j < p.images.size(); j++) {
        for (int k = 0; k < kIntrinsics; k++)
            for (int e = 0; e < kExtrinsics; e++) {
                const int a = l.intrinsic[k], b = l.pose[j][e];
                if (a < 0 || b < 0) {
                    assert_true(st.cofactor_intrinsics_pose[j](k, e) == 0);
                    continue;
                }
                expect_cofactor("cofactor_intrinsics_pose", st.cofactor_intrinsics_pose[j](k, e), dense_c(a, b),
                                diag(a), diag(b), tol);
            }
        for (int e = 0; e < kExtrinsics; e++)
            for (int f = 0; f < kExtrinsics; f++) {
                const int a = l.pose[j][e], b = l.pose[j][f];
                if (a < 0 || b < 0) {
                    assert_true(st.cofactor_pose[j](e, f) == 0);
                    continue;
                }
                expect_cofactor("cofactor_pose", st.cofactor_pose[j](e, f), dense_c(a, b), diag(a), diag(b), tol);
            }
        for (int e = 0; e < kExtrinsics; e++) {
            const double s = l.pose[j][e] < 0 ? 0 : st.sigma0 * std::sqrt(diag(l.pose[j][e]));
            assert_true(std::fabs(st.sigma_poses[j](e) - s) <= tol * s);
        }
    }
    for (int k = 0; k < kIntrinsics; k++) {
        const double s = l.intrinsic[k] < 0 ? 0 : st.sigma0 * std::sqrt(diag(l.intrinsic[k]));
        assert_true(std::fabs(st.sigma_intrinsics(k) - s) <= tol * s);
    }
    // The dense matrices of --full-covariance, pose-pose blocks of different images included.
    if (opt.full_covariance) {
        assert_int_equal(int(st.cofactor.rows()), l.size);
        assert_int_equal(int(st.correlation.rows()), l.size);
        for (int a = 0; a < l.size; a++)
            for (int b = 0; b < l.size; b++) {
                expect_cofactor("cofactor", st.cofactor(a, b), d.C(a, b), d.C(a, a), d.C(b, b), tol);
                const double rho = d.C(a, b) / std::sqrt(d.C(a, a) * d.C(b, b));
                assert_true(std::fabs(st.correlation(a, b) - rho) <= tol);
            }
    } else {
        assert_int_equal(int(st.cofactor.size()), 0);
    }
    // Per observation: redundancy numbers and w, from the dense C.
    const zc_intrinsics in = to_zc(r.parameters.intrinsics, p.r0);
    double sum_r = 0;
    for (size_t j = 0; j < p.images.size(); j++) {
        PoseFrame frame;
        make_pose_frame(r.parameters.poses[j], &frame);
        assert_int_equal(int(st.points[j].size()), int(p.images[j].points.size()));
        for (size_t i = 0; i < p.images[j].points.size(); i++) {
            const ImagePoint &pt = p.images[j].points[i];
            Eigen::Vector2d v;
            Jacobian2x10 Ji;
            Jacobian2x6 Je;
            collinearity(in, frame, pt.X, pt.x, &v, &Ji, &Je);
            for (int c = 0; c < 2; c++) {
                const Eigen::VectorXd a = dense_row(l, j, Ji, Je, c);
                const double rk = 1 - pt.weight * a.dot(linalg::times(d.C, a));
                const double wk = v(c) * std::sqrt(pt.weight) / (st.sigma0 * std::sqrt(rk));
                const PointStatistics &ps = st.points[j][i];
                // r in [0, 1] from 1 - h: absolute 1e-9; w relative to its size.
                if (!(std::fabs(ps.redundancy(c) - rk) <= 1e-9) ||
                    !(std::fabs(ps.w_test(c) - wk) <= 1e-7 * (1 + std::fabs(wk)))) {
                    std::printf("image %zu point %zu coordinate %d: r %.12g (dense %.12g), w %.12g (dense %.12g)\n", j,
                                i, c, ps.redundancy(c), rk, ps.w_test(c), wk);
                    fail();
                }
                assert_true(std::fabs(ps.residual(c) - v(c)) <= 1e-12 * (1 + std::fabs(v(c))));
                sum_r += rk;
            }
        }
    }
    // The redundancy numbers add up to the redundancy N - u (trace of the hat matrix = u).
    assert_true(std::fabs(sum_r - st.redundancy) <= 1e-6 * st.redundancy);
}

// Per-point weights: sigma drawn from [0.1, 0.4] px, the noise drawn with it.
void reweight(Problem &p, std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> sig(0.1, 0.4);
    std::normal_distribution<double> noise(0, 1);
    for (auto &im : p.images)
        for (auto &pt : im.points) {
            const double s = sig(rng);
            pt.x += s * Eigen::Vector2d(noise(rng), noise(rng));
            pt.weight = 1 / (s * s);
        }
}

void check(Problem p, const simulate::Camera &cam, bool full_covariance)
{
    Options opt;
    opt.fixed.intrinsics(P3) = true;
    opt.fixed.poses.assign(p.images.size(), Eigen::Matrix<bool, kExtrinsics, 1>::Constant(false));
    opt.fixed.poses[1](GAMMA) = true; // one fixed pose parameter in the middle of the vector
    opt.full_covariance = full_covariance;
    Parameters init = initial_values(p, {cam.width, cam.height});
    Result r = adjust::adjust(p, init, opt);
    assert_true(r.converged);
    // The fixed parameter stayed.
    assert_true(r.parameters.poses[1](GAMMA) == init.poses[1](GAMMA));
    compare_with_dense(p, opt, r);
}

// case-I's 3-plane object with a real lens's distortion, 3 images (96 .. 363 points: the
// evaluation runs on one thread), with and without the dense matrices.
void small_problem_matches_the_dense_inverse(void **state)
{
    (void)state;
    simulate::Scenario s = simulate::scenario("case-I", 3);
    s.camera.intrinsics(A1) = 2e-3;
    s.camera.intrinsics(A2) = -3e-4;
    s.camera.intrinsics(P1) = 4e-6;
    std::mt19937_64 rng(5);
    Problem p = simulate::observe(s.target, s.camera, s.poses, 0.0, false, rng);
    reweight(p, rng);
    check(p, s.camera, true);
    check(p, s.camera, false);
}

// A 12 x 12 board seen 20 times (2880 points: the evaluation runs on every core).
void board_of_2880_points_matches_the_dense_inverse(void **state)
{
    (void)state;
    simulate::Camera cam;
    cam.intrinsics.setZero();
    cam.intrinsics(X0) = 352;
    cam.intrinsics(Y0) = 347;
    cam.intrinsics(FX) = 1000;
    cam.intrinsics(FY) = 1002;
    cam.intrinsics(A1) = 1e-3;
    cam.width = cam.height = 700;
    Pose base;
    base << 0, 0, 1300, 0, 0, 0;
    auto poses = simulate::orbit_poses(base, Eigen::Vector3d::Zero(), 20, simulate::deg(25), simulate::deg(10));
    poses[0] = simulate::look_at(Eigen::Vector3d(300, 0, 1250), Eigen::Vector3d(0, 0, 0), 0.05);
    std::mt19937_64 rng(9);
    Problem p = simulate::observe(simulate::shifted_planes(12, 12, 40, 1, 0), cam, poses, 0.0, false, rng);
    size_t points = 0;
    for (const auto &im : p.images)
        points += im.points.size();
    assert_true(points >= 2000);
    reweight(p, rng);
    check(p, cam, true);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(small_problem_matches_the_dense_inverse),
        cmocka_unit_test(board_of_2880_points_matches_the_dense_inverse),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
