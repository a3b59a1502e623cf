// Renderer (render/render.h): its images agree with lib's projection, and every degradation
// has the statistics it claims.
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "render/render.h"
#include "cm.h" // last: cmocka defines fail(), which clashes with <ios>

using namespace zc;

static Camera small_camera(double a1)
{
    Camera c;
    c.width = 320;
    c.height = 240;
    c.in = zc_intrinsics{160.3, 118.7, 420, 425, 200, a1, 0, 0, 0.0002, -0.0001, 0};
    return c;
}

static void look_at_centres_the_target_and_keeps_z_up(void **)
{
    Camera c = small_camera(0);
    c.pose = pose_looking_at({300, 200, 250}, {10, 20, 30}, 0);
    zc_real X[3] = {10, 20, 30}, x, y, Xu[3] = {10, 20, 80}, xu, yu;
    assert_int_equal(zc_project_ideal(&c.in, &c.pose, X, &x, &y), ZC_OK);
    // within 1e-9 px: only rounding in the angles' round trip through eq. 2
    assert_true(std::fabs(x - c.in.x0) < 1e-9 && std::fabs(y - c.in.y0) < 1e-9);
    assert_int_equal(zc_project_ideal(&c.in, &c.pose, Xu, &xu, &yu), ZC_OK);
    assert_true(yu > y + 10 && std::fabs(xu - x) < 1e-6); // world +Z is straight up in the image
}

// The dark circles' grey-level centroids in a sharp, noise-free render sit at the centroids of
// the discs' images through lib's model (zc_project of their outlines, distortion a1 = 0.05):
// the renderer and zc_project agree. Those centroids are 0.05-0.15 px away from the projected
// centres here, so the check also sees the distortion's effect on a circle's image.
static void rendered_circles_sit_at_projected_centres(void **)
{
    TargetParams p;
    p.rows = 4;
    p.cols = 5;
    p.spacing = 20;
    p.feature = 6;
    Target t = make_target(TargetKind::circles, p);
    Camera c = small_camera(0.05);
    c.pose = pose_looking_at({40, 30, 260}, {40, 30, 0}, 0.2, {0, 1, 0});
    RenderOptions o;
    o.supersample = 6;
    cv::Mat img;
    render_analog(t, c, o).convertTo(img, CV_64F);
    std::vector<Observation> truth = ground_truth(t, c, "c");
    assert_int_equal(truth.size(), 20);
    double worst = 0, shift = 0;
    for (const Observation &ob : truth) {
        // darkness-weighted centroid over a window holding exactly one circle (radius 6 mm
        // = 9.7 px, neighbours 32 px away)
        double sw = 0, sx = 0, sy = 0;
        int cc = static_cast<int>(std::lround(ob.x)), rr = static_cast<int>(std::lround((c.height - 1) - ob.y));
        for (int r = rr - 14; r <= rr + 14; r++)
            for (int col = cc - 14; col <= cc + 14; col++) {
                double w = o.white - img.at<double>(r, col);
                sw += w;
                sx += w * col;
                sy += w * ((c.height - 1) - r);
            }
        const ControlPoint &cp = t.points[t.find(ob.point)];
        std::array<double, 2> ce = disc_image_centroid(c, cp.X, {1, 0, 0}, {0, 1, 0}, p.feature);
        worst = std::max(worst, std::hypot(sx / sw - ce[0], sy / sw - ce[1]));
        shift = std::max(shift, std::hypot(ce[0] - ob.x, ce[1] - ob.y));
    }
    // anti-aliasing error at 6 x 6 samples: each of the ~60 edge pixels' coverage is off by up
    // to 1/72 and these errors only partly cancel: measured 0.011 px, bound 0.02 px, against
    // the 0.11 px distortion shift checked next; a wrong axis or sign would be pixels
    assert_true(worst < 0.02);
    assert_true(shift > 0.05);
}

static void noise_quantization_and_averaging(void **)
{
    Target t = make_target(TargetKind::chessboard, TargetParams{});
    Camera c = small_camera(0);
    c.pose = pose_looking_at({0, 0, 1000}, {0, 0, 2000}, 0, {0, 1, 0}); // target behind the camera: flat field
    RenderOptions o;
    o.supersample = 1;
    o.noise_sigma = 2;
    o.background = 100.3;
    cv::Mat one = render(t, c, o);
    assert_int_equal(one.type(), CV_8U);
    cv::Scalar m, s;
    cv::meanStdDev(one, m, s);
    // 76800 samples: the std of a std estimate is 0.3 %; rounding adds 1/12 grey^2
    double expect = std::sqrt(4 + 1.0 / 12);
    assert_true(std::fabs(s[0] - expect) < 0.05 && std::fabs(m[0] - 100.3) < 0.05);
    o.frames = 16;
    cv::Mat avg = render(t, c, o);
    assert_int_equal(avg.type(), CV_16U);
    cv::meanStdDev(avg, m, s);
    assert_true(std::fabs(s[0] / 256 - expect / 4) < 0.02 && std::fabs(m[0] / 256 - 100.3) < 0.02);
}

