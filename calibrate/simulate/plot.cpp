#include "simulate/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/command.h"

namespace zc::simulate {

void plot_png(const std::string &path, const std::string &title, const std::string &xlabel, const std::string &ylabel,
              const std::vector<double> &xs, const std::vector<Series> &series)
{
    const int W = 720, H = 480, L = 80, R = 150, T = 40, B = 60;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    double x0 = *std::min_element(xs.begin(), xs.end()), x1 = *std::max_element(xs.begin(), xs.end());
    double y1 = 0;
    for (const auto &s : series)
        for (double v : s.y)
            if (std::isfinite(v))
                y1 = std::max(y1, v);
    if (x1 <= x0)
        x1 = x0 + 1;
    if (y1 <= 0)
        y1 = 1;
    y1 *= 1.1;
    auto px = [&](double x, double y) {
        return cv::Point(int(L + (x - x0) / (x1 - x0) * (W - L - R)), int(H - B - y / y1 * (H - T - B)));
    };
    const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
    char buf[64];
    for (int k = 0; k <= 5; k++) {
        double y = y1 * k / 5, x = x0 + (x1 - x0) * k / 5;
        cv::line(img, px(x0, y), px(x1, y), grey, 1);
        std::snprintf(buf, sizeof buf, "%.3g", y);
        cv::putText(img, buf, px(x0, y) + cv::Point(-70, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
        std::snprintf(buf, sizeof buf, "%.3g", x);
        cv::putText(img, buf, px(x, 0) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    }
    cv::rectangle(img, px(x0, y1), px(x1, 0), black, 1);
    cv::putText(img, title, cv::Point(L, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
    cv::putText(img, xlabel, cv::Point(W / 2 - 60, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
    cv::putText(img, ylabel, cv::Point(5, T - 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    static const cv::Scalar colours[] = {{200, 0, 0},   {0, 150, 0},   {0, 0, 220}, {0, 160, 200},
                                         {160, 0, 160}, {100, 100, 0}, {0, 0, 0}};
    for (size_t s = 0; s < series.size(); s++) {
        const cv::Scalar c = colours[s % 7];
        for (size_t k = 0; k < xs.size() && k < series[s].y.size(); k++) {
            cv::circle(img, px(xs[k], series[s].y[k]), 3, c, cv::FILLED, cv::LINE_AA);
            if (k > 0)
                cv::line(img, px(xs[k - 1], series[s].y[k - 1]), px(xs[k], series[s].y[k]), c, 2, cv::LINE_AA);
        }
        cv::Point lg(W - R + 15, T + 20 + int(s) * 22);
        cv::line(img, lg, lg + cv::Point(25, 0), c, 2, cv::LINE_AA);
        cv::putText(img, series[s].name, lg + cv::Point(32, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    }
    bool ok = false;
    try {
        ok = cv::imwrite(path, img);
    } catch (const cv::Exception &) {
        ok = false;
    }
    if (!ok)
        throw InputError(path + ": cannot write the PNG plot");
}

} // namespace zc::simulate
