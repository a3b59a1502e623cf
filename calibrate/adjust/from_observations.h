// Builds an adjustment problem from parsed observations (io/observations.h): images in
// order of first appearance, weight 1/sigma^2 when the row has a sigma, else 1.
#pragma once

#include "adjust/adjustment.h"
#include "io/observations.h"

namespace zc::adjust {

Problem problem_from_observations(const std::vector<Observation> &obs, const std::string &source, double r0);

} // namespace zc::adjust
