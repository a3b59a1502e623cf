#!/usr/bin/env bash
# End-to-end checks of `zoomcal table export` through the real binary: the Unreal lens file
# validated against the JSON Schema of Unreal's fields and checked against `table lookup` by
# Python's json module (ulens_check.py, Debian's python3 with python3-jsonschema), the lensfun
# XML written and refused as documented (liblensfun's own reading is test_table_export), the
# usage errors, and a failed export leaving a previous file byte-identical.
set -uo pipefail
name=cli_table_export
source "$(dirname "$0")/cli_lib.sh"
py=/usr/bin/python3
"$py" -c 'import jsonschema' 2>/dev/null || fail "python3-jsonschema missing (make deps)"

# A simulated zoom lens over 3 zoom x 2 focus settings (the demo's: 640 x 480, barrel
# distortion fading towards tele), with decentring and a principal point off the centre.
cat >"$d/grid.csv" <<'CSV'
zoom,focus,fx,fy,x0,y0,a1,a2,p1,p2
0,0,1280,1280.5,322.4,236.8,-2.0e-3,1e-5,2e-7,-1e-7
0,1000,1320,1320.5,322.6,236.6,-1.9e-3,1e-5,2e-7,-1e-7
500,0,3500,3501,322.0,237.0,-1.2e-3,5e-6,1e-7,0
500,1000,3600,3601,322.1,237.1,-1.1e-3,5e-6,1e-7,0
1000,0,10800,10804,321.5,237.5,-4e-4,0,0,0
1000,1000,11100,11104,321.6,237.6,-4e-4,0,0,0
CSV
expect 0 "bytes" "$zc" table build --grid "$d/grid.csv" --image-size 640x480 --r0 200 -o "$d/lens.zct"

# ---- ulens
expect 0 "wrote" "$zc" table export "$d/lens.zct" --format ulens --sensor-width 6.4 --name "zc test" -o "$d/lens.ulens"
"$py" "$here/ulens_check.py" "$here/ulens.schema.json" "$d/lens.ulens" "$zc" "$d/lens.zct" 200 >"$d/check" 2>&1 ||
  { cat "$d/check"; fail "ulens_check"; }
cat "$d/check"
# The schema can fail: a file with a wrong unit or a missing table does not validate.
sed 's/"Normalized"/"Pixels"/' "$d/lens.ulens" >"$d/bad.ulens"
"$py" "$here/ulens_check.py" "$here/ulens.schema.json" "$d/bad.ulens" "$zc" "$d/lens.zct" 200 >"$d/check" 2>&1 &&
  fail "a ulens with fxFyUnits Pixels passed the schema"
grep -q "does not validate" "$d/check" || { cat "$d/check"; fail "no schema message"; }

# ---- lensfun: refused here (decentring, principal point 3 px off the centre: lensfun's radial
# models centred on the image cannot follow to 0.05 px), written with a looser bound.
cp "$d/lens.ulens" "$d/keep"
expect 1 "lensfun's correction is .* px from zoomcal's model" "$zc" table export "$d/lens.zct" --format lensfun \
  --pixel-pitch 10 -o "$d/lens.ulens"
cmp -s "$d/lens.ulens" "$d/keep" || fail "a refused export replaced the previous file"
ls -a "$d" | grep -q '\.tmp\.' && fail "a refused export left a temporary file"
expect 0 "focal lengths" "$zc" table export "$d/lens.zct" --format lensfun --pixel-pitch 10 --max-residual 0.2 \
  --maker Test --model "Zoom 1" -o "$d/lens.xml"
grep -q '<distortion model="p[a-z0-9]*" focal="12.99' "$d/lens.xml" || fail "no distortion at 12.99 mm"

# ---- usage and input errors
expect 2 "sensor" "$zc" table export "$d/lens.zct" --format lensfun -o "$d/x.xml"
expect 2 "sensor" "$zc" table export "$d/lens.zct" --format ulens -o "$d/x.xml"
expect 2 "not both" "$zc" table export "$d/lens.zct" --format ulens --sensor-width 6 --pixel-pitch 3 -o "$d/x"
expect 2 "ulens or lensfun" "$zc" table export "$d/lens.zct" --format opencv --sensor-width 6 -o "$d/x"
expect 2 "for --format lensfun" "$zc" table export "$d/lens.zct" --format ulens --sensor-width 6 --focus 3 -o "$d/x"
expect 2 "must be > 0" "$zc" table export "$d/lens.zct" --format ulens --sensor-width -6 -o "$d/x"
expect 2 "XML" "$zc" table export "$d/lens.zct" --format lensfun --sensor-width 6 --model "a<b" -o "$d/x"
expect 1 "outside the table's focus axis" "$zc" table export "$d/lens.zct" --format lensfun --pixel-pitch 10 \
  --max-residual 0.2 --focus 2000 -o "$d/x"
