#!/usr/bin/env bash
# End-to-end checks of calibrate's RESULT.yaml and `zoomcal export` through the real binary:
# atomic writes (/dev/full, a 40 KB file-size limit), a result that did not converge never
# replacing a previous one, and every export read back by the peer's own library.
set -uo pipefail
name=cli_export
source "$(dirname "$0")/cli_lib.sh"

py=/usr/bin/python3
"$py" -c 'import cv2, yaml, mrcal' 2>/dev/null || fail "python3-opencv, python3-yaml or python3-mrcal missing (make deps)"

# ---- RESULT.yaml written atomically (issue 17)
expect 0 "wrote" "$zc" simulate --report none --images 25 --out-dir "$d/sim" --write-observations "$d/obs.csv"
expect 0 "converged" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 -o "$d/r.yaml"
cp "$d/r.yaml" "$d/r.keep"
expect 1 "/dev/full" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 -o /dev/full
# A 40 KB file-size limit (ulimit -f counts 1024-byte blocks): the write fails, exit 1 naming
# the file, and the previous RESULT.yaml (larger than 40 KB) stays byte-identical.
[ "$(stat -c %s "$d/r.yaml")" -gt 40960 ] || fail "RESULT.yaml is too small for the 40 KB test"
( ulimit -f 40; "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 -o "$d/r.yaml" ) >"$d/out" 2>&1
rc=$?
[ "$rc" -eq 1 ] || { cat "$d/out"; fail "calibrate under a 40 KB limit exited $rc, expected 1"; }
grep -q "r.yaml" "$d/out" || { cat "$d/out"; fail "the write error does not name the file"; }
cmp -s "$d/r.yaml" "$d/r.keep" || fail "a failed write changed the previous RESULT.yaml"
ls -a "$d" | grep -q '\.tmp\.' && fail "a failed write left a temporary file"
# Not converged (one iteration from the closed-form initial values: --no-snooping, so no robust
# pass has converged beforehand, after which one step does): exit 1, written beside, the previous
# result untouched.
expect 1 "did not converge" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 --max-iterations 1 \
  --no-snooping -o "$d/r.yaml"
cmp -s "$d/r.yaml" "$d/r.keep" || fail "a result that did not converge replaced RESULT.yaml"
grep -q "converged: 0" "$d/r.unconverged.yaml" || fail "no r.unconverged.yaml"
expect 2 "max-iterations" "$zc" calibrate --observations "$d/obs.csv" --max-iterations 0 -o "$d/x.yaml"


# ---- data snooping options, warnings and --strict (issue 16)
grep -q "critical:" "$d/r.yaml" && grep -q "family_wise: 1" "$d/r.yaml" || fail "RESULT.yaml does not record the critical value"
expect 0 "critical value .* (family-wise alpha 0.001 over" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 \
  -o "$d/x.yaml"
for bad in -1 0 nan inf; do
  expect 2 "critical" "$zc" calibrate --observations "$d/obs.csv" --critical "$bad" -o "$d/x.yaml"
done
expect 2 "alpha" "$zc" calibrate --observations "$d/obs.csv" --alpha 1.5 -o "$d/x.yaml"
# The observations' sigmas claimed 10 times too small: sigma0 ~ 10, a warning; --strict: exit 1,
# RESULT.yaml left alone, the result beside it as .rejected.yaml.
awk -F, '!/^#/ && $1 != "image" {$8=0.02}1' OFS=, "$d/obs.csv" >"$d/small.csv"
expect 0 "warning: sigma0 = .* times too small" "$zc" calibrate --observations "$d/small.csv" --image-size 700x700 \
  -o "$d/small.yaml"
grep -q "times too small" "$d/small.yaml" || fail "the warning is not recorded in RESULT.yaml"
expect 1 "strict" "$zc" calibrate --observations "$d/small.csv" --image-size 700x700 --strict -o "$d/r.yaml"
cmp -s "$d/r.yaml" "$d/r.keep" || fail "a --strict rejection replaced RESULT.yaml"
[ -f "$d/r.rejected.yaml" ] || fail "no r.rejected.yaml"
# --full-covariance adds the dense matrix; without it only the intrinsics' correlations.
grep -q "^parameters:" "$d/r.yaml" && fail "the dense correlation matrix without --full-covariance"
expect 0 "converged" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 --full-covariance -o "$d/full.yaml"
grep -q "^parameters:" "$d/full.yaml" || fail "no dense correlation matrix with --full-covariance"
"$py" - "$d/full.yaml" <<'PY' || fail "RESULT.yaml is not readable by cv2.FileStorage"
import sys, cv2
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
assert fs.getNode("intrinsics_correlation").mat().shape[0] == fs.getNode("intrinsics_free").size()
r = fs.getNode("residuals").at(0)
names = fs.getNode("images")
assert names.at(int(r.getNode("image").real())).getNode("name").string() == "img1"
assert fs.getNode("correlation").mat().shape[0] == fs.getNode("parameters").size()
PY

# ---- zoomcal export, each file read back by its peer's own library (Debian's python3 with
# python3-opencv, python3-yaml, python3-mrcal).
exports() { # exports OBS RESULT PREFIX
  expect 0 "wrote" "$zc" export "$2" --format opencv -o "$3.opencv.yaml"
  expect 0 "wrote" "$zc" export "$2" --format ros --camera-name zc_cam -o "$3.ros.yaml"
  expect 0 "wrote" "$zc" export "$2" --format mrcal -o "$3.cameramodel"
  "$py" "$here/export_check.py" "$1" "$2" "$3.opencv.yaml" "$3.ros.yaml" "$3.cameramodel" >"$d/check" 2>&1 ||
    { cat "$d/check"; fail "export_check.py on $2"; }
  grep FIGURE "$d/check" | sed "s|^|cli_export: $(basename "$3"): |"
}
exports "$d/obs.csv" "$d/r.yaml" "$d/sim"
# Reading back: calibrate --initial from the OpenCV and the ROS export reaches the same fit.
for f in opencv.yaml ros.yaml; do
  expect 0 "converged" "$zc" calibrate --observations "$d/obs.csv" --initial "$d/sim.$f" -o "$d/init.yaml"
  "$py" - "$d/r.yaml" "$d/init.yaml" <<'PY' || fail "calibrate --initial $f differs"
import sys, cv2
a, b = (cv2.FileStorage(p, cv2.FILE_STORAGE_READ) for p in sys.argv[1:3])
for k in ("fx", "fy", "x0", "y0"):
    va, vb = a.getNode("intrinsics").getNode(k).real(), b.getNode("intrinsics").getNode(k).real()
    s = a.getNode("intrinsics_sigma").getNode(k).real()
    assert abs(va - vb) <= 1e-3 * s, (k, va, vb, s)
PY
done
# YAML that OpenCV's reader loops on or throws std::length_error for (found by fuzzing, in the
# fuzz corpus): refused with the line, by io/yaml_read.h, before OpenCV sees it.
fz="$here/../fuzz/corpus/fuzz_calib_yaml"
expect 1 "root_sequence_loop.yaml:2: the first entry is indented" "$zc" calibrate --observations "$d/obs.csv" \
  --initial "$fz/root_sequence_loop.yaml" -o "$d/yaml_refused.yaml"
expect 1 "opencv_parser_loop.yaml:4: the first entry is indented" "$zc" export "$fz/opencv_parser_loop.yaml" \
  --format opencv -o "$d/yaml_refused.yaml"
expect 1 "longer than OpenCV's reader takes" "$zc" calibrate --observations "$d/obs.csv" \
  --initial "$fz/length_error_key.yaml" -o "$d/yaml_refused.yaml"
printf 'a: 1\n- 2\n' >"$d/seq.yaml"
expect 1 "seq.yaml:2: '-' at column 0: expected a key" "$zc" report --result "$d/seq.yaml" -o "$d/yaml_refused.html"
{ [ -e "$d/yaml_refused.yaml" ] || [ -e "$d/yaml_refused.html" ]; } && fail "a refused input wrote an output"
expect 1 "differs from --image-size" "$zc" calibrate --observations "$d/obs.csv" --initial "$d/sim.opencv.yaml" --image-size 640x480 \
  -o "$d/x.yaml"
# Usage and input errors.
expect 2 "format" "$zc" export "$d/r.yaml" --format nope -o "$d/x"
expect 2 "missing RESULT.yaml" "$zc" export --format ros -o "$d/x"
expect 2 "camera-name" "$zc" export "$d/r.yaml" --format ros --camera-name "a b" -o "$d/x"
expect 1 "missing.yaml" "$zc" export "$d/missing.yaml" --format ros -o "$d/x"
# Without --image-size: a loud warning, no OpenCV block, and export refuses naming the reason.
expect 0 "WARNING: no --image-size" "$zc" calibrate --observations "$d/obs.csv" -o "$d/nosize.yaml"
expect 1 "image size was unknown" "$zc" export "$d/nosize.yaml" --format opencv -o "$d/x"
cp "$d/sim.ros.yaml" "$d/ros.keep"
expect 1 "/dev/full" "$zc" export "$d/r.yaml" --format ros -o /dev/full
( ulimit -f 0; "$zc" export "$d/r.yaml" --format ros -o "$d/sim.ros.yaml" ) >"$d/out" 2>&1
[ $? -eq 1 ] || { cat "$d/out"; fail "export under a file-size limit did not exit 1"; }
cmp -s "$d/sim.ros.yaml" "$d/ros.keep" || fail "a failed export changed the previous file"

# ---- the real acircles images (OpenCV's asymmetric circle grid, 25 views of 640 x 512)
real="${ZC_SHARED_DIR:-}/data/real/acircles-640x512"
if [ -n "${ZC_SHARED_DIR:-}" ] && [ -f "$real/left01.jpg" ]; then
  expect 0 "acircles" "$zc" target acircles --rows 11 --cols 4 --spacing 20 -o "$d/ac.yaml"
  expect 0 "" "$zc" detect "$real"/left*.jpg --target "$d/ac.yaml" -o "$d/ac.csv"
  expect 0 "converged" "$zc" calibrate --observations "$d/ac.csv" --image-size 640x512 -o "$d/ac.result.yaml"
  grep "OpenCV export" "$d/out" | sed 's/^/cli_export: acircles: /'
  exports "$d/ac.csv" "$d/ac.result.yaml" "$d/acircles"
else
  echo "cli_export: SKIP the real acircles images: \$ZC_SHARED_DIR/data/real/acircles-640x512 not present"
fi

echo "cli_export: all checks passed"
