#!/usr/bin/env python3
"""Reads zoomcal's exports with the peers' own libraries only (cv2, PyYAML, mrcal) and checks
them against OpenCV's own calibration of the same observations.

usage: export_check.py OBS.csv RESULT.yaml OPENCV.yaml ROS.yaml MODEL.cameramodel

OBS.csv holds the observations in zoomcal's o-xy pixels (y up); they are converted to OpenCV's
frame with v = (H - 1) - y. RESULT.yaml is read with cv2.FileStorage only for the list of points
data snooping removed (so the same points are compared). Prints the figures; exit 1 on failure.
"""
import csv
import sys

import cv2
import mrcal
import numpy as np
import yaml

obs_path, result_path, cv_path, ros_path, mrcal_path = sys.argv[1:6]
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


# ---- the OpenCV export, through cv2.FileStorage
fs = cv2.FileStorage(cv_path, cv2.FILE_STORAGE_READ)
K = fs.getNode("camera_matrix").mat()
D = fs.getNode("distortion_coefficients").mat().ravel()
W = int(fs.getNode("image_width").real())
H = int(fs.getNode("image_height").real())
ext = fs.getNode("extrinsic_parameters").mat()
per_view = fs.getNode("per_view_reprojection_errors").mat().ravel()
avg = fs.getNode("avg_reprojection_error").real()
names_node = fs.getNode("view_names")
names = [names_node.at(i).string() for i in range(names_node.size())]
fs.release()
check(K.shape == (3, 3) and D.size in (5, 8) and ext.shape == (len(names), 6), "OpenCV export layout")

# Points data snooping removed (image index into RESULT.yaml's images, point id).
rs = cv2.FileStorage(result_path, cv2.FILE_STORAGE_READ)
removed = set()
rb = rs.getNode("removed_blunders")
images_node = rs.getNode("images")
result_names = [images_node.at(i).getNode("name").string() for i in range(images_node.size())]
for i in range(rb.size()):
    e = rb.at(i)
    removed.add((result_names[int(e.getNode("image").real())], e.getNode("point").string()))
rs.release()
check(result_names == names, "view names in the order of RESULT.yaml's images")

# The observations, views in order of first appearance.
views = {}
order = []
with open(obs_path, newline="") as f:
    for row in csv.DictReader(line for line in f if not line.startswith("#")):  # "# image_size: WxH"
        im = row["image"]
        if (im, row["point"]) in removed:
            continue
        if im not in views:
            views[im] = ([], [])
            order.append(im)
        views[im][0].append([float(row["X"]), float(row["Y"]), float(row["Z"])])
        views[im][1].append([float(row["x"]), (H - 1) - float(row["y"])])
check(order == names, "views in the order they first appear in OBS.csv")
obj = [np.array(views[n][0], np.float64) for n in order]
img = [np.array(views[n][1], np.float64) for n in order]

# The export's own reprojection, with its K, D, rvecs, tvecs through cv2.projectPoints.
sq, n = 0.0, 0
for j in range(len(order)):
    p, _ = cv2.projectPoints(obj[j], ext[j, :3], ext[j, 3:], K, D)
    e = p.reshape(-1, 2) - img[j]
    sq += float((e * e).sum())
    n += len(e)
export_rms = (sq / n) ** 0.5
check(abs(export_rms - avg) <= 1e-6 * max(avg, 1e-3), "avg_reprojection_error %.6g px is what projectPoints gives (%.6g)" % (avg, export_rms))

# OpenCV's own calibration of the same points, with the same model (5 or rational 8).
flags = cv2.CALIB_RATIONAL_MODEL if D.size == 8 else 0
planar = all(np.ptp(o[:, 2]) < 1e-9 for o in obj)
if planar:
    K0, D0 = None, None
else:  # OpenCV needs an intrinsic guess for a non-planar target: a rough one.
    flags |= cv2.CALIB_USE_INTRINSIC_GUESS
    K0 = np.array([[K[0, 0] * 1.02, 0, (W - 1) / 2], [0, K[0, 0] * 1.02, (H - 1) / 2], [0, 0, 1]])
    D0 = np.zeros(D.size)
rms_cc, Kc, Dc, _, _ = cv2.calibrateCamera([o.astype(np.float32) for o in obj], [i.astype(np.float32) for i in img],
                                           (W, H), K0, D0, flags=flags,
                                           criteria=(cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-15))
print("FIGURE export rms %.5f px, cv2.calibrateCamera %.5f px on the same %d points (ratio %.4f); fx %.3f vs %.3f" %
      (export_rms, rms_cc, n, export_rms / rms_cc, K[0, 0], Kc[0, 0]))
check(export_rms <= rms_cc * 1.01, "export rms within 1 % of cv2.calibrateCamera's")

# ---- ROS camera_info, through PyYAML
with open(ros_path) as f:
    ros = yaml.safe_load(f)
Kr = np.array(ros["camera_matrix"]["data"], float).reshape(ros["camera_matrix"]["rows"], ros["camera_matrix"]["cols"])
Dr = np.array(ros["distortion_coefficients"]["data"], float)
check(ros["image_width"] == W and ros["image_height"] == H, "ROS image size")
check(ros["distortion_model"] == ("rational_polynomial" if D.size == 8 else "plumb_bob"), "ROS distortion_model")
check(np.array_equal(Kr, K) and np.array_equal(Dr, D), "ROS K and D equal the OpenCV export's (exactly)")
P = np.array(ros["projection_matrix"]["data"], float).reshape(3, 4)
Rr = np.array(ros["rectification_matrix"]["data"], float).reshape(3, 3)
check(np.array_equal(P[:, :3], K) and not P[:, 3].any() and np.array_equal(Rr, np.eye(3)), "ROS R = I, P = [K | 0]")
print("FIGURE ros K, D max difference from OpenCV: %g, %g" % (abs(Kr - K).max(), abs(Dr - D).max()))

# ---- mrcal .cameramodel, through mrcal
m = mrcal.cameramodel(mrcal_path)
lensmodel, intrinsics = m.intrinsics()
check(lensmodel == "LENSMODEL_OPENCV%d" % D.size, "mrcal lens model %s" % lensmodel)
check(tuple(m.imagersize()) == (W, H), "mrcal imager size")
worst = 0.0
for j in range(len(order)):
    R, _ = cv2.Rodrigues(ext[j, :3])
    pc = obj[j] @ R.T + ext[j, 3:]
    pm = mrcal.project(pc, lensmodel, intrinsics)
    po, _ = cv2.projectPoints(obj[j], ext[j, :3], ext[j, 3:], K, D)
    worst = max(worst, float(np.abs(pm - po.reshape(-1, 2)).max()))
print("FIGURE mrcal projection vs cv2.projectPoints: max %.3g px" % worst)
check(worst <= 1e-6, "mrcal projects as OpenCV within 1e-6 px")

sys.exit(1 if failures else 0)
