// Pixel statistics of a screenshot, for tests/calibrate/report_browser.sh:
//   report_png_stats FILE.png                 -> "width height mean stddev nonwhite dark"
//     (mean and stddev of the grey levels 0..255; nonwhite: the fraction of pixels below 245,
//     dark: below 100, i.e. text and lines)
//   report_png_stats FILE.png Y0 H OUT.png    -> crops rows Y0..Y0+H-1 into OUT.png (to look at
//     a tall screenshot part by part)
// Exit 1 with a message for an unreadable file.
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

int main(int argc, char **argv)
{
    if (argc != 2 && argc != 5) {
        std::fprintf(stderr, "usage: report_png_stats FILE.png [Y0 H OUT.png]\n");
        return 2;
    }
    cv::Mat img = cv::imread(argv[1], cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
        std::fprintf(stderr, "report_png_stats: %s: cannot read the image\n", argv[1]);
        return 1;
    }
    if (argc == 5) {
        const int y0 = std::atoi(argv[2]), h = std::atoi(argv[3]);
        if (y0 < 0 || h <= 0 || y0 >= img.rows) {
            std::fprintf(stderr, "report_png_stats: rows %d..%d outside the image (%d rows)\n", y0, y0 + h, img.rows);
            return 1;
        }
        cv::Mat colour = cv::imread(argv[1], cv::IMREAD_COLOR);
        const cv::Rect r(0, y0, colour.cols, std::min(h, colour.rows - y0));
        if (!cv::imwrite(argv[4], colour(r))) {
            std::fprintf(stderr, "report_png_stats: %s: cannot write\n", argv[4]);
            return 1;
        }
        return 0;
    }
    cv::Scalar mean, sd;
    cv::meanStdDev(img, mean, sd);
    const double n = double(img.total());
    std::printf("%d %d %.2f %.2f %.4f %.4f\n", img.cols, img.rows, mean[0], sd[0],
                double(cv::countNonZero(img < 245)) / n, double(cv::countNonZero(img < 100)) / n);
    return 0;
}
