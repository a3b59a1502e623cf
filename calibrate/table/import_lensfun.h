// `zoomcal table import-lensfun`: a lens of the lensfun database (Debian liblensfun-data-v1,
// read with liblensfun-dev's lfDatabase) as a GRID.csv of zoomcal's own distortion model.
//
// For each focal length the lens has a distortion calibration at, lensfun's own modifier
// (lfModifier::ApplyGeometryDistortion, for the given image size and crop factor) maps ideal
// pixels to observed ones. zoomcal's model (ideal = observed - d(observed), radial part
//   x~ [a1 (q - 1) + a2 (q^2 - 1) + a3 (q^3 - 1)],  q = r^2 / r0^2,  r the observed radius in
// pixels from the image centre ((W - 1)/2, (H - 1)/2)) is fitted to that map by linear least
// squares, with a free scale s of the ideal image (s r_ideal = r_obs (1 - B(q))): lensfun's
// ideal image and zoomcal's differ by the radius at which distortion is zero, which is only a
// change of focal length (fx = s * lensfun's). The fit's residual is reported per focal length.
#pragma once

#include <string>
#include <vector>

namespace zc::table {

struct LensfunRow {
    double focal_mm = 0;
    double a1 = 0, a2 = 0, a3 = 0; // zoomcal's radial terms at r0
    double scale = 1;              // s: zoomcal's ideal radius / lensfun's
    double rms_px = 0, max_px = 0; // fit residual over the samples, pixels
};

struct LensfunImport {
    std::string maker, model; // as the database spells them
    double crop = 0;          // the crop factor used
    double r0 = 0;            // pixels
    int width = 0, height = 0;
    std::vector<LensfunRow> rows; // by increasing focal length
    std::string grid_csv;         // zoom (focal, mm), focus 0, a1, a2, a3; '#' comment lines
};

// Looks the lens up (maker and model matched exactly, ignoring case) and fits every focal
// length. `crop` <= 0: the lens's own calibration crop factor; `r0` <= 0: half the image's
// smaller side. Throws zc::InputError for: the database not loading; an unknown maker (with
// the makers of similar name); an unknown model of a known maker (with lensfun's closest
// matches); a lens without distortion calibrations; a fit whose largest residual exceeds
// `max_residual_px` or is not finite (naming the focal length).
LensfunImport import_lensfun(const std::string &maker, const std::string &model, int width,
                             int height, double crop, double r0, double max_residual_px);

// Whether lensfun's database loads on this machine (tests skip without it).
bool lensfun_database_available();

int run_import_lensfun(int argc, char **argv);

} // namespace zc::table
