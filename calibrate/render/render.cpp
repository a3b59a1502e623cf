#include "render/render.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "cli/parallel.h"

namespace zc {

namespace {

Vec3 sub(const Vec3 &a, const Vec3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3 &a, const Vec3 &b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3 &a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
Vec3 scale(const Vec3 &a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }

// Inverse plane homography of one face: (u, v, 1) / depth = Hinv (x_ideal, y_ideal, 1).
struct FaceMap {
    bool usable = false;
    cv::Matx33d Hinv;
};

FaceMap face_map(const Target &t, int f, const Camera &cam)
{
    const Face &face = t.faces[f];
    FaceMap m;
    // Four face points around a spot in front of the camera; a 5 x 5 search over the face
    // finds one even when part of the face lies behind the camera plane.
    for (int a = 0; a < 25 && !m.usable; a++) {
        double cu = face.umin + (0.5 + (a % 5)) / 5 * (face.umax - face.umin);
        double cv_ = face.vmin + (0.5 + (a / 5)) / 5 * (face.vmax - face.vmin);
        double hu = (face.umax - face.umin) / 20, hv = (face.vmax - face.vmin) / 20;
        const double du[4] = {-hu, hu, hu, -hu}, dv[4] = {-hv, -hv, hv, hv};
        double x[4], y[4];
        bool ok = true;
        for (int k = 0; k < 4 && ok; k++) {
            Vec3 X = t.face_point(f, cu + du[k], cv_ + dv[k]);
            zc_real xu, yu;
            ok = zc_project_ideal(&cam.in, &cam.pose, X.data(), &xu, &yu) == ZC_OK;
            x[k] = xu - cam.in.x0;
            y[k] = yu - cam.in.y0;
        }
        if (!ok)
            continue;
        // Double-precision DLT from the four correspondences (face offsets -> ideal pixel
        // relative to the principal point, for conditioning).
        cv::Mat A(8, 8, CV_64F), b(8, 1, CV_64F);
        for (int k = 0; k < 4; k++) {
            double u = du[k], v = dv[k];
            double r1[8] = {u, v, 1, 0, 0, 0, -u * x[k], -v * x[k]};
            double r2[8] = {0, 0, 0, u, v, 1, -u * y[k], -v * y[k]};
            for (int c = 0; c < 8; c++) {
                A.at<double>(2 * k, c) = r1[c];
                A.at<double>(2 * k + 1, c) = r2[c];
            }
            b.at<double>(2 * k) = x[k];
            b.at<double>(2 * k + 1) = y[k];
        }
        cv::Mat h;
        if (!cv::solve(A, b, h, cv::DECOMP_LU))
            continue;
        cv::Matx33d H(h.at<double>(0), h.at<double>(1), h.at<double>(2), h.at<double>(3), h.at<double>(4),
                      h.at<double>(5), h.at<double>(6), h.at<double>(7), 1.0);
        // Scale so that the third component is the depth -N.z at the spot's centre.
        Vec3 C = t.face_point(f, cu, cv_);
        zc_real N[3];
        zc_world_to_camera(&cam.pose, C.data(), N);
        H *= -N[2] / H(2, 2);
        // Face offsets -> pixels relative to (x0, y0): compose with the shift by (cu, cv).
        cv::Matx33d shift(1, 0, -cu, 0, 1, -cv_, 0, 0, 1);
        cv::Matx33d pp(1, 0, -cam.in.x0, 0, 1, -cam.in.y0, 0, 0, 1);
        m.Hinv = shift.inv() * H.inv() * pp;
        m.usable = true;
    }
    return m;
}

// The sampling phases belong to the (static) scene, not to a frame: every frame of a capture
// sees the same anti-aliased image; only jitter and noise (opt.seed) change.
const uint64_t kSamplingSeed = 0x2545f4914f6cdd1dull;

// A reproducible pseudo-random number in [0, 1) for pixel (a, b) (splitmix64 finalizer).
double hash_unit(int a, int b, uint64_t seed)
{
    uint64_t z = seed + 0x9e3779b97f4a7c15ull * (static_cast<uint64_t>(a) * 0x100000001b3ull + static_cast<uint64_t>(b) + 1);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) / 9007199254740992.0;
}

// Hann-windowed sinc low-pass kernel (row vector), cutoff as a fraction of Nyquist.
cv::Mat lpf_kernel(double cutoff)
{
    const int K = 8;
    cv::Mat k(1, 2 * K + 1, CV_64F);
    double sum = 0;
    for (int i = -K; i <= K; i++) {
        double x = cutoff * i;
        double sinc = i == 0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
        double w = 0.5 * (1 + std::cos(M_PI * i / (K + 1)));
        k.at<double>(0, i + K) = cutoff * sinc * w;
        sum += cutoff * sinc * w;
    }
    return k / sum;
}

} // namespace

zc_pose pose_looking_at(const Vec3 &eye, const Vec3 &at, double roll, const Vec3 &up)
{
    Vec3 back = sub(eye, at); // camera z axis: the camera looks along -z
    double d = norm(back);
    if (!(d > 0) || !std::isfinite(d))
        throw UsageError("camera position and look-at point coincide");
    Vec3 z = scale(back, 1 / d);
    Vec3 x = cross(up, z);
    double nx = norm(x);
    if (!(nx > 1e-3 * norm(up)))
        throw UsageError("camera up direction is along the viewing direction");
    x = scale(x, 1 / nx);
    Vec3 y = cross(z, x);
    double c = std::cos(roll), s = std::sin(roll);
    Vec3 xr = {c * x[0] + s * y[0], c * x[1] + s * y[1], c * x[2] + s * y[2]};
    Vec3 yr = {-s * x[0] + c * y[0], -s * x[1] + c * y[1], -s * x[2] + c * y[2]};
    zc_real R[9] = {xr[0], xr[1], xr[2], yr[0], yr[1], yr[2], z[0], z[1], z[2]};
    zc_pose p{};
    p.tx = eye[0];
    p.ty = eye[1];
    p.tz = eye[2];
    if (zc_rotation_angles(R, &p.alpha, &p.beta, &p.gamma) != ZC_OK)
        throw UsageError("camera pose: non-finite rotation");
    return p;
}

void check_render_setup(const Camera &cam, const RenderOptions &o)
{
    if (cam.width < 8 || cam.height < 8 || cam.width > 16384 || cam.height > 16384)
        throw UsageError("image size must be 8..16384 pixels each way");
    if (zc_intrinsics_check(&cam.in) != ZC_OK)
        throw UsageError("invalid intrinsics (fx, fy, r0 must be > 0 and all finite)");
    if (o.supersample < 1 || o.supersample > 16)
        throw UsageError("supersample must be 1..16");
    if (o.frames < 1 || o.frames > 1024)
        throw UsageError("frames must be 1..1024");
    if (!(o.blur_sigma >= 0 && o.blur_sigma <= 50) || !(o.jitter_sigma >= 0 && o.jitter_sigma <= 50) ||
        !(o.noise_sigma >= 0 && o.noise_sigma <= 255))
        throw UsageError("blur (<= 50 px), jitter (<= 50 px) and noise (<= 255) must be >= 0");
    if (!(o.lpf_cutoff >= 0 && o.lpf_cutoff <= 1))
        throw UsageError("low-pass cutoff must be in [0, 1] (fraction of Nyquist)");
}

cv::Mat render_analog(const Target &t, const Camera &cam, const RenderOptions &o)
{
    check_render_setup(cam, o);
    std::vector<FaceMap> maps;
    for (size_t f = 0; f < t.faces.size(); f++)
        maps.push_back(face_map(t, static_cast<int>(f), cam));
    const int W = cam.width, H = cam.height, S = o.supersample;
    cv::Mat img(H, W, CV_64F);
    // Row by row on every core (each pixel depends on nothing but its own samples, so the image
    // is the same for any number of threads). A row's samples are undistorted in one batch
    // (zc_undistort_points: the intrinsics checked and prepared once, the same values as
    // zc_undistort_point's); a row where the batch fails is redone sample by sample, each
    // failing sample taking the background.
    const size_t per_row = size_t(W) * size_t(S) * size_t(S);
    cli::parallel_for(size_t(H), cli::jobs_for_points(size_t(H) * per_row), [&](size_t rr) {
        const int r = int(rr);
        // Each thread's row buffers kept from row to row and image to image: allocated afresh
        // for every row, they were fresh memory each time under AddressSanitizer (its
        // quarantine), a quarter of the sanitized renders' time in page faults.
        thread_local std::vector<zc_real> xy, uv;
        thread_local std::vector<char> ok;
        xy.resize(2 * per_row);
        uv.resize(2 * per_row);
        ok.assign(per_row, 1);
        size_t k = 0;
        for (int c = 0; c < W; c++) {
            // N-rooks pattern (all S^2 samples at distinct x and distinct y, so an edge along
            // a pixel axis is resolved to 1/S^2 px) shifted by a per-pixel pseudo-random
            // phase, so that what aliasing remains is zero-mean noise, not a bias of a line.
            double phx = hash_unit(r, c, kSamplingSeed), phy = hash_unit(c, r, kSamplingSeed ^ 0x5bd1e995u);
            for (int sy = 0; sy < S; sy++)
                for (int sx = 0; sx < S; sx++, k++) {
                    xy[2 * k] = c - 0.5 + (sx + (sy + phx) / S) / S;
                    xy[2 * k + 1] = (H - 1 - r) - 0.5 + (sy + (sx + phy) / S) / S;
                }
        }
        if (zc_undistort_points(&cam.in, xy.data(), uv.data(), per_row, nullptr) != ZC_OK)
            for (size_t i = 0; i < per_row; i++)
                ok[i] = zc_undistort_point(&cam.in, xy[2 * i], xy[2 * i + 1], &uv[2 * i], &uv[2 * i + 1]) == ZC_OK;
        double *row = img.ptr<double>(r);
        k = 0;
        for (int c = 0; c < W; c++) {
            double acc = 0;
            for (int q = 0; q < S * S; q++, k++) {
                const double xu = uv[2 * k], yu = uv[2 * k + 1];
                double grey = o.background;
                if (ok[k]) {
                    double best = std::numeric_limits<double>::infinity();
                    for (size_t f = 0; f < maps.size(); f++) {
                        if (!maps[f].usable)
                            continue;
                        // Hinv (xu, yu, 1)' written out (Matx's product, the same sums in
                        // the same order, costs a call per entry in a sanitized build)
                        const double *H = maps[f].Hinv.val;
                        const double h0 = H[0] * xu + H[1] * yu + H[2], h1 = H[3] * xu + H[4] * yu + H[5],
                                     h2 = H[6] * xu + H[7] * yu + H[8];
                        if (!(h2 > 0))
                            continue; // plane behind the camera along this ray
                        double depth = 1 / h2, u = h0 * depth, v = h1 * depth;
                        const Face &fc = t.faces[f];
                        if (u < fc.umin || u > fc.umax || v < fc.vmin || v > fc.vmax || depth >= best)
                            continue;
                        best = depth;
                        grey = o.black + (o.white - o.black) * t.reflectance(static_cast<int>(f), u, v);
                    }
                }
                acc += grey;
            }
            row[c] = acc / (S * S);
        }
    });
    if (o.blur_sigma > 0)
        cv::GaussianBlur(img, img, cv::Size(0, 0), o.blur_sigma, o.blur_sigma, cv::BORDER_REPLICATE);
    if (o.lpf_cutoff > 0 && o.lpf_cutoff < 1)
        cv::filter2D(img, img, CV_64F, lpf_kernel(o.lpf_cutoff), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    return img;
}

cv::Mat capture_frames(const cv::Mat &analog, const RenderOptions &o)
{
    std::mt19937_64 rng(o.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const int W = analog.cols, H = analog.rows;
    cv::Mat sum = cv::Mat::zeros(H, W, CV_64F), frame, mapx(H, W, CV_32F), mapy(H, W, CV_32F);
    for (int f = 0; f < o.frames; f++) {
        if (o.jitter_sigma > 0) {
            for (int r = 0; r < H; r++) {
                double delta = o.jitter_sigma * gauss(rng);
                for (int c = 0; c < W; c++) {
                    mapx.at<float>(r, c) = static_cast<float>(c + delta);
                    mapy.at<float>(r, c) = static_cast<float>(r);
                }
            }
            cv::remap(analog, frame, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
        } else {
            frame = analog.clone();
        }
        for (int r = 0; r < H; r++) {
            double *p = frame.ptr<double>(r), *s = sum.ptr<double>(r);
            for (int c = 0; c < W; c++) {
                double v = std::round(p[c] + (o.noise_sigma > 0 ? o.noise_sigma * gauss(rng) : 0.0));
                s[c] += v < 0 ? 0 : (v > 255 ? 255 : v);
            }
        }
    }
    cv::Mat out;
    if (o.frames == 1)
        sum.convertTo(out, CV_8U);
    else
        sum.convertTo(out, CV_16U, 256.0 / o.frames);
    return out;
}

cv::Mat render(const Target &t, const Camera &cam, const RenderOptions &o)
{
    return capture_frames(render_analog(t, cam, o), o);
}

std::vector<Observation> ground_truth(const Target &t, const Camera &cam, const std::string &image_name)
{
    std::vector<Observation> out;
    for (const ControlPoint &p : t.points) {
        zc_real x, y;
        if (zc_project(&cam.in, &cam.pose, p.X.data(), &x, &y) != ZC_OK)
            continue;
        if (x < 0 || y < 0 || x > cam.width - 1 || y > cam.height - 1)
            continue;
        Observation o;
        o.image = image_name;
        o.point = p.id;
        o.X = p.X[0];
        o.Y = p.X[1];
        o.Z = p.X[2];
        o.x = x;
        o.y = y;
        out.push_back(o);
    }
    return out;
}

std::array<double, 2> disc_image_centroid(const Camera &cam, const Vec3 &C, const Vec3 &U, const Vec3 &V,
                                          double radius, int n)
{
    std::vector<double> xs(n), ys(n);
    for (int k = 0; k < n; k++) {
        double a = 2 * M_PI * k / n, cu = radius * std::cos(a), sv = radius * std::sin(a);
        zc_real X[3] = {C[0] + cu * U[0] + sv * V[0], C[1] + cu * U[1] + sv * V[1], C[2] + cu * U[2] + sv * V[2]};
        zc_real x, y;
        if (zc_project(&cam.in, &cam.pose, X, &x, &y) != ZC_OK)
            throw InputError("disc boundary does not project into the camera");
        xs[k] = x;
        ys[k] = y;
    }
    // Shoelace centroid.
    double A = 0, cx = 0, cy = 0;
    for (int k = 0; k < n; k++) {
        int j = (k + 1) % n;
        double cr = xs[k] * ys[j] - xs[j] * ys[k];
        A += cr;
        cx += (xs[k] + xs[j]) * cr;
        cy += (ys[k] + ys[j]) * cr;
    }
    return {cx / (3 * A), cy / (3 * A)};
}

} // namespace zc
