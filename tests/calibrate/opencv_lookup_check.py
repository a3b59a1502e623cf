#!/usr/bin/python3
"""`zoomcal table lookup --format opencv|ros` at a calibrated setting, checked with OpenCV.

usage: opencv_lookup_check.py OBS.csv MANIFEST.csv GRID.csv ZOOM FOCUS LOOKUP.opencv.yaml LOOKUP.ros.yaml

The lookup's K and D (read by cv2.FileStorage, and the ROS file by PyYAML: equal) reproject the
observations of that setting (the manifest's images at ZOOM, FOCUS; OBS.csv in zoomcal's frame,
y up, converted to OpenCV's v = (H - 1) - y) with each view's pose solved by cv2.solvePnP and
refined by cv2.solvePnPRefineLM: the rms (sqrt of the mean over points of du^2 + dv^2) must
equal the grid's own OpenCV fit (GRID.csv's cv_rms at that setting, read with Python's csv
module) to 1e-6 relative. A camera matrix 0.1 % off must not (the check can fail).
"""
import csv
import os
import sys

import cv2
import numpy as np
import yaml


def fail(msg):
    print("opencv_lookup_check: FAIL: " + msg)
    sys.exit(1)


def rms_of(views, K, D):
    ss, n = 0.0, 0
    for X, uv in views:
        ok, rvec, tvec = cv2.solvePnP(X, uv, K, D, flags=cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            fail("solvePnP failed")
        rvec, tvec = cv2.solvePnPRefineLM(X, uv, K, D, rvec, tvec,
                                          (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 200, 1e-15))
        proj, _ = cv2.projectPoints(X, rvec, tvec, K, D)
        d = proj.reshape(-1, 2) - uv
        ss += float((d * d).sum())
        n += len(uv)
    return (ss / n) ** 0.5


def main():
    obs_path, man_path, grid_path, zoom, focus, cv_path, ros_path = sys.argv[1:8]
    zoom, focus = float(zoom), float(focus)
    fs = cv2.FileStorage(cv_path, cv2.FILE_STORAGE_READ)
    K, D = fs.getNode("camera_matrix").mat(), fs.getNode("distortion_coefficients").mat().reshape(-1)
    W, H = int(fs.getNode("image_width").real()), int(fs.getNode("image_height").real())
    ros = yaml.safe_load(open(ros_path))
    if np.abs(np.array(ros["camera_matrix"]["data"]).reshape(3, 3) - K).max() != 0 or \
            np.abs(np.array(ros["distortion_coefficients"]["data"]) - D).max() != 0:
        fail("the ROS file's K, D differ from the OpenCV file's")
    images = {r["file"] for r in csv.DictReader(open(man_path))
              if float(r["zoom"]) == zoom and float(r["focus"]) == focus}
    if not images:
        fail("no image of the manifest at zoom %g focus %g" % (zoom, focus))
    pts = {}
    for r in csv.DictReader(line for line in open(obs_path) if not line.startswith("#")):
        # OBS.csv names a manifest file, or a path with its base name (as zoomcal grid matches)
        if r["image"] in images or os.path.basename(r["image"]) in {os.path.basename(i) for i in images}:
            pts.setdefault(r["image"], []).append(
                ([float(r["X"]), float(r["Y"]), float(r["Z"])], [float(r["x"]), (H - 1) - float(r["y"])]))
    views = [(np.array([p[0] for p in v]), np.array([p[1] for p in v])) for v in pts.values()]
    if not views:
        fail("OBS.csv has no observation of the setting's images")
    grid_rms = None
    for r in csv.DictReader(line for line in open(grid_path) if not line.startswith("#")):
        if float(r["zoom"]) == zoom and float(r["focus"]) == focus:
            grid_rms = float(r["cv_rms"])
    if grid_rms is None:
        fail("GRID.csv has no cv_rms at zoom %g focus %g" % (zoom, focus))
    rms = rms_of(views, K, D)
    rel = abs(rms - grid_rms) / grid_rms
    print("opencv_lookup_check: zoom %g focus %g: %d views, %d points: rms %.9f px with the lookup's K, D, "
          "the grid's OpenCV fit %.9f px (relative difference %.2g)" %
          (zoom, focus, len(views), sum(len(v[1]) for v in views), rms, grid_rms, rel))
    if rel > 1e-6:
        fail("the lookup's K, D do not reproject as the grid's own OpenCV fit")
    K2 = K.copy()
    K2[0, 0] *= 1.001
    K2[1, 1] *= 1.001
    off = rms_of(views, K2, D)
    if not abs(off - grid_rms) / grid_rms > 1e-4:
        fail("a camera matrix 0.1 %% off reprojects as well (%.9f px): the check cannot fail" % off)


main()
