#include "simulate/studies.h"

#include <cmath>

namespace zc::simulate {

using namespace adjust;

const std::vector<std::string> &table_parameters()
{
    static const std::vector<std::string> names = {"fx", "fy", "x0", "y0", "Tx", "Ty", "Tz", "alpha", "beta", "gamma"};
    return names;
}

// Flat index of each table parameter in the full vector (first image's pose).
static const int kTableIndex[10] = {FX, FY, X0, Y0, kIntrinsics + TX, kIntrinsics + TY, kIntrinsics + TZ,
                                    kIntrinsics + ALPHA, kIntrinsics + BETA, kIntrinsics + GAMMA};

static double value_of(const Parameters &p, int flat)
{
    return flat < kIntrinsics ? p.intrinsics(flat) : p.poses[0](flat - kIntrinsics);
}

static double sigma_of(const Statistics &st, int flat)
{
    return flat < kIntrinsics ? st.sigma_intrinsics(flat) : st.sigma_poses[0](flat - kIntrinsics);
}

static bool is_angle(int t) { return t >= 7; }

static Estimate summarise(const Scenario &s, const Problem &p, const Result &r)
{
    Estimate e;
    Parameters truth;
    truth.intrinsics = s.camera.intrinsics;
    truth.poses = s.poses;
    for (int t = 0; t < 10; t++) {
        double k = is_angle(t) ? to_deg(1.0) : 1.0;
        e.truth.push_back(k * value_of(truth, kTableIndex[t]));
        e.computed.push_back(k * value_of(r.parameters, kTableIndex[t]));
        e.sigma.push_back(k * sigma_of(r.statistics, kTableIndex[t]));
    }
    e.sigma0 = r.statistics.sigma0;
    // Correlations among the table parameters (0 for a fixed one).
    const auto &fr = r.statistics.free;
    std::vector<int> pos(10, -1);
    for (size_t a = 0; a < fr.size(); a++) {
        int flat = fr[a].image < 0 ? fr[a].index : (fr[a].image == 0 ? kIntrinsics + fr[a].index : -1);
        for (int t = 0; t < 10; t++)
            if (flat == kTableIndex[t])
                pos[t] = int(a);
    }
    e.correlation = Eigen::MatrixXd::Zero(10, 10);
    for (int a = 0; a < 10; a++)
        for (int b = 0; b < 10; b++)
            if (pos[a] >= 0 && pos[b] >= 0)
                e.correlation(a, b) = r.statistics.correlation(pos[a], pos[b]);
    for (const auto &im : p.images)
        e.points += int(im.points.size());
    return e;
}

static Result adjust_scenario(const Scenario &s, const Problem &p, const Eigen::Vector2d *pp)
{
    Parameters init;
    init.intrinsics = s.camera.intrinsics;
    init.poses = s.poses;
    Options opt;
    opt.fixed = s.fixed;
    opt.full_covariance = true;
    if (pp) {
        init.intrinsics(X0) = (*pp)(0);
        init.intrinsics(Y0) = (*pp)(1);
        opt.fixed.intrinsics(X0) = opt.fixed.intrinsics(Y0) = true;
    }
    return adjust::adjust(p, init, opt);
}

Estimate estimate(const Scenario &s, std::mt19937_64 &rng, const Eigen::Vector2d *fix_principal_point)
{
    Problem p = observe(s.target, s.camera, s.poses, s.sigma, false, rng);
    return summarise(s, p, adjust_scenario(s, p, fix_principal_point));
}

std::vector<Estimate> fixed_offsets(const Scenario &s, std::mt19937_64 &rng, const std::vector<OffsetCase> &cases)
{
    Problem p = observe(s.target, s.camera, s.poses, s.sigma, false, rng);
    std::vector<Estimate> out;
    for (const OffsetCase &c : cases) {
        Parameters init;
        init.intrinsics = s.camera.intrinsics;
        init.intrinsics(X0) += c.offset(0);
        init.intrinsics(Y0) += c.offset(1);
        init.poses = s.poses;
        Options opt;
        opt.fixed = s.fixed;
        opt.full_covariance = true;
        opt.fixed.intrinsics(X0) = c.fix_x0;
        opt.fixed.intrinsics(Y0) = c.fix_y0;
        out.push_back(summarise(s, p, adjust::adjust(p, init, opt)));
    }
    return out;
}

static std::vector<double> sigmas_of(const Scenario &s, std::mt19937_64 &rng)
{
    return estimate(s, rng).sigma;
}

Sweep sweep_noise(Scenario s, const std::vector<double> &noise, std::mt19937_64 &rng)
{
    Sweep sw;
    for (double n : noise) {
        s.sigma = n;
        sw.x.push_back(n);
        sw.sigma.push_back(sigmas_of(s, rng));
    }
    return sw;
}

Sweep sweep_images(Scenario s, const std::vector<int> &images, double noise, std::mt19937_64 &rng)
{
    Sweep sw;
    const Pose base = s.poses.at(0);
    s.sigma = noise;
    for (int m : images) {
        s.poses = orbit_poses(base, s.aim, m, deg(15), deg(10));
        sw.x.push_back(m);
        sw.sigma.push_back(sigmas_of(s, rng));
    }
    return sw;
}

MonteCarlo monte_carlo(const Scenario &s, int trials, std::mt19937_64 &rng)
{
    MonteCarlo mc;
    mc.trials = trials;
    std::vector<double> sum(10, 0), sum2(10, 0), pred(10, 0), truth;
    for (int t = 0; t < trials; t++) {
        Estimate e = estimate(s, rng);
        truth = e.truth;
        for (int k = 0; k < 10; k++) {
            double d = e.computed[k] - e.truth[k];
            sum[k] += d;
            sum2[k] += d * d;
            pred[k] += e.sigma[k];
        }
    }
    for (int k = 0; k < 10; k++) {
        double mean = sum[k] / trials;
        mc.bias.push_back(mean);
        mc.spread.push_back(std::sqrt(std::max(0.0, (sum2[k] - trials * mean * mean) / (trials - 1))));
        mc.predicted.push_back(pred[k] / trials);
    }
    return mc;
}

} // namespace zc::simulate
