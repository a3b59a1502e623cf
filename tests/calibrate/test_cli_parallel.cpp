// The host tool's parallel loop (cli/parallel.h: -j N) and progress line (cli/progress.h).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "cli/args.h"
#include "cli/heap.h"
#include "cli/parallel.h"
#include "cli/progress.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

namespace {

// Every index runs exactly once, on several threads, and results stored by index do not
// depend on the number of jobs.
void every_index_once_for_any_jobs(void **)
{
    for (int jobs : {1, 2, 3, 8}) {
        std::vector<std::atomic<int>> hits(1000);
        std::vector<double> out(1000);
        cli::parallel_for(hits.size(), jobs, [&](std::size_t i) {
            hits[i]++;
            out[i] = static_cast<double>(i) * 0.5;
        });
        for (std::size_t i = 0; i < hits.size(); i++) {
            assert_int_equal(hits[i].load(), 1);
            assert_true(out[i] == static_cast<double>(i) * 0.5);
        }
    }
    cli::parallel_for(0, 4, [](std::size_t) { fail(); }); // nothing to do: body never called
}

// Several items fail: the error rethrown is the one of the smallest index (what jobs = 1 reports),
// every item before it ran once, and items well after it are not started. Items after the first
// failure hold until it has thrown and then take 2 ms, so that without the stop the other
// workers would run all 162 of them; with it each has at most one in flight when the failure
// is recorded, and more only while the failing thread is kept off the processor (a loaded
// machine): the bound, 40, is far below 162.
void the_first_failure_in_order_is_reported(void **)
{
    for (int jobs : {1, 2, 4}) {
        std::vector<std::atomic<int>> ran(200);
        std::atomic<bool> thrown{false};
        std::string what;
        try {
            cli::parallel_for(ran.size(), jobs, [&](std::size_t i) {
                ran[i]++;
                if (i == 37) {
                    thrown = true;
                    throw std::runtime_error("item 37");
                }
                if (i > 37) {
                    while (!thrown)
                        std::this_thread::yield();
                    std::this_thread::sleep_for(std::chrono::milliseconds(2));
                }
                if (i == 38 || i == 120)
                    throw std::runtime_error("item " + std::to_string(i));
            });
        } catch (const std::runtime_error &e) {
            what = e.what();
        }
        assert_string_equal(what.c_str(), "item 37");
        for (std::size_t i = 0; i <= 37; i++)
            assert_int_equal(ran[i].load(), 1);
        int late = 0;
        for (std::size_t i = 38; i < ran.size(); i++) {
            assert_true(ran[i].load() <= 1);
            late += ran[i].load();
        }
        if (jobs == 1)
            assert_int_equal(late, 0);
        else if (late > 40)
            fail_msg("%d items after the failure ran with %d jobs", late, jobs);
    }
}

// The loop's threads outlive it (a pool): many loops in a row, a loop inside a loop's body, and
// loops from two threads at once (one of which gets threads of its own) each run every index
// once with the right results.
double sum_of_halves(std::size_t n, int jobs)
{
    std::vector<double> out(n);
    cli::parallel_for(n, jobs, [&](std::size_t i) { out[i] = static_cast<double>(i) * 0.5; });
    double s = 0;
    for (double x : out)
        s += x;
    return s;
}

void loops_in_a_row_nested_and_concurrent(void **)
{
    for (int round = 0; round < 300; round++) {
        const std::size_t n = 1 + static_cast<std::size_t>(round % 17);
        const int jobs = 2 + round % 3;
        assert_true(sum_of_halves(n, jobs) == 0.25 * double(n) * double(n - 1));
    }
    std::vector<double> inner(40);
    cli::parallel_for(inner.size(), 3, [&](std::size_t i) { inner[i] = sum_of_halves(i + 1, 2); });
    for (std::size_t i = 0; i < inner.size(); i++)
        assert_true(inner[i] == 0.25 * double(i + 1) * double(i));
    double a = 0, b = 0;
    std::thread other([&] {
        for (int r = 0; r < 50; r++)
            a += sum_of_halves(1000, 2);
    });
    for (int r = 0; r < 50; r++)
        b += sum_of_halves(1000, 2);
    other.join();
    assert_true(a == 50 * 0.25 * 1000 * 999);
    assert_true(b == a);
}

// A child forked after loops have run (the parent's threads do not exist in it) runs its own.
void a_forked_child_runs_loops_of_its_own(void **)
{
    assert_true(sum_of_halves(100, 2) == 0.25 * 100 * 99);
    const pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0)
        _exit(sum_of_halves(500, 3) == 0.25 * 500 * 499 ? 0 : 3);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
}

