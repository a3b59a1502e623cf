// The simulation studies of the paper, on a Scenario (scenarios.h):
//   estimate()          one noisy adjustment: true, computed and sigma-hat per parameter of
//                       Table 2 (fx, fy, x0, y0, Tx, Ty, Tz, alpha, beta, gamma of the first
//                       image; angles in degrees) and their correlation matrix (Tables 3-4)
//   fixed_offsets()     the same observations adjusted with (x0, y0) held at offsets from the
//                       truth: Table 5 (x0 or y0 5 px off) and Tables 8-9 (d = (1,1), (2,2),
//                       (4,4) px)
//   sweep_noise()       sigma-hat of every parameter against the noise (Fig. 6)
//   sweep_images()      sigma-hat against the number of images (Fig. 7)
//   monte_carlo()       the spread of each estimate over many trials against the mean
//                       predicted sigma (honest uncertainty)
// Everything is computed by the real adjustment from generated observations; nothing is
// tabulated.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "simulate/scenarios.h"

namespace zc::simulate {

// The ten parameters of the paper's tables, in their order.
const std::vector<std::string> &table_parameters();

struct Estimate {
    std::vector<double> truth, computed, sigma; // per table_parameters(), angles in degrees
    double sigma0 = 0;
    Eigen::MatrixXd correlation; // 10 x 10 in table_parameters() order
    int points = 0;
};

// One adjustment of the scenario's observations with its noise, from the true values
// (the paper's near-true initial values). `fix_principal_point` holds x0, y0 at the given
// values when not null.
Estimate estimate(const Scenario &s, std::mt19937_64 &rng, const Eigen::Vector2d *fix_principal_point = nullptr);

struct OffsetCase {
    std::string label;
    bool fix_x0 = false, fix_y0 = false;
    Eigen::Vector2d offset = Eigen::Vector2d::Zero(); // px from the truth
};

// The same noisy observations adjusted once per case (a case fixing nothing is the full
// calibration). Returns one Estimate per case.
std::vector<Estimate> fixed_offsets(const Scenario &s, std::mt19937_64 &rng, const std::vector<OffsetCase> &cases);

struct Sweep {
    std::vector<double> x;                   // noise (px) or number of images
    std::vector<std::vector<double>> sigma;  // [point][parameter], table_parameters() order
};

// Fig. 6: the scenario as given, at each noise level.
Sweep sweep_noise(Scenario s, const std::vector<double> &noise, std::mt19937_64 &rng);
// Fig. 7: the scenario's first pose plus orbiting ones (scenarios.h), m images each.
Sweep sweep_images(Scenario s, const std::vector<int> &images, double noise, std::mt19937_64 &rng);

struct MonteCarlo {
    int trials = 0;
    std::vector<double> predicted; // mean sigma-hat per parameter
    std::vector<double> spread;    // standard deviation of the estimates
    std::vector<double> bias;      // mean estimate - truth
};

MonteCarlo monte_carlo(const Scenario &s, int trials, std::mt19937_64 &rng);

} // namespace zc::simulate