expect 1 "no such file\|cannot" "$zc" table export "$d/none.zct" --format ulens --sensor-width 6 -o "$d/x"
expect 0 "bytes" "$zc" table build --grid "$d/grid.csv" -o "$d/nosize.zct"
expect 1 "no image size" "$zc" table export "$d/nosize.zct" --format ulens --sensor-width 6 -o "$d/x"
[ -e "$d/x" ] && fail "a refused export wrote its file"

# ---- zoomcal grid's OpenCV channels and table lookup --format opencv|ros (Debian's python3 with
# python3-opencv, python3-yaml): 2 zoom x 2 focus settings of 3 simulated views each.
"$py" -c 'import cv2, yaml' 2>/dev/null || fail "python3-opencv or python3-yaml missing (make deps)"
echo "file,zoom,focus,iris,frames,timestamp" >"$d/man.csv"
echo "image,point,X,Y,Z,x,y,sigma" >"$d/obs.csv"
k=0
for zf in "0 0 1500" "0 1000 1560" "1000 0 1800" "1000 1000 1870"; do
  set -- $zf
  k=$((k + 1))
  expect 0 "" "$zc" simulate --report none --images 3 --camera "$3,$(awk -v f="$3" 'BEGIN { print f * 1.0004 }'),350.7,348.6" \
    --seed $k --out-dir "$d/sim" --write-observations "$d/o$k.csv"
  awk -F, -v k=$k '!/^#/ && $1 != "image" { $1 = "s" k "_" $1; print }' OFS=, "$d/o$k.csv" >>"$d/obs.csv"
  for i in 1 2 3; do echo "s${k}_img$i,$1,$2,,1,$((1765597513 + k * 10 + i))" >>"$d/man.csv"; done
done
expect 0 "wrote" "$zc" grid --observations "$d/obs.csv" --manifest "$d/man.csv" --image-size 700x700 -o "$d/g.csv"
# -j N: the same GRID.csv for any number of jobs (byte-identical).
expect 0 "wrote" "$zc" grid --observations "$d/obs.csv" --manifest "$d/man.csv" --image-size 700x700 -j 1 -o "$d/g1.csv"
expect 0 "wrote" "$zc" grid --observations "$d/obs.csv" --manifest "$d/man.csv" --image-size 700x700 -j3 -o "$d/g3.csv"
cmp -s "$d/g1.csv" "$d/g3.csv" || fail "grid -j 1 and -j 3 wrote different GRID.csv"
cmp -s "$d/g1.csv" "$d/g.csv" || fail "grid -j 1 and the default -j wrote different GRID.csv"
expect 2 "jobs" "$zc" grid --observations "$d/obs.csv" --manifest "$d/man.csv" -j 0 -o "$d/x.csv"
grep -v "^#" "$d/g.csv" | head -1 | grep -q ",cv_fx,cv_fy,cv_cx,cv_cy,cv_k1,cv_k2,cv_p1,cv_p2,cv_k3,cv_rms$" ||
  fail "GRID.csv has no OpenCV channels"
# The image size travels in GRID.csv (# image_size), so table build needs no --image-size; a
# different one, or a malformed comment, is refused and leaves the previous table alone.
grep -q '^# image_size: 700x700$' "$d/g.csv" || fail "GRID.csv does not record the image size"
expect 0 "bytes" "$zc" table build --grid "$d/g.csv" -o "$d/g.zct"
"$zc" table info "$d/g.zct" | grep -q "image 700 x 700 px" || fail "the table did not take GRID.csv's image size"
cp "$d/g.zct" "$d/keep.zct"
expect 1 "g.csv: image_size 700x700 differs from --image-size 640x480" "$zc" table build --grid "$d/g.csv" \
  --image-size 640x480 -o "$d/g.zct"