// Transparent huge pages enabled (always or madvise).
[[maybe_unused]] bool huge_pages_enabled()
{
    std::string thp;
    if (std::FILE *f = std::fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r")) {
        char line[128] = {0};
        if (std::fgets(line, sizeof line, f))
            thp = line;
        std::fclose(f);
    }
    return !thp.empty() && thp.find("[never]") == std::string::npos;
}

// The VmFlags line of the mapping of /proc/self/smaps that holds `p`; empty when none does.
[[maybe_unused]] std::string vm_flags_of(const void *p)
{
    const auto at = reinterpret_cast<std::uintptr_t>(p);
    std::FILE *f = std::fopen("/proc/self/smaps", "r");
    if (!f)
        return "";
    char line[512];
    bool inside = false;
    std::string flags;
    while (std::fgets(line, sizeof line, f)) {
        unsigned long long a = 0, b = 0;
        char dash = 0;
        if (std::sscanf(line, "%llx%c%llx", &a, &dash, &b) == 3 && dash == '-')
            inside = a <= at && at < b;
        else if (inside && std::strncmp(line, "VmFlags:", 8) == 0) {
            flags = line;
            break;
        }
    }
    std::fclose(f);
    return flags;
}

// prepare_batch_heap: the heap grows by the reserve at once (address space), a block below the
// mmap threshold then comes from inside it, and huge pages are advised exactly where the kernel
// has transparent huge pages enabled, with the heap's use starting at a 2 MiB boundary (the pad
// below it at most 2 MiB + 64 KiB). Before it, prepare_thread_heap does nothing. Under
// AddressSanitizer malloc is the sanitizer's, not glibc's heap: only that nothing breaks is
// checked.
void batch_heap_reserves_and_advises(void **)
{
    assert_false(cli::prepare_thread_heap());
    const cli::BatchHeap h = cli::prepare_batch_heap(std::size_t(64) << 20);
    std::vector<char> block(std::size_t(16) << 20, 1); // 16 MiB, below the 32 MiB threshold
    assert_int_equal(block[12345], 1);
#if defined(__SANITIZE_ADDRESS__)
    (void)h;
#else
    assert_true(h.reserved >= (std::size_t(64) << 20));
    const char *top = static_cast<const char *>(sbrk(0));
    assert_true(block.data() + block.size() <= top);
    assert_true(block.data() + h.reserved + (std::size_t(2) << 20) >= top); // within the heap's reserve
    if (!huge_pages_enabled()) {
        print_message("transparent huge pages unavailable or never: the advice is not checked\n");
        return;
    }
    assert_true(h.huge_pages);
    assert_true(h.padded > (std::size_t(64) << 10) && h.padded <= (std::size_t(2112) << 10));
    assert_true(vm_flags_of(block.data()).find(" hg") != std::string::npos);
#endif
}

// prepare_thread_heap, on a thread started after prepare_batch_heap (the test above): the
// thread's own arena is advised for huge pages (its blocks lie in a mapping flagged hg), once:
// a second call finds it advised. Under AddressSanitizer (no glibc arenas) it does nothing.
void thread_heap_advised_after_batch_heap(void **)
{
    bool first = false, second = false;
    std::string flags;
    std::thread t([&] {
        first = cli::prepare_thread_heap();
        second = cli::prepare_thread_heap();
        std::vector<char> block(std::size_t(4) << 20, 1);
        flags = vm_flags_of(block.data());
    });
    t.join();
#if defined(__SANITIZE_ADDRESS__)
    assert_false(first);
    assert_false(second);
#else
    if (!huge_pages_enabled()) {
        print_message("transparent huge pages unavailable or never: the advice is not checked\n");
        return;
    }
    assert_true(first);
    assert_true(second);
    assert_true(flags.find(" hg") != std::string::npos);
#endif
}

