#include "detect/crossfit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "detect/levmar.h"
#include "linalg/dense.h"
#include "detect/lines.h"

namespace zc {

cv::Mat grey_window(const cv::Mat &image, int col, int row, int n)
{
    if (image.empty() || image.channels() != 1 || col - n < 0 || row - n < 0 || col + n >= image.cols ||
        row + n >= image.rows)
        return cv::Mat();
    cv::Mat w;
    double scale = image.depth() == CV_16U ? 1.0 / 256 : 1.0;
    image(cv::Rect(col - n, row - n, 2 * n + 1, 2 * n + 1)).convertTo(w, CV_64F, scale);
    return w;
}

namespace {

// Window sample at local o-xy offset (x, y) from the centre pixel, bilinear; w is top row first.
double sample(const cv::Mat &w, int n, double x, double y)
{
    double c = n + x, r = n - y;
    int c0 = static_cast<int>(std::floor(c)), r0 = static_cast<int>(std::floor(r));
    c0 = std::clamp(c0, 0, w.cols - 2);
    r0 = std::clamp(r0, 0, w.rows - 2);
    double fc = std::clamp(c - c0, 0.0, 1.0), fr = std::clamp(r - r0, 0.0, 1.0);
    return (1 - fr) * ((1 - fc) * w.at<double>(r0, c0) + fc * w.at<double>(r0, c0 + 1)) +
           fr * ((1 - fc) * w.at<double>(r0 + 1, c0) + fc * w.at<double>(r0 + 1, c0 + 1));
}

double percentile(std::vector<double> v, double q)
{
    size_t k = static_cast<size_t>(q * (v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
}

// Brightness of the line through (px, py) with direction phi, both sides, radii [r_in, n).
double branch_score(const cv::Mat &w, int n, double px, double py, double phi, double r_in)
{
    double s = 0, c = std::cos(phi), si = std::sin(phi);
    for (double rho = r_in; rho < n - 1; rho += 1.0)
        s += sample(w, n, px + rho * c, py + rho * si) + sample(w, n, px - rho * c, py - rho * si);
    return s;
}

// Full width at half maximum of the profile across the line (direction phi) at distance rho.
double branch_fwhm(const cv::Mat &w, int n, double px, double py, double phi, double rho, double lo, double hi)
{
    double c = std::cos(phi), s = std::sin(phi), half = (lo + hi) / 2, count = 0;
    const double step = 0.25;
    for (double t = -n / 2.0; t <= n / 2.0; t += step) {
        double x = px + rho * c - t * s, y = py + rho * s + t * c;
        if (sample(w, n, x, y) > half)
            count += step;
    }
    return std::max(count, 1.0);
}

} // namespace

CrossFit fit_cross(const cv::Mat &image, double x0, double y0, const CrossFitOptions &opt)
{
    CrossFit out;
    const int n = opt.half_window;
    if (n < 4 || n > 100 || !std::isfinite(x0) || !std::isfinite(y0)) {
        out.why = "bad window size or start point";
        return out;
    }
    const int cx = static_cast<int>(std::lround(x0)), cy = static_cast<int>(std::lround(y0));
    const int col = cx, row = (image.rows - 1) - cy;
    cv::Mat w = grey_window(image, col, row, n);
    if (w.empty()) {
        out.why = "window leaves the image";
        return out;
    }
    const double px = x0 - cx, py = y0 - cy; // start point, local o-xy
    std::vector<double> all(w.begin<double>(), w.end<double>());
    double lo = percentile(all, 0.25), hi = percentile(all, 0.98);
    if (!(hi - lo > 4)) {
        out.why = "no contrast in the window";
        return out;
    }
    // Branch directions: the brightest line through the start point, then the brightest one
    // at least 20 degrees away from it.
    const int steps = 180;
    std::vector<double> score(steps);
    for (int k = 0; k < steps; k++)
        score[k] = branch_score(w, n, px, py, M_PI * k / steps, 3.0);
    int k1 = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin()), k2 = -1;
    for (int k = 0; k < steps; k++) {
        int dk = std::abs(k - k1);
        dk = std::min(dk, steps - dk);
        if (dk >= 20 && (k2 < 0 || score[k] > score[k2]))
            k2 = k;
    }
    const double phi[2] = {M_PI * k1 / steps, M_PI * k2 / steps};
    double fwhm[2];
    for (int i = 0; i < 2; i++)
        fwhm[i] = branch_fwhm(w, n, px, py, phi[i], n / 2.0, lo, hi);
    // Where the branches overlap, the image is not the sum of two lines: leave out a disc of
    // 1.5 line widths, wider for acute crosses, whose overlap reaches further along the
    // bisector (by 1 / sin of the angle between the branches).
    double sin_angle = std::max(0.5, std::fabs(std::sin(phi[0] - phi[1])));
    double r_ex = opt.exclude_radius > 0 ? opt.exclude_radius
                                         : std::min(n / 2.0, std::max(2.0, 1.5 * std::max(fwhm[0], fwhm[1]) / sin_angle));

    std::vector<double> xs, ys, is;
    for (int r = 0; r < w.rows; r++)
        for (int c = 0; c < w.cols; c++) {
            double x = c - n, y = n - r;
            if ((x - px) * (x - px) + (y - py) * (y - py) < r_ex * r_ex)
                continue;
            xs.push_back(x);
            ys.push_back(y);
            is.push_back(w.at<double>(r, c));
        }
    const int m = static_cast<int>(xs.size());
    Eigen::VectorXd p(11);
    p(0) = lo;
    p(1) = p(2) = 0;
    for (int i = 0; i < 2; i++) {
        double theta = phi[i] + M_PI / 2; // normal of a line with direction phi
        p(3 + 4 * i) = std::sqrt(hi - lo);
        p(4 + 4 * i) = 2 * std::sqrt(std::log(2.0)) / fwhm[i];
        p(5 + 4 * i) = -(px * std::cos(theta) + py * std::sin(theta));
        p(6 + 4 * i) = theta;
    }
    // The model over the window's pixels, written through raw pointers into the column-major
    // Jacobian (column c of J at J->data() + c * m): the same arithmetic as Eigen's accessors,
    // without a call per entry in an unoptimized (sanitized) build.
    LmModel model = [&](const Eigen::VectorXd &v, Eigen::VectorXd &res, Eigen::MatrixXd *J) {
        res.resize(m);
        if (J)
            J->resize(m, 11);
        const double *q = v.data();
        double *r = res.data(), *jc = J ? J->data() : nullptr;
        const double cs[2] = {std::cos(q[6]), std::cos(q[10])}, sn[2] = {std::sin(q[6]), std::sin(q[10])};
        for (int k = 0; k < m; k++) {
            double x = xs[k], y = ys[k], F = q[0] + q[1] * x + q[2] * y;
            if (jc) {
                jc[k] = -1;
                jc[k + m] = -x;
                jc[k + 2 * m] = -y;
            }
            for (int i = 0; i < 2; i++) {
                double d = q[3 + 4 * i], e = q[4 + 4 * i], l = q[5 + 4 * i], ct = cs[i], st = sn[i];
                double s = x * ct + y * st + l;
                double G = std::exp(-e * e * s * s), dG = d * d * G;
                F += dG;
                if (jc) { // residual = I - F, so every derivative is negated
                    double *col = jc + (3 + 4 * i) * m + k;
                    col[0] = -2 * d * G;
                    col[m] = 2 * e * s * s * dG;
                    col[2 * m] = 2 * e * e * s * dG;
                    col[3 * m] = 2 * e * e * s * dG * (-x * st + y * ct);
                }
            }
            r[k] = is[k] - F;
        }
        return true;
    };
    LmResult lm = levenberg_marquardt(model, p, opt.max_iterations);
    out.iterations = lm.iterations;
    out.pixels = m;
    for (int i = 0; i < 11; i++)
        out.params[i] = p(i);
    if (!lm.converged || !p.allFinite()) {
        out.why = "fit did not converge";
        return out;
    }
    if (p(3) * p(3) < 0.1 * (hi - lo) || p(7) * p(7) < 0.1 * (hi - lo)) {
        out.why = "a branch is too faint";
        return out;
    }
    double sigma0_sq = lm.cost / std::max(1, m - 11);
    Eigen::MatrixXd C = sigma0_sq * linalg::symmetric_inverse(lm.JtJ);
    LineIntersection q = intersect_fitted_lines(p, C, 5, 6, 9, 10);
    if (!q.ok) {
        out.why = "branches nearly parallel or singular fit";
        return out;
    }
    if (std::hypot(q.x - px, q.y - py) > n / 2.0) {
        out.why = "centre moved more than half a window";
        return out;
    }
    const Eigen::Matrix2d &Q = q.cov;
    const double qx = q.x, qy = q.y;
    out.ok = true;
    out.x = cx + qx;
    out.y = cy + qy;
    out.sigma_x = std::sqrt(Q(0, 0));
    out.sigma_y = std::sqrt(Q(1, 1));
    out.sigma = std::sqrt((Q(0, 0) + Q(1, 1)) / 2);
    out.rms_residual = std::sqrt(lm.cost / m);
    return out;
}

} // namespace zc
