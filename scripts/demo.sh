#!/usr/bin/env bash
# make demo: the main job of zoomcal on built-in data, step by step, saying what each step shows.
set -euo pipefail
B=${BUILD:-build}
echo "== 1. the camera model (lib): project, distort, undistort"
"$B/demo/model_demo"