// Position of the dark-to-bright step in each row of a vertical edge, by linear interpolation.
static std::vector<double> edge_positions(const cv::Mat &img, double level)
{
    std::vector<double> out;
    for (int r = 10; r < img.rows - 10; r++)
        for (int col = 1; col < img.cols; col++) {
            double a = img.at<uint8_t>(r, col - 1), b = img.at<uint8_t>(r, col);
            if (a < level && b >= level) {
                out.push_back(col - 1 + (level - a) / (b - a));
                break;
            }
        }
    return out;
}

// A 2 x 2 chessboard of 400 mm squares seen so that its edge X = 0 runs vertically near the
// image centre.
static Target edge_scene(Camera &c)
{
    TargetParams p;
    p.rows = 2;
    p.cols = 2;
    p.spacing = 400;
    c = small_camera(0);
    c.pose = pose_looking_at({1, 100, -900}, {1, 100, 0}, 0, {0, 1, 0});
    return make_target(TargetKind::chessboard, p);
}

static void line_jitter_shifts_rows_by_its_sigma(void **)
{
    Camera c;
    Target t = edge_scene(c);
    RenderOptions o;
    o.supersample = 2;
    o.blur_sigma = 1.0;
    cv::Mat still = render(t, c, o);
    o.jitter_sigma = 0.3;
    cv::Mat jittered = render(t, c, o);
    std::vector<double> e0 = edge_positions(still, 120), e1 = edge_positions(jittered, 120);
    assert_int_equal(e0.size(), e1.size());
    assert_true(e0.size() > 150);
    double s2 = 0;
    for (size_t i = 0; i < e0.size(); i++)
        s2 += (e1[i] - e0[i]) * (e1[i] - e0[i]);
    double sigma = std::sqrt(s2 / e0.size());
    // ~220 rows: the sample std is within 15 % of 0.3 at > 99 %; quantization adds < 0.02 px
    assert_true(sigma > 0.25 && sigma < 0.35);
}

static void grabber_lowpass_rings_at_edges(void **)
{
    Camera c;
    Target t = edge_scene(c);
    RenderOptions o;
    o.supersample = 2;
    double lo, hi;
    cv::minMaxLoc(render_analog(t, c, o), &lo, &hi);
    assert_true(hi <= o.white + 1e-9 && lo >= o.black - 1e-9);
    o.lpf_cutoff = 0.5;
    cv::minMaxLoc(render_analog(t, c, o), &lo, &hi);
    // a sinc low-pass overshoots a step by about 9 % (Gibbs): 18 grey levels here
    assert_true(hi > o.white + 8 && lo < o.black - 8);
}

static void bad_setups_are_rejected(void **)
{
    Camera c = small_camera(0);
    RenderOptions o;
    int thrown = 0;
    auto expect = [&](const Camera &cam, const RenderOptions &opt) {
        try {
            check_render_setup(cam, opt);
        } catch (const UsageError &) {
            thrown++;
        }
    };
    Camera tiny = c;
    tiny.width = 4;
    expect(tiny, o);
    Camera badf = c;
    badf.in.fx = -1;
    expect(badf, o);
    RenderOptions o2 = o;
    o2.supersample = 0;
    expect(c, o2);
    RenderOptions o3 = o;
    o3.noise_sigma = -1;
    expect(c, o3);
    RenderOptions o4 = o;
    o4.lpf_cutoff = 1.5;
    expect(c, o4);
    assert_int_equal(thrown, 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(look_at_centres_the_target_and_keeps_z_up),
        cmocka_unit_test(rendered_circles_sit_at_projected_centres),
        cmocka_unit_test(noise_quantization_and_averaging),
        cmocka_unit_test(line_jitter_shifts_rows_by_its_sigma),
        cmocka_unit_test(grabber_lowpass_rings_at_edges),
        cmocka_unit_test(bad_setups_are_rejected),
    };
    return cmocka_run_group_tests_name("calibrate/render", tests, NULL, NULL);
}
