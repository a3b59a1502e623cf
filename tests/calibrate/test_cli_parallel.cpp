// The host tool's parallel loop (cli/parallel.h: -j N) and progress line (cli/progress.h).
#include <atomic>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/args.h"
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
// every item before it ran, and items well after it are not started.
void the_first_failure_in_order_is_reported(void **)
{
    for (int jobs : {1, 2, 4}) {
        std::vector<std::atomic<int>> ran(200);
        std::string what;
        try {
            cli::parallel_for(ran.size(), jobs, [&](std::size_t i) {
                ran[i]++;
                if (i == 37 || i == 38 || i == 120)
                    throw std::runtime_error("item " + std::to_string(i));
            });
        } catch (const std::runtime_error &e) {
            what = e.what();
        }
        assert_string_equal(what.c_str(), "item 37");
        for (std::size_t i = 0; i <= 37; i++)
            assert_int_equal(ran[i].load(), 1);
        int late = 0; // at most one item per other worker can be in flight past the failure
        for (std::size_t i = 38; i < ran.size(); i++)
            late += ran[i].load();
        assert_true(late <= jobs - 1);
    }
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
        cmocka_unit_test(jobs_option_forms_and_bounds),
        cmocka_unit_test(progress_line_text),
        cmocka_unit_test(progress_draws_and_erases),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
