// Parallel loops of the host tool (`detect -j N`, `grid -j N`).
#pragma once

#include <cstddef>
#include <functional>

#include "cli/args.h"

namespace zc::cli {

// The --jobs option (-j N): 1..256 worker threads; absent means every core
// (std::thread::hardware_concurrency, 1 when unknown). UsageError naming the option otherwise.
int jobs_option(const Args &args);

// Runs body(i) for i = 0..n-1 on up to `jobs` threads (the calling thread is one of them), items
// taken in increasing order. Results must be stored by index, so output does not depend on jobs.
// When a body throws, no item after it is started; items already running finish; then the
// exception of the smallest failing index is rethrown, so the error reported is the one a serial
// run (jobs = 1) reports.
void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)> &body);

// Threads for a loop over the images of a problem with `points` observed points in all (the
// adjustment, its initial values, its statistics and RESULT.yaml): 1 below 2,000 points, where
// the threads' start-up would dominate, else every core, at most 8.
int jobs_for_points(std::size_t points);

} // namespace zc::cli
