// Target models (target/target.h): geometry of every kind, appearance, TARGET.yaml round trip
// and every parse error.
#include <cmath>
#include <string>

#include "cli/command.h"
#include "target/target.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

static void acircles_follow_opencv_numbering(void **)
{
    TargetParams p;
    p.rows = 11;
    p.cols = 4;
    p.spacing = 20;
    Target t = make_target(TargetKind::acircles, p);
    assert_int_equal(t.points.size(), 44);
    for (int i = 0; i < 11; i++)
        for (int j = 0; j < 4; j++) {
            const ControlPoint &c = t.points[i * 4 + j];
            assert_string_equal(c.id.c_str(), (std::to_string(i) + "_" + std::to_string(j)).c_str());
            assert_true(c.X[0] == (2 * j + i % 2) * 20.0 && c.X[1] == i * 20.0 && c.X[2] == 0.0);
            // the circle's centre is black, a point half a spacing to the side of it white
            assert_true(t.reflectance(0, c.X[0], c.X[1]) == 0.0);
            assert_true(t.reflectance(0, c.X[0] + 10, c.X[1]) == 1.0);
        }
}

static void chessboard_corners_and_squares(void **)
{
    Target t = make_target(TargetKind::chessboard, TargetParams{});
    assert_int_equal(t.points.size(), 54); // 6 x 9 inner corners by default
    assert_true(t.points[9 * 2 + 3].X[0] == 60 && t.points[9 * 2 + 3].X[1] == 40);
    // square between corners (0,0) and (1,1) black, its neighbours white, margin white
    assert_true(t.reflectance(0, 10, 10) == 0.0);
    assert_true(t.reflectance(0, 30, 10) == 1.0);
    assert_true(t.reflectance(0, 10, 30) == 1.0);
    assert_true(t.reflectance(0, -10, -10) == 0.0); // square (-1,-1) is on the board, black
    assert_true(t.reflectance(0, -30, 50) == 1.0);  // white margin
}

static void grid_has_lines_cells_and_centre_dot(void **)
{
    Target t = make_target(TargetKind::grid, TargetParams{});
    assert_int_equal(t.points.size(), 99);
    assert_int_equal(t.find("4_5"), 4 * 11 + 5);
    assert_true(t.points[t.find("4_5")].X[0] == 100 && t.points[t.find("4_5")].X[1] == 80);
    assert_true(t.reflectance(0, 100, 85) == 1.0);  // on a vertical line
    assert_true(t.reflectance(0, 105, 85) == 0.0);  // inside a cell
    assert_true(t.reflectance(0, 90, 70) == 1.0);   // the dot: cell (3, 4), centre (90, 70)
    assert_true(t.reflectance(0, 110, 90) == 0.0);  // the symmetric cell has none
    assert_true(t.reflectance(0, -15, 40) == 1.0);  // lines run a spacing past the outer crossings
    assert_true(t.reflectance(0, -25, 40) == 0.0);
}

static void cube_faces_are_orthogonal_and_points_on_them(void **)
{
    Target t = make_target(TargetKind::cube, TargetParams{});
    assert_int_equal(t.faces.size(), 3);
    assert_int_equal(t.points.size(), 3 * 7 * 7); // 400 mm, lines every 50 mm, interior crossings
    for (const Face &f : t.faces) {
        Vec3 n = {f.U[1] * f.V[2] - f.U[2] * f.V[1], f.U[2] * f.V[0] - f.U[0] * f.V[2],
                  f.U[0] * f.V[1] - f.U[1] * f.V[0]};
        // right-handed: U x V is the third axis, pointing into the positive octant
        assert_true(n[0] + n[1] + n[2] == 1.0 && n[0] * n[1] + n[1] * n[2] + n[0] * n[2] == 0.0);
    }
    int k = t.find("YZ_3_2");
    assert_true(k >= 0);
    assert_true(t.points[k].X[0] == 0 && t.points[k].X[1] == 150 && t.points[k].X[2] == 100);
    for (const ControlPoint &c : t.points) {
        int zeros = (c.X[0] == 0) + (c.X[1] == 0) + (c.X[2] == 0);
        assert_int_equal(zeros, 1); // on exactly one face plane, never on an edge
    }
    assert_true(t.reflectance(0, 0.5, 200) == 1.0); // the edge line
    assert_true(t.reflectance(0, 25, 25) == 0.0);
}

static void bad_sizes_are_usage_errors(void **)
{
    TargetParams p;
    p.rows = 1;
    p.cols = 5;
    bool thrown = false;
    try {
        make_target(TargetKind::circles, p);
    } catch (const UsageError &) {
        thrown = true;
    }
    assert_true(thrown);
    TargetParams q;
    q.spacing = 10;
    q.feature = 6; // radius > spacing/2: circles would overlap
    thrown = false;
    try {
        make_target(TargetKind::circles, q);
    } catch (const UsageError &) {
        thrown = true;
    }
    assert_true(thrown);
}

