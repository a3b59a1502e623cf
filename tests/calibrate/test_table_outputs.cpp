// `zoomcal table build|lookup|check` at the boundary (issue 17): outputs written only after
// every option was validated and all together (a bad --symbol or an --emit-c folder that does
// not exist leaves an existing .zct byte-identical), fx and fy > 0 in the builder and in lib's
// lookups, and `table check` printing relative errors only where they are defined.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "cli/command.h"
#include "io/observations.h"
#include "table/builder.h"
#include "table/grid.h"
#include "table/table_cmd.h"
#include "zoomcal/zoomcal.h"

// cmocka last: its fail() macro would clash with the iostreams of the headers above.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace zc::table;

struct Result {
    int status;      // the command's status, or 11 / 12 for InputError / UsageError
    std::string out; // what it printed on stdout
    std::string error;
};

// Runs `zoomcal table ARGS...` in process with stdout captured.
static Result run(std::vector<std::string> args)
{
    args.insert(args.begin(), "table");
    std::vector<char *> argv;
    for (std::string &a : args)
        argv.push_back(&a[0]);
    char path[] = "/tmp/zc_table_out_XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    std::fflush(stdout);
    const int saved = dup(1);
    dup2(fd, 1);
    Result r{0, "", ""};
    try {
        r.status = run_table_command(int(argv.size()), argv.data());
    } catch (const zc::InputError &e) {
        r.status = 11;
        r.error = e.what();
    } catch (const zc::UsageError &e) {
        r.status = 12;
        r.error = e.what();
    }
    std::fflush(stdout);
    dup2(saved, 1);
    close(saved);
    close(fd);
    r.out = zc::read_text_file(path);
    std::remove(path);
    return r;
}

struct TempDir {
    std::string d;
    TempDir()
    {
        char t[] = "/tmp/zc_table_test_XXXXXX";
        assert_non_null(mkdtemp(t));
        d = t;
    }
    ~TempDir() { (void)std::system(("rm -rf '" + d + "'").c_str()); }
    std::string operator/(const std::string &f) const { return d + "/" + f; }
};

static const char *const kGrid = "zoom,focus,fx\n1,1,100\n2,1,200\n3,1,310\n";

static void a_refused_option_leaves_previous_outputs_byte_identical(void **state)
{
    (void)state;
    TempDir d;
    std::ofstream(d / "g.csv") << kGrid;
    assert_int_equal(run({"build", "--quiet", "--grid", d / "g.csv", "-o", d / "keep.zct",
                          "--emit-c", d / "keep.c"}).status,
                     0);
    const std::string zct = zc::read_text_file(d / "keep.zct"), c = zc::read_text_file(d / "keep.c"),
                      h = zc::read_text_file(d / "keep.h");
    // A different grid, so that a table written in spite of the error would differ.
    std::ofstream(d / "g.csv") << "zoom,focus,fx\n1,1,100\n2,1,250\n3,1,310\n";
    Result r = run({"build", "--quiet", "--grid", d / "g.csv", "-o", d / "keep.zct", "--emit-c",
                    d / "keep.c", "--symbol", "9bad"});
    assert_int_equal(r.status, 12);
    assert_true(r.error.find("--symbol") != std::string::npos &&
                r.error.find("9bad") != std::string::npos);
    r = run({"build", "--quiet", "--grid", d / "g.csv", "-o", d / "keep.zct", "--emit-c",
             "/nonexistent/x.c"});
    assert_int_equal(r.status, 11);
    assert_true(r.error.find("/nonexistent/x.c") != std::string::npos);
    r = run({"build", "--quiet", "--grid", d / "g.csv", "-o", d / "keep.zct", "--symbol", "zc_t"});
    assert_int_equal(r.status, 12); // --symbol without --emit-c
    // A grid the builder refuses: nothing written either.
    std::ofstream(d / "bad.csv") << "zoom,focus,fx\n1,1,100\n2,1,-5\n3,1,310\n";
    r = run({"build", "--quiet", "--grid", d / "bad.csv", "-o", d / "keep.zct", "--emit-c",
             d / "keep.c"});
    assert_int_equal(r.status, 11);
    assert_true(zc::read_text_file(d / "keep.zct") == zct);
    assert_true(zc::read_text_file(d / "keep.c") == c);
    assert_true(zc::read_text_file(d / "keep.h") == h);
    // No temporaries left behind in the folder: only g.csv, bad.csv and the three outputs.
    FILE *ls = popen(("ls -A '" + d.d + "' | wc -l").c_str(), "r");
    int n = 0;
    assert_int_equal(std::fscanf(ls, "%d", &n), 1);
    pclose(ls);
    assert_int_equal(n, 5);
}

