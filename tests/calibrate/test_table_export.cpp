// `zoomcal table export --format lensfun` read back by liblensfun itself (lfDatabase::Load of
// the XML text, lfModifier's ideal -> observed map), compared with zoomcal's model (lib's
// zc_undistort_point) at the table's nodes on a finer grid than the exporter's own, and the
// refusals (a lens lensfun's radial models cannot follow, no sensor size, no image size).
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <lensfun/lensfun.h>

#include "cli/command.h"
#include "linalg/dense.h"
#include "table/builder.h"
#include "table/export_table.h"
#include "table/grid.h"
#include "table/table_image.h"
#include "zoomcal/zoomcal.h"

#include "cm.h"

using namespace zc::table;

namespace {

const int W = 640, H = 480;

// A simulated zoom lens (the demo's: 640 x 480, fx 1280 .. 11100 px, barrel distortion fading
// towards tele), the principal point 2.5 px off the image centre and moving by 1 px, no
// decentring: what lensfun can hold (its distortion centre, <center>, is one per lens).
const char *const kGrid =
    "zoom,focus,fx,fy,x0,y0,a1,a2\n"
    "0,0,1280,1280,322.4,236.8,-2.0e-3,1e-5\n"
    "0,1000,1320,1320,322.6,236.6,-1.9e-3,1e-5\n"
    "500,0,3500,3500,322.0,237.0,-1.2e-3,5e-6\n"
    "500,1000,3600,3600,322.1,237.1,-1.1e-3,5e-6\n"
    "1000,0,10800,10800,321.5,237.5,-4e-4,0\n"
    "1000,1000,11100,11100,321.6,237.6,-4e-4,0\n";

std::vector<uint8_t> table_of(const std::string &csv, double width = W, double height = H)
{
    BuildOptions opt;
    opt.image_width = width;
    opt.image_height = height;
    opt.date = "2026-01-01T00:00:00Z";
    return build_table(to_grid(parse_grid_csv(csv, "grid.csv")), opt).image;
}

LensfunOptions options()
{
    LensfunOptions o;
    o.sensor = sensor_size(false, 0, true, 10, W, H); // 10 um pixels: 6.4 x 4.8 mm
    return o;
}

// lensfun's correction against zoomcal's model: q = m p + t fitted (p zoomcal's ideal point of
// lensfun's observed one), the largest distance on a 41 x 31 grid (corners included).
double worst_distance(const lfLens *lens, double crop, double focal, const zc_intrinsics &in, double sign)
{
    lfLens flipped(*lens);
    if (sign < 0)
        for (int k = 0; flipped.CalibDistortion && flipped.CalibDistortion[k]; k++)
            for (float &term : flipped.CalibDistortion[k]->Terms)
                term = -term;
    lfModifier mod(&flipped, float(crop), W, H);
    const int done = mod.Initialize(&flipped, LF_PF_F32, float(focal), 8, 1000, 1, LF_RECTILINEAR,
                                    LF_MODIFY_DISTORTION, false);
    assert_true(done & LF_MODIFY_DISTORTION);
    std::vector<Eigen::Vector2d> q, p;
    for (int j = 0; j <= 30; j++)
        for (int i = 0; i <= 40; i++) {
            const Eigen::Vector2d a((W - 1) * i / 40.0, (H - 1) * j / 30.0);
            alignas(16) float res[2];
            assert_true(mod.ApplyGeometryDistortion(float(a.x()), float(a.y()), 1, 1, res));
            zc_real xu, yu; // zoomcal's frame: y up
            assert_int_equal(zc_undistort_point(&in, res[0], (H - 1) - res[1], &xu, &yu), ZC_OK);
            q.push_back(a);
            p.emplace_back(double(xu), (H - 1) - double(yu));
        }
    Eigen::MatrixXd A(2 * q.size(), 3);
    Eigen::VectorXd b(2 * q.size());
    for (size_t k = 0; k < q.size(); k++) {
        A.row(long(2 * k)) << p[k].x(), 1, 0;
        A.row(long(2 * k + 1)) << p[k].y(), 0, 1;
        b(long(2 * k)) = q[k].x();
        b(long(2 * k + 1)) = q[k].y();
    }
    const Eigen::VectorXd r = A * zc::linalg::least_squares(A, b) - b;
    double worst = 0;
    for (size_t k = 0; k < q.size(); k++)
        worst = std::max(worst, std::hypot(r(long(2 * k)), r(long(2 * k + 1))));
    return worst;
}

void lensfun_reads_the_export_and_follows_zoomcal(void **)
{
    const std::vector<uint8_t> bytes = table_of(kGrid);
    const TableImage image(bytes);
    const LensfunOptions o = options();
    const LensfunExport ex = export_lensfun(image.table(), o);
    lfDatabase db;
    assert_int_equal(db.Load("test", ex.xml.data(), ex.xml.size()), LF_NO_ERROR);
    const lfLens *const *lenses = db.GetLenses();
    assert_non_null(lenses);
    assert_non_null(lenses[0]);
    assert_null(lenses[1]);
    const lfLens *lens = lenses[0];
    assert_string_equal(lf_mlstr_get(lens->Maker), "zoomcal");
    // Crop factor of a 6.4 x 4.8 mm sensor.
    assert_true(std::fabs(lens->CropFactor - 43.2666 / 8.0) < 1e-3);
    // The lens centre shift is written (the principal point is off the centre).
    assert_true(lens->CenterX != 0 && lens->CenterY != 0);
    size_t n = 0;
    for (; lens->CalibDistortion && lens->CalibDistortion[n]; n++) {
    }
    assert_int_equal(n, ex.nodes.size());
    assert_true(n >= 3);
    double worst = 0;
    for (size_t k = 0; k < n; k++) {
        const lfLensCalibDistortion *dc = lens->CalibDistortion[k];
        const LensfunNode &nd = ex.nodes[k];
        zc_intrinsics in;
        assert_true(zc_table_lookup(&image.table(), nd.zoom, 500, &in) >= 0); // the middle focus node
        // focal length in mm from 10 um pixels
        assert_true(std::fabs(dc->Focal - double(in.fx) * 0.01) < 1e-4 * dc->Focal);
        const double d = worst_distance(lens, ex.crop_factor, dc->Focal, in, 1);
        print_message("  %.4g mm (%s): lensfun within %.4f px of zoomcal over the image\n", dc->Focal,
                      nd.model.c_str(), d);
        // 0.05 px: the bound; the exporter measured the same within float rounding.
        assert_true(d < 0.05);
        assert_true(std::fabs(d - nd.max_px) < 0.01);
        worst = std::max(worst, d);
        // The opposite direction (terms negated) is far off where the lens distorts: the check
        // sees the direction (at the wide end barrel distortion is ~10 px in the corners).
        if (k == 0)
            assert_true(worst_distance(lens, ex.crop_factor, dc->Focal, in, -1) > 1.0);
    }
    print_message("  worst over %zu focal lengths: %.4f px\n", n, worst);
}

void expect_input_error(const std::function<void()> &fn, const std::string &part)
{
    try {
        fn();
    } catch (const zc::InputError &e) {
        if (std::string(e.what()).find(part) == std::string::npos)
            fail_msg("message '%s' lacks '%s'", e.what(), part.c_str());
        return;
    }
    fail_msg("no InputError (expected '%s')", part.c_str());
}

void refusals(void **)
{
    // Decentring (p1 2e-7 /px, about 0.1 px at the corners): lensfun's radial models cannot
    // follow to 0.05 px: refused naming the node and the figure.
    const std::string off =
        "zoom,focus,fx,fy,x0,y0,a1,p1,p2\n"
        "0,0,1280,1280,322.4,236.8,-2.0e-3,2e-7,-1e-7\n"
        "1000,0,10800,10800,321.5,237.5,-4e-4,0,0\n";
    const std::vector<uint8_t> b1 = table_of(off);
    const TableImage t1(b1);
    expect_input_error([&] { export_lensfun(t1.table(), options()); }, "lensfun's correction is");
    // Without an image size neither format can be written.
    const std::vector<uint8_t> b2 = table_of(kGrid, 0, 0);
    const TableImage t2(b2);
    expect_input_error([&] { export_lensfun(t2.table(), options()); }, "no image size");
    UlensOptions u;
    u.sensor = options().sensor;
    expect_input_error([&] { export_ulens(t2.table(), u); }, "no image size");
    // The sensor size is required, once.
    bool thrown = false;
    try {
        sensor_size(false, 0, false, 0, W, H);
    } catch (const zc::UsageError &e) {
        thrown = std::string(e.what()).find("--sensor-width") != std::string::npos;
    }
    assert_true(thrown);
}

void opencv_fit_of_zoomcal(void **)
{
    // zoomcal's model -> OpenCV's: at pixels of the image the OpenCV projection of zoomcal's ray
    // lands on the observed pixel (the fit's residual), and without distortion it is exact.
    zc_intrinsics in{};
    in.x0 = 322.4;
    in.y0 = 236.8;
    in.fx = in.fy = 1280;
    in.r0 = 200;
    const OpencvModel m0 = opencv_from_zoomcal(in, W, H);
    assert_true(m0.max_px < 1e-9 && std::fabs(m0.fx - 1280) < 1e-9 && std::fabs(m0.k1) < 1e-12);
    assert_true(std::fabs(m0.cy - (H - 1 - 236.8)) < 1e-12);
    in.a1 = -2e-3;
    const OpencvModel m = opencv_from_zoomcal(in, W, H);
    print_message("  a1 -2e-3 at r0 200 px: OpenCV k1 %.5g, fx %.6g, residual max %.3g px\n", m.k1, m.fx, m.max_px);
    // Barrel distortion observed -> ideal (a1 < 0 pulls the image in, d = x~ a1 (q - 1)): the
    // ideal -> observed k1 of OpenCV is negative, and the ideal image is scaled (fx' != fx).
    assert_true(m.k1 < 0);
    assert_true(m.max_px < 0.05);
    assert_true(std::fabs(m.fx / 1280 - 1) > 1e-4);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lensfun_reads_the_export_and_follows_zoomcal),
        cmocka_unit_test(refusals),
        cmocka_unit_test(opencv_fit_of_zoomcal),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
