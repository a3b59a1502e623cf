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

// Starts the threads that parallel_for keeps between loops (up to `jobs` - 1 of them, the
// caller being the last) now, ahead of the first loop: a batch command calls it at its start so
// that they are ready, their heaps prepared (cli/heap.h), while it reads its input. Best effort
// (where no thread can be started, the loops start their own as before); nothing for jobs <= 1.
void start_pool(int jobs);

// Threads for a loop over the images of a problem with `points` observed points in all (the
// adjustment, its initial values, its statistics and RESULT.yaml): 1 below 2,000 points, where
// the threads' start-up would dominate, else every core, at most 8.
int jobs_for_points(std::size_t points);

} // namespace zc::cli
