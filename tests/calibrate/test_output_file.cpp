// Atomic outputs (io/output_file.h): a complete write replaces the target; a failed one (disk
// full, file-size limit, missing folder, abandoned stage) leaves the previous bytes untouched
// and no temporary behind, and the error names the file.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include "cli/command.h"
#include "io/output_file.h"

#include "cm.h"

static std::string slurp(const std::string &path)
{
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

static std::string scratch_dir()
{
    char templ[] = "/tmp/zc_output_file_XXXXXX";
    char *d = mkdtemp(templ);
    assert_non_null(d);
    return d;
}

static int entries(const std::string &dir)
{
    int n = 0;
    DIR *d = opendir(dir.c_str());
    assert_non_null(d);
    while (dirent *e = readdir(d))
        if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
            ++n;
    closedir(d);
    return n;
}

static void complete_write_replaces_the_target(void **)
{
    const std::string dir = scratch_dir(), path = dir + "/out.txt";
    zc::io::write_file_atomic(path, "old content\n");
    zc::io::write_file_atomic(path, "new\n", true);
    assert_string_equal(slurp(path).c_str(), "new\n");
    assert_int_equal(entries(dir), 1);
    std::remove(path.c_str());
    rmdir(dir.c_str());
}

static void abandoned_stage_leaves_the_target_and_no_temporary(void **)
{
    const std::string dir = scratch_dir(), path = dir + "/keep.zct";
    zc::io::write_file_atomic(path, "previous");
    {
        zc::io::StagedOutput out(path);
        out.write("half of a new");
        assert_int_equal(entries(dir), 2);
    } // e.g. an option found invalid before commit
    assert_string_equal(slurp(path).c_str(), "previous");
    assert_int_equal(entries(dir), 1);
    std::remove(path.c_str());
    rmdir(dir.c_str());
}

// A durable output written in parts (calibrate: RESULT.yaml's head and residuals synced while
// OpenCV's model is re-adjusted, the tail after): the target keeps its previous bytes until the
// commit, then holds every part; abandoned after a sync, nothing of it remains.
static void synced_parts_reach_the_target_only_at_commit(void **)
{
    const std::string dir = scratch_dir(), path = dir + "/RESULT.yaml";
    zc::io::write_file_atomic(path, "previous");
    {
        zc::io::StagedOutput out(path);
        assert_false(out.direct());
        out.write("head\n");
        out.sync();
        assert_string_equal(slurp(path).c_str(), "previous");
        out.write("tail\n");
        out.commit(true);
        try {
            out.sync();
            fail_msg("sync after commit accepted");
        } catch (const zc::InputError &e) {
            assert_non_null(std::strstr(e.what(), "RESULT.yaml"));
        }
    }
    assert_string_equal(slurp(path).c_str(), "head\ntail\n");
    {
        zc::io::StagedOutput out(path);
        out.write("a new head\n");
        out.sync();
    } // the re-adjustment failed: the staged file goes
    assert_string_equal(slurp(path).c_str(), "head\ntail\n");
    assert_int_equal(entries(dir), 1);
    zc::io::StagedOutput dev("/dev/null");
    assert_true(dev.direct());
    dev.write("x");
    dev.sync(); // nothing to flush on a device
    dev.commit(true);
    std::remove(path.c_str());
    rmdir(dir.c_str());
}

static void disk_full_is_an_error_naming_the_file(void **)
{
    bool threw = false;
    try {
        zc::io::write_file_atomic("/dev/full", std::string(100000, 'x'));
    } catch (const zc::InputError &e) {
        threw = std::string(e.what()).find("/dev/full") != std::string::npos;
    }
    assert_true(threw);
}

static void file_size_limit_keeps_the_previous_bytes(void **)
{
    const std::string dir = scratch_dir(), path = dir + "/result.yaml";
    const std::string previous(1000, 'p');
    zc::io::write_file_atomic(path, previous);
    struct rlimit old;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    struct rlimit lim = old;
    lim.rlim_cur = 40 * 1024;
    std::signal(SIGXFSZ, SIG_IGN); // the write then fails with EFBIG instead of killing us
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    bool threw = false;
    try {
        zc::io::write_file_atomic(path, std::string(100 * 1024, 'n'));
    } catch (const zc::InputError &e) {
        threw = std::string(e.what()).find(path) != std::string::npos;
    }
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    std::signal(SIGXFSZ, SIG_DFL);
    assert_true(threw);
    assert_true(slurp(path) == previous);
    assert_int_equal(entries(dir), 1);
    std::remove(path.c_str());
    rmdir(dir.c_str());
}

static void missing_folder_and_folder_targets_are_refused(void **)
{
    bool threw = false;
    try {
        zc::io::write_file_atomic("/nonexistent/x.c", "int x;\n");
    } catch (const zc::InputError &e) {
        threw = std::string(e.what()).find("/nonexistent/x.c") != std::string::npos;
    }
    assert_true(threw);
    threw = false;
    try {
        zc::io::write_file_atomic("/tmp", "x");
    } catch (const zc::InputError &) {
        threw = true;
    }
    assert_true(threw);
}

static void symbolic_link_target_is_followed(void **)
{
    const std::string dir = scratch_dir(), real = dir + "/real.csv", link = dir + "/link.csv";
    zc::io::write_file_atomic(real, "a\n");
    assert_int_equal(symlink(real.c_str(), link.c_str()), 0);
    zc::io::write_file_atomic(link, "b\n");
    char buf[4096];
    assert_true(readlink(link.c_str(), buf, sizeof buf) > 0); // still a link
    assert_string_equal(slurp(real).c_str(), "b\n");
    std::remove(link.c_str());
    std::remove(real.c_str());
    rmdir(dir.c_str());
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(complete_write_replaces_the_target),
        cmocka_unit_test(abandoned_stage_leaves_the_target_and_no_temporary),
        cmocka_unit_test(synced_parts_reach_the_target_only_at_commit),
        cmocka_unit_test(disk_full_is_an_error_naming_the_file),
        cmocka_unit_test(file_size_limit_keeps_the_previous_bytes),
        cmocka_unit_test(missing_folder_and_folder_targets_are_refused),
        cmocka_unit_test(symbolic_link_target_is_followed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
