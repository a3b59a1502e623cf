#include "table/opencv_channels.h"

#include <algorithm>
#include <cmath>

#include "cli/command.h"

namespace zc::table {

namespace {

struct Term {
    const char *raw, *px;
    int power; // of fx: displacement in pixels per term
};
// Order of OpenCV's distortion vector (k1 k2 p1 p2 k3 k4 k5 k6).
const Term kTerms[8] = {{"cv_k1", "cv_k1_px", 2}, {"cv_k2", "cv_k2_px", 4}, {"cv_p1", "cv_p1_px", 1},
                        {"cv_p2", "cv_p2_px", 1}, {"cv_k3", "cv_k3_px", 6}, {"cv_k4", "cv_k4_px", 2},
                        {"cv_k5", "cv_k5_px", 4}, {"cv_k6", "cv_k6_px", 6}};

std::string num(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
}

} // namespace

void opencv_channels_to_pixels(Grid &grid)
{
    const auto find = [&](const std::string &n) -> long {
        const auto it = std::find(grid.channels.begin(), grid.channels.end(), n);
        return it == grid.channels.end() ? -1 : long(it - grid.channels.begin());
    };
    const long fx = find("cv_fx");
    for (const Term &t : kTerms) {
        const long k = find(t.raw);
        if (k < 0)
            continue;
        if (fx < 0)
            throw InputError(grid.source + ": column " + t.raw + " (OpenCV's model) needs cv_fx beside it");
        if (find(t.px) >= 0)
            throw InputError(grid.source + ": both " + t.raw + " and " + t.px + " are given");
        for (size_t n = 0; n < grid.values[size_t(k)].size(); n++) {
            const double f = grid.values[size_t(fx)][n];
            if (!(f > 0))
                throw InputError(grid.source + ":" + std::to_string(grid.line[n]) + ": cv_fx " + num(f) +
                                 " is not > 0");
            const double s = std::pow(f, t.power);
            grid.values[size_t(k)][n] /= s;
            if (!grid.sigma[size_t(k)].empty() && std::isfinite(grid.sigma[size_t(k)][n]))
                grid.sigma[size_t(k)][n] /= s;
        }
        grid.channels[size_t(k)] = t.px;
    }
}

void prepare_opencv_channels(Grid &grid, BuildOptions &options)
{
    opencv_channels_to_pixels(grid);
    options.shared_choice.push_back(
        {"cv_k1_px", "cv_k2_px", "cv_k3_px", "cv_p1_px", "cv_p2_px", "cv_k4_px", "cv_k5_px", "cv_k6_px"});
}

int opencv_channels_at(const zc_table &t, const std::string &path, double zoom, double focus,
                       double v[12], bool *clamped)
{
    const char *base[4] = {"cv_fx", "cv_fy", "cv_cx", "cv_cy"};
    int ch[12];
    std::string missing;
    for (int k = 0; k < 4; k++)
        if (zc_table_channel(&t, base[k], &ch[k]) != ZC_OK)
            missing += std::string(missing.empty() ? "" : ", ") + base[k];
    for (int k = 0; k < 5; k++)
        if (zc_table_channel(&t, kTerms[k].px, &ch[4 + k]) != ZC_OK)
            missing += std::string(missing.empty() ? "" : ", ") + kTerms[k].px;
    int raw;
    if (zc_table_channel(&t, "cv_k1", &raw) == ZC_OK)
        throw InputError(path + ": its OpenCV channels are cv_k1.. as OpenCV writes them, which a table "
                                "interpolates wrongly between settings (normalised units change with fx); "
                                "rebuild the table from its GRID.csv with this zoomcal (`zoomcal table build`), "
                                "which stores them as cv_k1_px..");
    if (!missing.empty())
        throw InputError(path + ": no OpenCV channels (missing " + missing +
                         "): --format opencv|ros needs a table built from the GRID.csv of `zoomcal grid "
                         "--image-size WxH` (which re-adjusts OpenCV's model at every setting)");
    int n = 9, rational = 0;
    for (int k = 5; k < 8; k++)
        if (zc_table_channel(&t, kTerms[k].px, &ch[4 + k]) == ZC_OK)
            rational++;
    if (rational == 3)
        n = 12;
    else if (rational != 0)
        throw InputError(path + ": cv_k4_px, cv_k5_px and cv_k6_px must come together (the rational model)");
    for (int k = 0; k < n; k++) {
        zc_real x;
        const int rc = zc_table_eval(&t, ch[k], zc_real(zoom), zc_real(focus), &x);
        if (rc < 0)
            throw InputError(path + ": lookup of " + std::string(k < 4 ? base[k] : kTerms[k - 4].px) + " at zoom " + num(zoom) +
                             ", focus " + num(focus) + " failed: " + zc_status_str(rc));
        *clamped = *clamped || rc == ZC_WARN_CLAMPED;
        v[k] = double(x);
    }
    if (!(v[0] > 0 && v[1] > 0 && std::isfinite(v[0]) && std::isfinite(v[1])))
        throw InputError(path + ": cv_fx, cv_fy at zoom " + num(zoom) + ", focus " + num(focus) + " not > 0");
    // v[4..]: D in OpenCV's order, from pixel units with the looked-up fx.
    for (int k = 4; k < n; k++)
        v[k] *= std::pow(v[0], kTerms[k - 4].power);
    return n;
}

int opencv_term_index(const std::string &raw_name)
{
    for (int k = 0; k < 8; k++)
        if (raw_name == kTerms[k].raw)
            return 4 + k;
    return -1;
}

} // namespace zc::table
