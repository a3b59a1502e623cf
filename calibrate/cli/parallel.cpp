#include "cli/parallel.h"

#include "cli/heap.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <system_error>
#include <vector>

#include <unistd.h>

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

namespace {

// One parallel_for's shared state: items taken in increasing order by every thread that runs
// `work`, the first failure (smallest index) kept.
struct Loop {
    std::size_t n;
    const std::function<void(std::size_t)> *body;
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> stop_after; // no item at or after the first failure is started
    std::mutex mutex;
    std::size_t failed_index;
    std::exception_ptr failure;

    Loop(std::size_t n_, const std::function<void(std::size_t)> &b) : n(n_), body(&b), stop_after(n_), failed_index(n_) {}

    void work()
    {
        for (;;) {
            std::size_t i = next.fetch_add(1);
            if (i >= n || i >= stop_after.load())
                return;
            try {
                (*body)(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                if (i < failed_index) {
                    failed_index = i;
                    failure = std::current_exception();
                    stop_after.store(i);
                }
            }
        }
    }
};

// Threads that outlive one loop: a calibration runs a few dozen parallel loops of a few
// milliseconds each, and starting their threads anew each time (clone, a stack, a malloc arena
// touched afresh) cost about a tenth of `zoomcal calibrate` at 80 images. The pool grows to the
// largest number of helpers asked for and serves one loop at a time; a loop started while
// another runs (a nested loop inside a loop's body, or from a second thread) gets threads of its
// own, as before the pool. After fork() the child does not use its parent's pool.
class Pool {
public:
    // Runs loop.work() on `helpers` pool threads and the caller; false (nothing run) when the
    // pool is busy or cannot grow.
    bool run(Loop &loop, std::size_t helpers)
    {
        if (pid_ != getpid())
            return false;
        std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
        if (!lock.owns_lock() || busy_)
            return false;
        if (!grow(helpers))
            return false; // no more threads to be had: the caller's own fallback
        busy_ = true;
        loop_ = &loop;
        wanted_ = helpers;
        running_ = 0;
        generation_++;
        lock.unlock();
        wake_.notify_all();
        loop.work();
        lock.lock();
        // Every item is taken: helpers not yet awake need not start, and none may still hold
        // `loop` (the caller's stack) when this returns.
        wanted_ = 0;
        done_.wait(lock, [this] { return running_ == 0; });
        loop_ = nullptr;
        busy_ = false;
        return true;
    }

    // Grows the pool to `helpers` threads now, without a loop for them (start_pool).
    void start(std::size_t helpers)
    {
        if (pid_ != getpid())
            return;
        std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
        if (lock.owns_lock() && !busy_)
            grow(helpers);
    }

    ~Pool()
    {
        if (pid_ != getpid())
            return; // a forked child: the threads (and perhaps the lock) are its parent's; left alone
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stopping_ = true;
        }
        wake_.notify_all();
        for (std::thread &t : *threads_)
            t.join();
        delete threads_;
    }

private:
    // With mutex_ held: at least `helpers` threads; false when fewer could be started.
    bool grow(std::size_t helpers)
    {
        try {
            while (threads_->size() < helpers)
                threads_->emplace_back([this] { serve(); });
        } catch (const std::system_error &) {
        }
        return threads_->size() >= helpers;
    }

    void serve()
    {
        prepare_thread_heap(); // a batch command's: this thread's arena as its main heap (heap.h)
        std::unique_lock<std::mutex> lock(mutex_);
        std::uint64_t seen = generation_;
        for (;;) {
            wake_.wait(lock, [&] { return stopping_ || (generation_ != seen && wanted_ > 0); });
            if (stopping_)
                return;
            seen = generation_;
            wanted_--;
            running_++;
            Loop *loop = loop_;
            lock.unlock();
            loop->work();
            lock.lock();
            if (--running_ == 0)
                done_.notify_all();
        }
    }

    std::mutex mutex_;
    std::condition_variable wake_, done_;
    std::vector<std::thread> *threads_ = new std::vector<std::thread>; // leaked in a forked child
    Loop *loop_ = nullptr;
    std::uint64_t generation_ = 0;
    std::size_t wanted_ = 0, running_ = 0;
    bool busy_ = false, stopping_ = false;
    const pid_t pid_ = getpid();
};

Pool &pool()
{
    static Pool p;
    return p;
}

} // namespace

void start_pool(int jobs)
{
    if (jobs > 1)
        pool().start(std::size_t(jobs - 1));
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
    Loop loop(n, body);
    if (!pool().run(loop, workers - 1)) {
        std::vector<std::thread> threads;
        threads.reserve(workers - 1);
        for (std::size_t t = 1; t < workers; t++)
            threads.emplace_back([&loop] {
                prepare_thread_heap(); // an arena used before is found at once (cli/heap.h)
                loop.work();
            });
        loop.work();
        for (std::thread &t : threads)
            t.join();
    }
    if (loop.failure)
        std::rethrow_exception(loop.failure);
}

} // namespace zc::cli
