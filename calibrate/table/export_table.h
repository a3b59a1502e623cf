// `zoomcal table export`: a zoom/focus table in the formats of the tools zoom lenses are used
// with: Unreal Engine's lens file (.ulens, docs/ulens.md) and a lensfun XML <lens> entry.
//
// Frames: OpenCV's and the peers' pixel frame (origin at the top-left pixel's centre, u right,
// v down); zoomcal's own values (docs/model.md, y up) are converted with v = (H - 1) - y.
#pragma once

#include <string>
#include <vector>

#include "zoomcal/table.h"

namespace zc::table {

// OpenCV's 5-coefficient model (k1 k2 p1 p2 k3, ideal -> observed, normalised coordinates) at
// one setting, in pixels of the OpenCV frame.
struct OpencvModel {
    double fx = 0, fy = 0, cx = 0, cy = 0; // px
    double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
    double rms_px = 0, max_px = 0; // distance from zoomcal's model over the image (0 when read
                                   // from the table's own OpenCV channels)
    bool from_channels = false;    // true: the table's cv_* channels (a re-adjustment)
};

// OpenCV's model closest to zoomcal's intrinsics `in` (docs/model.md) over a W x H image: a
// linear least-squares fit of s, s k1, s k2, s k3, s p1, s p2 with fx' = s fx, fy' = s fy,
// cx = x0, cy = (H - 1) - y0 (the principal point is kept; the free scale s absorbs the
// difference of the ideal images, zoomcal's having no radial distortion at r0), on a 25 x 19
// grid of observed pixels covering the image, corners included; the residuals are the pixel
// distances between OpenCV's projection of each point's ray and the observed pixel.
// InputError when the fit is not finite (a model that folds inside the image).
OpencvModel opencv_from_zoomcal(const zc_intrinsics &in, int width, int height);

// Sensor size for the peers that need millimetres.
struct SensorSize {
    double width_mm = 0, height_mm = 0; // > 0
};
// From --sensor-width MM (height = MM * H / W, square pixels) or --pixel-pitch UM (width =
// W * UM / 1000). UsageError when neither or both are given, or the value is not > 0.
SensorSize sensor_size(bool has_width, double width_mm, bool has_pitch, double pitch_um,
                       int width, int height);

struct UlensOptions {
    std::string name = "zoomcal"; // metadata.name and lensInfo.modelName
    std::string serial;           // lensInfo.serialNumber (may be empty)
    SensorSize sensor;
    double max_residual_px = 0.05; // refuse a node whose OpenCV fit is worse than this
};

struct UlensExport {
    std::string json;          // the .ulens text
    size_t nodes = 0;          // rows per table (zoom x focus stored nodes)
    double worst_rms_px = 0;   // largest rms of the per-node fits
    double worst_max_px = 0;   // largest residual of the per-node fits
    bool from_channels = false; // the OpenCV values came from the table's cv_* channels
};

// The .ulens of table `t` (docs/ulens.md): one row per stored node (focus, zoom in the table's
// motor units) of FocalLengthTable (Fx = fx / W, Fy = fy / H), ImageCenterTable (Cx = cx / W,
// Cy = cy / H) and DistortionTable (K1, K2, K3, P1, P2: Unreal's "Spherical" model, which is
// OpenCV's), from the table's cv_* channels when it has them (`zoomcal grid` re-adjusted
// OpenCV's model to the observations), else from opencv_from_zoomcal at the node. InputError
// when the table has no image size, when lookups fail, or when a node's fit residual exceeds
// options.max_residual_px (naming the node and the figure).
UlensExport export_ulens(const zc_table &t, const UlensOptions &options);

struct LensfunOptions {
    std::string maker = "zoomcal", model = "zoomcal lens", mount = "Generic";
    SensorSize sensor;
    double focus = 0;       // the focus setting the calibrations are taken at (motor units)
    bool focus_given = false; // else: the middle focus node
    double max_residual_px = 0.05;
};

// One <distortion> calibration of the lensfun export and how well it follows zoomcal.
struct LensfunNode {
    double zoom = 0;     // motor units
    double focal_mm = 0; // fx * sensor width / W
    std::string model;   // poly3, poly5 or ptlens
    double terms[3] = {0, 0, 0};
    double scale = 1;    // lensfun's corrected image = zoomcal's ideal image scaled by this
    double rms_px = 0, max_px = 0; // measured through liblensfun on the exported XML
};

struct LensfunExport {
    std::string xml;
    double crop_factor = 0;
    double centre[2] = {0, 0};    // <center x y>: lensfun's shift of the distortion centre
    double centre_px[2] = {0, 0}; // the pixel it puts the centre on (OpenCV frame)
    std::vector<LensfunNode> nodes;
    double worst_max_px = 0;
};

// The lensfun XML (lensfun database version 1, liblensfun 0.3.x) of table `t` at one focus
// setting: a <lens> with one <distortion> calibration per stored zoom node, focal length in mm
// from the sensor size, crop factor 43.2666 mm / sensor diagonal, aspect ratio W / H, and the
// lens centre shift <center x y> that puts lensfun's distortion centre on the nodes' mean
// principal point (measured through lfModifier: lensfun's centre is one per lens). One model
// for every focal length: the simplest of poly3, poly5, ptlens whose worst node is within
// max_residual_px (else the closest); its terms are fitted to zoomcal's map by least squares
// in lensfun's own normalisation (its basis functions are measured through lfModifier), with
// the ideal image's scale and offset free. A zoom node whose focal length (as written) is
// already listed is left out (named in the file's comment). The residual reported is measured
// on the XML as liblensfun loads it: lfModifier's ideal -> observed map, zoomcal's observed ->
// ideal (zc_undistort_point) of the result, and the best similarity between the two ideal
// images, on a 25 x 19 grid over the image, corners included. InputError when the table has
// no image size, the focus setting is outside the table's focus axis, liblensfun refuses the
// XML, or the residual of a node exceeds max_residual_px (naming the node, the focal length
// and the figure).
LensfunExport export_lensfun(const zc_table &t, const LensfunOptions &options);

// The residual of lensfun's correction against zoomcal's intrinsics `in` (see export_lensfun)
// for the lens `maker`/`model` of the database text `xml` at `focal_mm`; rms and max in px,
// `scale` the fitted similarity's scale. InputError when liblensfun does not load the text or
// has no such lens or no distortion at that focal length.
void lensfun_residual(const std::string &xml, const std::string &maker, const std::string &model,
                      double crop, double focal_mm, const zc_intrinsics &in, int width,
                      int height, double *rms_px, double *max_px, double *scale);

int run_table_export(int argc, char **argv);

} // namespace zc::table
