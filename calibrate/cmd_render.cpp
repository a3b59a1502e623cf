// zoomcal render: a synthetic capture of a target and its ground truth.
#include <cmath>
#include <cstdio>


#include "cli/args.h"
#include "cli/command.h"
#include "adjust/initial.h"
#include "io/observations.h"
#include "io/image_codec.h"
#include "io/output_file.h"
#include "render/render.h"

namespace {

const char *const kHelp =
    "usage: zoomcal render --target TARGET.yaml -o|--output IMAGE.png [--truth OBS.csv]\n"
    "         --image-size WxH --f FX[,FY] [--pp X0,Y0] [--r0 R0] [--radial A1,A2,A3]\n"
    "         [--tangential P1,P2,P3]\n"
    "         (--position TX,TY,TZ --angles-deg ALPHA,BETA,GAMMA | --eye X,Y,Z --look-at X,Y,Z\n"
    "          [--up X,Y,Z] [--roll-deg R])\n"
    "         [--supersample 4] [--blur SIGMA_PX] [--lpf CUTOFF] [--jitter SIGMA_PX]\n"
    "         [--noise SIGMA_GREY] [--frames N] [--seed S] [--black 20] [--white 220]\n"
    "         [--background 110]\n\n"
    "Renders TARGET through the camera model of docs/model.md (pixel o-xy, y up; distortion\n"
    "eq. 5-7 of the observed pixel; T in mm, angles of eq. 2 in degrees on this command line;\n"
    "principal point defaults to the image centre, r0 to 200; --up: the world direction\n"
    "shown up in the image, default 0,0,1). --lpf is the grabber's\n"
    "low-pass cutoff as a fraction of Nyquist (rings at edges); --jitter the per-row\n"
    "horizontal shift; --frames N > 1 averages N frames into a 16-bit PNG (mean * 256).\n"
    "--truth writes every visible control point's true observed pixel (zoomcal CSV, with the\n"
    "image size). --size WxH is the deprecated old name of --image-size.\n";

std::vector<double> reals_n(const zc::cli::Args &a, const char *name, size_t n_min, size_t n_max)
{
    std::vector<double> v = a.reals(name);
    if (v.size() < n_min || v.size() > n_max)
        throw zc::UsageError(std::string("option --") + name + " needs " + std::to_string(n_min) +
                             (n_min == n_max ? "" : ".." + std::to_string(n_max)) + " comma-separated numbers");
    return v;
}

zc::Vec3 vec3(const zc::cli::Args &a, const char *name)
{
    std::vector<double> v = reals_n(a, name, 3, 3);
    return {v[0], v[1], v[2]};
}

int run_render(int argc, char **argv)
{
    zc::cli::Args args(argc, argv,
                       {"target", "output", "truth", "image-size", "size", "f", "pp", "r0", "radial", "tangential", "position",
                        "angles-deg", "eye", "look-at", "roll-deg", "up", "supersample", "blur", "lpf", "jitter",
                        "noise", "frames", "seed", "black", "white", "background"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    args.no_positional();
    zc::Target target = zc::read_target(args.str("target"));
    zc::Camera cam;
    if (args.has("size") && args.has("image-size"))
        throw zc::UsageError("give --image-size only (--size is its deprecated old name)");
    if (args.has("size"))
        std::fprintf(stderr, "zoomcal render: note: --size is deprecated, use --image-size WxH\n");
    const zc::adjust::ImageSize size = zc::adjust::parse_image_size(args.has("size") ? args.str("size")
                                                                                      : args.str("image-size"));
    cam.width = size.width;
    cam.height = size.height;
    std::vector<double> f = reals_n(args, "f", 1, 2);
    cam.in.fx = f[0];
    cam.in.fy = f.size() > 1 ? f[1] : f[0];
    std::vector<double> pp = args.has("pp") ? reals_n(args, "pp", 2, 2)
                                            : std::vector<double>{(cam.width - 1) / 2.0, (cam.height - 1) / 2.0};
    cam.in.x0 = pp[0];
    cam.in.y0 = pp[1];
    cam.in.r0 = args.real("r0", 200);
    if (args.has("radial")) {
        std::vector<double> a = reals_n(args, "radial", 1, 3);
        a.resize(3, 0.0);
        cam.in.a1 = a[0];
        cam.in.a2 = a[1];
        cam.in.a3 = a[2];
    }
    if (args.has("tangential")) {
        std::vector<double> p = reals_n(args, "tangential", 1, 3);
        p.resize(3, 0.0);
        cam.in.p1 = p[0];
        cam.in.p2 = p[1];
        cam.in.p3 = p[2];
    }
    const double deg = M_PI / 180;
    if (args.has("position")) {
        if (args.has("eye") || args.has("look-at"))
            throw zc::UsageError("give either --position/--angles-deg or --eye/--look-at");
        zc::Vec3 T = vec3(args, "position"), ang = vec3(args, "angles-deg");
        cam.pose = zc_pose{T[0], T[1], T[2], ang[0] * deg, ang[1] * deg, ang[2] * deg};
    } else {
        zc::Vec3 up = args.has("up") ? vec3(args, "up") : zc::Vec3{0, 0, 1};
        cam.pose = zc::pose_looking_at(vec3(args, "eye"), vec3(args, "look-at"), args.real("roll-deg", 0) * deg, up);
    }
    zc::RenderOptions opt;
    opt.supersample = static_cast<int>(args.integer("supersample", 4));
    opt.blur_sigma = args.real("blur", 0);
    opt.lpf_cutoff = args.real("lpf", 0);
    opt.jitter_sigma = args.real("jitter", 0);
    opt.noise_sigma = args.real("noise", 0);
    opt.frames = static_cast<int>(args.integer("frames", 1));
    opt.seed = static_cast<uint64_t>(args.integer("seed", 1));
    opt.black = args.real("black", 20);
    opt.white = args.real("white", 220);
    opt.background = args.real("background", 110);
    const std::string out = args.str("output", "");
    if (out.empty())
        throw zc::UsageError("missing -o IMAGE");
    cv::Mat img = zc::render(target, cam, opt);
    // Encoded in memory (the extension picks the format: .png or .pgm), then written atomically.
    const std::string bytes = zc::io::encode_image(out, img);
    std::vector<zc::Observation> truth = zc::ground_truth(target, cam, out);
    // Both outputs staged, then committed together: a failure leaves both previous files alone.
    zc::io::StagedOutput image_out(out);
    image_out.write(bytes);
    if (args.has("truth")) {
        zc::io::StagedOutput truth_out(args.str("truth"));
        truth_out.write(zc::format_observations(truth, cam.width, cam.height));
        image_out.commit();
        truth_out.commit();
    } else {
        image_out.commit();
    }
    std::fprintf(stderr, "zoomcal render: wrote %s (%dx%d, %s), %zu of %zu control points in view\n", out.c_str(),
                 cam.width, cam.height, opt.frames > 1 ? "16-bit" : "8-bit", truth.size(), target.points.size());
    return 0;
}

} // namespace

ZC_REGISTER_COMMAND(render, "render", "render a synthetic capture of a target with its ground truth", run_render);
