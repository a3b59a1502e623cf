// The adjustment with data snooping, made safe against gross blunders (a mislabelled cross, a
// reflection: hundreds or thousands of sigmas). Least squares with such a point at full weight
// bends every parameter towards it (distortion most), may not converge, and data snooping then
// removes good points; the robust start of initial_values() alone does not prevent that,
// because the least squares starts from it with the blunder at full weight.
//
// So, before the least squares:
//   1. a robust pass: iteratively reweighted adjustments (Cauchy weights on each point's
//      normalised residual, scale from the median) over the caller's free parameters: the
//      first to convergence, then one Gauss-Newton step per reweighting, at most 8 rounds,
//      ending once a reweighting moves the estimate by less than 1e-3 of its sigmas or every
//      point is within half the gross limit (nothing left for step 2 to find);
//   2. points whose normalised residual there exceeds kGross = 20 robust sigmas (a normal error
//      does so with probability 1e-87; real model errors of a few sigma stay far below) are
//      set aside, at most SnoopingOptions::max_fraction of them and never below
//      min_points_per_image in an image;
//   3. adjust_with_data_snooping() on the rest, as always, from the robust estimate;
//   4. each point set aside is tested against the final adjustment (its normalised residual
//      with the final sigma0): one within the critical value is taken back and the snooping
//      repeated; the others are reported first among the removed points, with their w.
// With max_fraction 0 (no snooping) nothing is set aside: the plain adjustment.
#pragma once

#include "adjust/snooping.h"

namespace zc::adjust {

// As adjust_with_data_snooping (same result, same errors), robust against gross blunders.
SnoopingResult adjust_robustly(const Problem &problem, const Parameters &initial, const Options &options,
                               const SnoopingOptions &snooping = {});

} // namespace zc::adjust
