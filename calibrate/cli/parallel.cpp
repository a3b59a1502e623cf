#include "cli/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace zc::cli {

int jobs_option(const Args &args)
{
    if (!args.has("jobs")) {
        unsigned n = std::thread::hardware_concurrency();
        return n == 0 ? 1 : static_cast<int>(std::min(n, 256u));
    }
    long j = args.integer("jobs");
    if (j < 1 || j > 256)
        throw UsageError("option --jobs (-j) must be in [1, 256], not " + std::to_string(j));
    return static_cast<int>(j);
}

int jobs_for_points(std::size_t points)
{
    const unsigned n = std::thread::hardware_concurrency();
    return points < 2000 || n < 2 ? 1 : static_cast<int>(std::min(n, 8u));
}

void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)> &body)
{
    if (n == 0)
        return;
    std::size_t workers = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(jobs, 1)));
    if (workers == 1) {
        for (std::size_t i = 0; i < n; i++)
            body(i);
        return;
    }
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> stop_after{n}; // no item at or after the first failure is started
    std::mutex mutex;
    std::size_t failed_index = n;
    std::exception_ptr failure;
    auto work = [&]() {
        for (;;) {
            std::size_t i = next.fetch_add(1);
            if (i >= n || i >= stop_after.load())
                return;
            try {
                body(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                if (i < failed_index) {
                    failed_index = i;
                    failure = std::current_exception();
                    stop_after.store(i);
                }
            }
        }
    };
    std::vector<std::thread> threads;
    threads.reserve(workers - 1);
    for (std::size_t t = 1; t < workers; t++)
        threads.emplace_back(work);
    work();
    for (std::thread &t : threads)
        t.join();
    if (failure)
        std::rethrow_exception(failure);
}

} // namespace zc::cli