cli::Args parse(std::vector<std::string> words)
{
    std::vector<char *> argv;
    for (std::string &w : words)
        argv.push_back(&w[0]);
    return cli::Args(static_cast<int>(argv.size()), argv.data(), {"jobs", "output"});
}

void jobs_option_forms_and_bounds(void **)
{
    assert_int_equal(cli::jobs_option(parse({"detect", "-j", "3"})), 3);
    assert_int_equal(cli::jobs_option(parse({"detect", "-j5"})), 5);
    assert_int_equal(cli::jobs_option(parse({"detect", "-j=7"})), 7);
    assert_int_equal(cli::jobs_option(parse({"detect", "--jobs", "2"})), 2);
    unsigned cores = std::thread::hardware_concurrency();
    assert_int_equal(cli::jobs_option(parse({"detect"})), cores ? static_cast<int>(cores) : 1);
    for (const char *bad : {"0", "-1", "257"}) {
        bool refused = false;
        try {
            cli::jobs_option(parse({"detect", "-j", bad}));
        } catch (const UsageError &e) {
            refused = std::strstr(e.what(), "--jobs") != nullptr;
        }
        assert_true(refused);
    }
    bool refused = false;
    try {
        parse({"detect", "-j", "x"}).integer("jobs");
    } catch (const UsageError &) {
        refused = true;
    }
    assert_true(refused);
}

void progress_line_text(void **)
{
    using P = cli::Progress;
    assert_string_equal(P::format_line("zoomcal detect", "images", 0, 120, 0).c_str(),
                        "zoomcal detect: 0/120 images, -- left");
    // 30 of 120 in 10 s: 3/s, 90 left take 30 s
    assert_string_equal(P::format_line("zoomcal detect", "images", 30, 120, 10).c_str(),
                        "zoomcal detect: 30/120 images, 3.0/s, 30 s left");
    // 2 of 50 settings in 20 s: 10 s each, 48 left take 8 min
    assert_string_equal(P::format_line("zoomcal grid", "settings", 2, 50, 20).c_str(),
                        "zoomcal grid: 2/50 settings, 10.0 s each, 8 min 00 s left");
    assert_string_equal(P::format_line("zoomcal grid", "settings", 50, 50, 125).c_str(),
                        "zoomcal grid: 50/50 settings, 2.5 s each, 2 min 05 s");
}

// The line is drawn with '\r', messages go above it, and finish() erases it; disabled, only
// the messages are written.
void progress_draws_and_erases(void **)
{
    for (int enabled : {0, 1}) {
        std::FILE *f = std::tmpfile();
        assert_non_null(f);
        {
            cli::Progress p("zoomcal detect", "images", 3, f, enabled);
            p.step();
            p.print("zoomcal detect: a.png: 9 points identified\n");
            p.step(2);
            assert_int_equal(p.done(), 3);
            p.finish();
        }
        std::rewind(f);
        char buf[1024] = {0};
        size_t n = std::fread(buf, 1, sizeof buf - 1, f);
        std::fclose(f);
        std::string text(buf, n);
        assert_true(text.find("a.png: 9 points identified\n") != std::string::npos);
        if (enabled) {
            assert_true(text.find("\rzoomcal detect: 0/3 images") != std::string::npos);
            assert_true(text.find("\rzoomcal detect: 3/3 images") != std::string::npos);
            assert_true(text.back() == '\r'); // erased: the cursor back at the start of a blank line
        } else {
            assert_string_equal(text.c_str(), "zoomcal detect: a.png: 9 points identified\n");
        }
    }
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_index_once_for_any_jobs),
        cmocka_unit_test(the_first_failure_in_order_is_reported),
        cmocka_unit_test(loops_in_a_row_nested_and_concurrent),
        cmocka_unit_test(a_forked_child_runs_loops_of_its_own),
        cmocka_unit_test(batch_heap_reserves_and_advises),
        cmocka_unit_test(thread_heap_advised_after_batch_heap),
        cmocka_unit_test(jobs_option_forms_and_bounds),
        cmocka_unit_test(progress_line_text),
        cmocka_unit_test(progress_draws_and_erases),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