sed 's/^# image_size: 700x700$/# image_size: 700y700/' "$d/g.csv" >"$d/badsize.csv"
expect 1 "badsize.csv:1:1: image_size '700y700' is not WIDTHxHEIGHT" "$zc" table build --grid "$d/badsize.csv" \
  -o "$d/g.zct"
cmp -s "$d/g.zct" "$d/keep.zct" || fail "a refused table build replaced the previous table"
# A reader that stops early is not an error (pipefail: make demo's `table info | head`).
"$zc" table info "$d/g.zct" | head -1 >/dev/null || fail "table info | head -1 exited $?"
for zf in "0 1000" "1000 0"; do
  set -- $zf
  "$zc" table lookup "$d/g.zct" --zoom $1 --focus $2 --format opencv >"$d/l.yaml" || fail "lookup --format opencv"
  "$zc" table lookup "$d/g.zct" --zoom $1 --focus $2 --format ros --camera-name zc >"$d/l.ros.yaml" ||
    fail "lookup --format ros"
  "$py" "$here/opencv_lookup_check.py" "$d/obs.csv" "$d/man.csv" "$d/g.csv" $1 $2 "$d/l.yaml" "$d/l.ros.yaml" \
    >"$d/check" 2>&1 || { cat "$d/check"; fail "opencv_lookup_check"; }
  cat "$d/check"
done
# table check reads a GRID.csv with OpenCV's raw terms against the table's pixel-unit ones: at the
# calibrated settings themselves every error is rounding.
expect 0 "cv_k3 " "$zc" table check "$d/g.zct" --grid "$d/g.csv"
awk '$1 ~ /^cv_[kp][0-9]$/ { n++; if ($6 != "0.000%") bad = 1 } END { exit bad || n != 5 }' "$d/out" ||
  fail "table check: an OpenCV term differs at a calibrated setting"
# --json gives OpenCV's model too (converted from the pixel-unit channels): the same K and D as
# --format opencv, between nodes as well.
"$zc" table lookup "$d/g.zct" --zoom 500 --focus 250 --json >"$d/l.json" || fail "lookup --json"
"$zc" table lookup "$d/g.zct" --zoom 500 --focus 250 --format opencv >"$d/l.yaml" || fail "lookup --format opencv"
"$py" - "$d/l.json" "$d/l.yaml" <<'PY' || fail "--json's opencv differs from --format opencv"
import json, sys
import cv2
import numpy as np
j = json.load(open(sys.argv[1]))["opencv"]
fs = cv2.FileStorage(sys.argv[2], cv2.FILE_STORAGE_READ)
K, D = fs.getNode("camera_matrix").mat(), fs.getNode("distortion_coefficients").mat().reshape(-1)
got = np.array([j["fx"], j["fy"], j["cx"], j["cy"]] + j["D"])
want = np.concatenate([[K[0, 0], K[1, 1], K[0, 2], K[1, 2]], D])
rel = np.abs(got - want) / np.maximum(np.abs(want), 1e-300)
print("cli_table_export: --json opencv against --format opencv: max relative difference %.2g" % rel.max())
sys.exit(0 if len(got) == len(want) and rel.max() < 1e-9 else 1)
PY
# The ulens of such a table carries the re-adjusted values as they are.
expect 0 "cv_\* channels" "$zc" table export "$d/g.zct" --format ulens --sensor-width 7 -o "$d/g.ulens"
"$py" "$here/ulens_check.py" "$here/ulens.schema.json" "$d/g.ulens" "$zc" "$d/g.zct" 200 >"$d/check" 2>&1 ||
  { cat "$d/check"; fail "ulens_check (cv channels)"; }
# Without the channels (a table of an older GRID.csv, or grid without an image size): refused,
# naming them; the table still answers plain lookups.
expect 1 "missing cv_fx, cv_fy, cv_cx" "$zc" table lookup "$d/lens.zct" --zoom 0 --focus 0 --format opencv
expect 0 "fx" "$zc" table lookup "$d/lens.zct" --zoom 0 --focus 0
expect 2 "opencv or ros" "$zc" table lookup "$d/g.zct" --zoom 0 --focus 0 --format mrcal
expect 2 "exclude" "$zc" table lookup "$d/g.zct" --zoom 0 --focus 0 --format ros --json
echo "cli_table_export: ok"