static void non_positive_focal_lengths_are_refused_naming_the_line(void **state)
{
    (void)state;
    const std::string text = "zoom,focus,fy,fx\n1,1,100,100\n2,1,200,-5\n3,1,310,300\n";
    try {
        build_table(to_grid(parse_grid_csv(text, "G.csv")), BuildOptions{});
        fail_msg("fx = -5 accepted");
    } catch (const zc::InputError &e) {
        const std::string m = e.what();
        assert_true(m.find("G.csv:3: column 4 (fx): value -5 is not > 0") != std::string::npos);
    }
    // Positive nodes whose value-space interpolant dips below 0 between them: refused too.
    std::ostringstream o;
    o << "zoom,focus,fx\n";
    const double v[] = {1000, 1e-3, 1000, 1e-3, 1000};
    for (int i = 0; i < 5; i++)
        o << i << ",0," << v[i] << "\n";
    BuildOptions opt;
    opt.space = Space::value;
    opt.scheme = Scheme::natural;
    try {
        build_table(to_grid(parse_grid_csv(o.str(), "dip.csv")), opt);
        fail_msg("an fx dipping below 0 between nodes accepted");
    } catch (const zc::InputError &e) {
        assert_true(std::string(e.what()).find("dip.csv: channel fx interpolates to a value <= 0") !=
                    std::string::npos);
    }
}

// A table encoded directly (as a foreign builder might) with fx = -5 at a node: lib's lookups
// refuse it, a free channel of the same values is returned as it is.
static void lib_lookups_refuse_non_positive_focal_lengths(void **state)
{
    (void)state;
    const double zoom[] = {0, 1}, focus[] = {0};
    const double nodes[] = {100, -105, 0, 0, -5, -105, 0, 0};
    const zc_table_channel_spec ch[] = {{"fx", ZC_TABLE_SPACE_VALUE, nodes, nullptr},
                                        {"free", ZC_TABLE_SPACE_VALUE, nodes, nullptr}};
    zc_table_spec spec{};
    spec.n_zoom = 2;
    spec.n_focus = 1;
    spec.zoom = zoom;
    spec.focus = focus;
    spec.n_channels = 2;
    spec.channels = ch;
    spec.image_width = 640;
    spec.image_height = 480;
    spec.r0 = 200;
    static double buf[256];
    size_t size;
    assert_int_equal(zc_table_encode(&spec, buf, sizeof buf, &size), ZC_OK);
    zc_table t;
    assert_int_equal(zc_table_open(&t, buf, size), ZC_OK);
    zc_real v = 7;
    assert_int_equal(zc_table_eval(&t, 0, 0, 0, &v), ZC_OK);
    assert_true(std::fabs(double(v) - 100) < 1e-9);
    assert_int_equal(zc_table_eval(&t, 0, 1, 0, &v), ZC_ERR_VALUE);
    assert_int_equal(zc_table_eval(&t, 1, 1, 0, &v), ZC_OK); // not a focal length
    assert_true(std::fabs(double(v) + 5) < 1e-9);
    zc_real all[2];
    assert_int_equal(zc_table_eval_all(&t, 1, 0, all, 2), ZC_ERR_VALUE);
    zc_intrinsics in;
    assert_int_equal(zc_table_lookup(&t, 1, 0, &in), ZC_ERR_VALUE);
    assert_int_equal(zc_table_lookup(&t, 0.5, 0, &in), ZC_OK);
}

static void check_prints_relative_errors_only_where_defined(void **state)
{
    (void)state;
    TempDir d;
    std::ofstream(d / "g.csv") << "zoom,focus,a1,fx\n1,1,0,100\n3,1,0,300\n";
    assert_int_equal(run({"build", "--quiet", "--grid", d / "g.csv", "-o", d / "t.zct"}).status, 0);
    // Held out: a1 is 0 at one setting and 2 at the other (table: 0); fx is 200 + 1283.
    std::ofstream(d / "h.csv") << "zoom,focus,a1,fx\n2,1,0,1483\n2.5,1,2,250\n";
    Result r = run({"check", d / "t.zct", "--grid", d / "h.csv"});
    assert_int_equal(r.status, 0);
    std::istringstream lines(r.out);
    std::string line, a1, fx;
    while (std::getline(lines, line)) {
        if (line.rfind("a1 ", 0) == 0)
            a1 = line;
        if (line.rfind("fx ", 0) == 0)
            fx = line;
    }
    // a1: relative error only at the setting where the value is 2 (100 %), and it says so.
    assert_true(a1.find("100.000%") != std::string::npos);
    assert_true(a1.find("relative: 1 of 2 settings") != std::string::npos);
    assert_true(fx.find("relative") == std::string::npos); // defined everywhere
    assert_true(fx.find("1283") != std::string::npos);
    // All held-out values 0: "n/a", never "0.000 %".
    std::ofstream(d / "z.csv") << "zoom,focus,a1\n2,1,0\n";
    std::ofstream(d / "g2.csv") << "zoom,focus,a1\n1,1,0\n3,1,2566\n";
    assert_int_equal(run({"build", "--quiet", "--grid", d / "g2.csv", "-o", d / "t2.zct"}).status, 0);
    r = run({"check", d / "t2.zct", "--grid", d / "z.csv"});
    assert_int_equal(r.status, 0);
    assert_true(r.out.find("1283") != std::string::npos);
    assert_true(r.out.find("n/a") != std::string::npos);
    assert_true(r.out.find("0.000%") == std::string::npos);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_refused_option_leaves_previous_outputs_byte_identical),
        cmocka_unit_test(non_positive_focal_lengths_are_refused_naming_the_line),
        cmocka_unit_test(lib_lookups_refuse_non_positive_focal_lengths),
        cmocka_unit_test(check_prints_relative_errors_only_where_defined),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
