// zoomcal export: a RESULT.yaml's OpenCV export in another tool's own file format.
#include <csignal>
#include <cstdio>

#include "cli/args.h"
#include "cli/command.h"
#include "export/camera_export.h"
#include "io/output_file.h"

namespace zc {
namespace {

const char *const kHelp =
    "usage: zoomcal export RESULT.yaml --format opencv|ros|mrcal -o FILE\n"
    "\n"
    "Writes the OpenCV model of a RESULT.yaml of `zoomcal calibrate` (its key opencv: OpenCV's\n"
    "model adjusted to the same observations, 5 coefficients or the rational model's 8) in\n"
    "another tool's own format. Pixels and frames are OpenCV's (origin at the top-left\n"
    "pixel's centre, v down, camera looking along +z); tvec in the target's units (mm).\n"
    "\n"
    "formats:\n"
    "  opencv   the layout of OpenCV's calibration sample, at the top level: image_width,\n"
    "           image_height, camera_matrix, distortion_coefficients, avg_reprojection_error,\n"
    "           per_view_reprojection_errors, extrinsic_parameters (rvec, tvec per view, in\n"
    "           the order the views first appear in OBS.csv), view_names\n"
    "  ros      a camera_info calibration YAML as camera_calibration_parsers writes it\n"
    "           (distortion_model plumb_bob or rational_polynomial; rectification I,\n"
    "           projection [K | 0])\n"
    "  mrcal    a .cameramodel, LENSMODEL_OPENCV5 or LENSMODEL_OPENCV8, projecting exactly\n"
    "           as the OpenCV file does (the optimization's inputs are not included)\n"
    "\n"
    "options:\n"
    "  --format F          opencv, ros or mrcal (required)\n"
    "  -o, --output FILE   the file to write (required; replaced atomically)\n"
    "  --camera-name NAME  ros: camera_name (default camera; letters, digits, '_')\n"
    "\n"
    "Refuses (exit 1) a RESULT.yaml without an OpenCV block (calibrated without\n"
    "--image-size: the image size, and so cy, is unknown) or with impossible values.\n";

int run(int argc, char **argv)
{
    cli::Args args(argc, argv, {"format", "output", "camera-name"});
    if (args.help()) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    std::signal(SIGXFSZ, SIG_IGN); // a file-size limit is a reported write error, not a kill
    if (args.positional().size() != 1)
        throw UsageError(args.positional().empty() ? "missing RESULT.yaml" : "more than one RESULT.yaml given");
    const std::string format = args.str("format", "");
    if (format != "opencv" && format != "ros" && format != "mrcal")
        throw UsageError(format.empty() ? "missing --format opencv|ros|mrcal"
                                        : "--format '" + format + "': expected opencv, ros or mrcal");
    const std::string output = args.str("output", "");
    if (output.empty())
        throw UsageError("missing -o FILE");
    const std::string name = args.str("camera-name", "camera");
    if (format != "ros" && args.has("camera-name"))
        throw UsageError("--camera-name is for --format ros");
    const exporting::CameraExport cam = exporting::read_result_export(args.positional()[0]);
    const std::string text = format == "opencv" ? exporting::format_opencv(cam)
                             : format == "ros"  ? exporting::format_ros(cam, name)
                                                : exporting::format_mrcal(cam);
    io::write_file_atomic(output, text);
    std::printf("wrote %s (%s, %s, %d coefficients)\n", output.c_str(), format.c_str(),
                 cam.D.size() == 8 ? "rational" : "plumb_bob", int(cam.D.size()));
    return 0;
}

} // namespace
} // namespace zc

ZC_REGISTER_COMMAND(export_cmd, "export", "a RESULT.yaml's OpenCV model as an OpenCV, ROS or mrcal file", zc::run);