static void yaml_round_trip_keeps_every_point(void **)
{
    for (TargetKind k : {TargetKind::cube, TargetKind::grid, TargetKind::chessboard, TargetKind::circles,
                         TargetKind::acircles}) {
        Target t = make_target(k, TargetParams{});
        Target u = parse_target(format_target(t), "mem.yaml");
        assert_int_equal(static_cast<int>(u.kind), static_cast<int>(k));
        assert_int_equal(u.points.size(), t.points.size());
        for (size_t i = 0; i < t.points.size(); i++) {
            assert_string_equal(u.points[i].id.c_str(), t.points[i].id.c_str());
            for (int a = 0; a < 3; a++)
                assert_true(u.points[i].X[a] == t.points[i].X[a]);
        }
        assert_true(u.params.spacing == t.params.spacing && u.params.feature == t.params.feature);
    }
}

static void yaml_point_coordinates_override_nominal(void **)
{
    std::string text = "%YAML:1.0\n---\nkind: grid\nrows: 3\ncols: 4\nspacing_mm: 10\n"
                       "points:\n  - { id: \"1_2\", X: 20.05, Y: 9.98, Z: -0.01 }\n";
    Target t = parse_target(text, "measured.yaml");
    const ControlPoint &c = t.points[t.find("1_2")];
    assert_true(c.X[0] == 20.05 && c.X[1] == 9.98 && c.X[2] == -0.01);
    assert_true(t.points[t.find("0_0")].X[0] == 0);
}

// Parsing `text` throws an InputError whose message contains `needle` and the file name.
static void expect_error(const std::string &text, const char *needle)
{
    try {
        parse_target(text, "bad.yaml");
    } catch (const InputError &e) {
        std::string msg = e.what();
        if (msg.find(needle) == std::string::npos || msg.find("bad.yaml") == std::string::npos)
            fail_msg("message '%s' lacks '%s'", msg.c_str(), needle);
        return;
    }
    fail_msg("no error for: %s", text.c_str());
}

static void yaml_errors_name_file_and_field(void **)
{
    const std::string h = "%YAML:1.0\n---\n";
    expect_error(h + "rows: 3\n", "'kind'");
    expect_error(h + "kind: hexagon\nrows: 3\ncols: 3\nspacing_mm: 10\n", "hexagon");
    expect_error(h + "kind: grid\ncols: 3\nspacing_mm: 10\n", "'rows'");
    expect_error(h + "kind: grid\nrows: three\ncols: 3\nspacing_mm: 10\n", "'rows'");
    expect_error(h + "kind: grid\nrows: 1\ncols: 3\nspacing_mm: 10\n", "rows");
    expect_error(h + "kind: grid\nrows: 3\ncols: 3\n", "'spacing_mm'");
    expect_error(h + "kind: grid\nrows: 3\ncols: 3\nspacing_mm: -2\n", "'spacing_mm'");
    expect_error(h + "kind: grid\nrows: 3\ncols: 3\nspacing_mm: 10\npoints:\n  - { id: \"7_7\", X: 0, Y: 0, Z: 0 }\n",
                 "'7_7'");
    expect_error(h + "kind: grid\nrows: 3\ncols: 3\nspacing_mm: 10\npoints:\n  - { id: \"0_0\", X: 0, Y: 0, Z: 0 }\n"
                     "  - { id: \"0_0\", X: 0, Y: 0, Z: 0 }\n",
                 "twice");
    expect_error(h + "kind: grid\nrows: 3\ncols: 3\nspacing_mm: 10\npoints:\n  - { id: \"0_0\", X: a, Y: 0, Z: 0 }\n",
                 "'X'");
    expect_error(h + "kind: grid\nrows: 3\ncols: 3\nspacing_mm: 10\npoints:\n  - { id: \"0_0\", Y: 0, Z: 0 }\n",
                 "'X'");
    expect_error("{{{{ not yaml", "bad.yaml");
    expect_error(std::string("kind\0grid", 9), "NUL");
    expect_error("", "empty file");
    expect_error("kind: [1, 2\n", "bad.yaml");
    // hostile but well-formed sizes are refused before millions of points are made (the fuzz
    // harness found a cube of size 9403 / spacing 12 taking seconds)
    expect_error(h + "kind: cube\nspacing_mm: 12.\nline_width_mm: 2.\nsize_mm: 9403.\n", "too many lines");
    expect_error(h + "kind: chessboard\nrows: 301\ncols: 9\nspacing_mm: 10\n", "<= 300");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(acircles_follow_opencv_numbering),
        cmocka_unit_test(chessboard_corners_and_squares),
        cmocka_unit_test(grid_has_lines_cells_and_centre_dot),
        cmocka_unit_test(cube_faces_are_orthogonal_and_points_on_them),
        cmocka_unit_test(bad_sizes_are_usage_errors),
        cmocka_unit_test(yaml_round_trip_keeps_every_point),
        cmocka_unit_test(yaml_point_coordinates_override_nominal),
        cmocka_unit_test(yaml_errors_name_file_and_field),
    };
    return cmocka_run_group_tests_name("calibrate/target", tests, NULL, NULL);
}
