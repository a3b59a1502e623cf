#!/usr/bin/env bash
# End-to-end check of `zoomcal simulate`, `calibrate` and `principal-point` exit codes and
# messages: simulated observations calibrate (exit 0, RESULT.yaml with the statistics),
# bad input exits 1 naming file and line, usage errors exit 2.
set -uo pipefail
name=cli_calibrate
source "$(dirname "$0")/cli_lib.sh"
expect 0 "wrote" "$zc" simulate --report none --images 4 --out-dir "$d/sim" --write-observations "$d/obs.csv"
expect 0 "converged" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 -o "$d/r.yaml"
for key in sigma0 rms correlation residuals removed_blunders camera_matrix distortion_coefficients extrinsic_parameters; do
  grep -q "$key" "$d/r.yaml" || fail "RESULT.yaml has no $key"
done
# A non-finite coordinate on line 5.
awk -F, 'NR==5{$6="inf"}1' OFS=, "$d/obs.csv" >"$d/bad.csv"
expect 1 "bad.csv:5" "$zc" calibrate --observations "$d/bad.csv" -o "$d/x.yaml"
# The same point id with two world positions (line 2's point moved on its next appearance).
first=$(grep -n -v '^#' "$d/obs.csv" | sed -n 2p | cut -d: -f1) # the first data line
id=$(awk -F, -v n="$first" 'NR==n{print $2}' "$d/obs.csv")
awk -F, -v id="$id" -v n="$first" 'NR>n && $2==id && !done {$5=$5+7; done=1}1' OFS=, "$d/obs.csv" >"$d/ids.csv"
expect 1 "same point id" "$zc" calibrate --observations "$d/ids.csv" -o "$d/x.yaml"
# Not separable: fixing nothing on a single image of one plane.
grep -v '^#' "$d/obs.csv" | head -1 >"$d/plane.csv"
awk -F, '$1=="img1" && $5==0' OFS=, "$d/obs.csv" >>"$d/plane.csv"
expect 1 "do not determine\|does not determine" "$zc" calibrate --observations "$d/plane.csv" --fix a1,a2,a3,p1,p2,p3 -o "$d/x.yaml"
expect 1 "cannot open" "$zc" calibrate --observations "$d/missing.csv" -o "$d/x.yaml"
expect 2 "unknown option" "$zc" calibrate --observations "$d/obs.csv" --bogus -o "$d/x.yaml"
expect 2 "unknown parameter" "$zc" calibrate --observations "$d/obs.csv" --fix q9 -o "$d/x.yaml"
expect 2 "unknown scenario" "$zc" simulate --scenario nope --out-dir "$d/sim"
expect 1 "3 lines\|parallel" "$zc" principal-point --observations "$d/obs.csv" --min-extent 100000
# Write failures (disk full, file-size limit) of every output: exit 1 naming the file, and a
# previous output left byte-identical (outputs go through io/output_file.h: temp + rename).
expect 0 "control points" "$zc" target grid --rows 5 --cols 6 --spacing 20 -o "$d/t.yaml"
expect 1 "/dev/full" "$zc" target grid --rows 5 --cols 6 -o /dev/full
expect 0 "in view" "$zc" render --target "$d/t.yaml" -o "$d/v.png" --truth "$d/truth.csv" --size 320x240 \
  --f 400 --eye 40,50,300 --look-at 50,40,0 --up 0,1,0 --blur 0.8 --supersample 2
expect 1 "/dev/full" "$zc" render --target "$d/t.yaml" -o "$d/v2.png" --truth /dev/full --size 320x240 \
  --f 400 --eye 40,50,300 --look-at 50,40,0 --up 0,1,0 --supersample 1
[ ! -e "$d/v2.png" ] || fail "render left its image although --truth failed"
expect 1 "/dev/full" "$zc" detect "$d/v.png" --target "$d/t.yaml" -o /dev/full
expect 0 "observations" "$zc" detect "$d/v.png" --target "$d/t.yaml" -o "$d/det.csv"
[ "$(grep -c '^v.png\|/v.png' "$d/det.csv")" -eq 30 ] || { cat "$d/det.csv"; fail "detect did not find the 30 crossings"; }
expect 1 "/dev/full" "$zc" principal-point --observations "$d/obs.csv" --output /dev/full
cp "$d/t.yaml" "$d/t.keep"; cp "$d/det.csv" "$d/det.keep"; cp "$d/v.png" "$d/v.keep"
# ulimit -f counts 1024-byte blocks in bash: 1 KB is below each of these outputs (a 30-point
# target YAML ~1.5 KB, the OBS.csv ~3 KB, the PNG ~20 KB).
limited() { ( ulimit -f 1; "$@" ); }
expect 1 "t.yaml" limited "$zc" target grid --rows 5 --cols 7 -o "$d/t.yaml"
expect 1 "det.csv" limited "$zc" detect "$d/v.png" --target "$d/t.keep" -o "$d/det.csv"
expect 1 "v.png" limited "$zc" render --target "$d/t.keep" -o "$d/v.png" --size 320x240 --f 400 \
  --eye 40,50,300 --look-at 50,40,0 --up 0,1,0 --supersample 1
cmp -s "$d/t.yaml" "$d/t.keep" || fail "target changed TARGET.yaml on a failed write"
cmp -s "$d/det.csv" "$d/det.keep" || fail "detect changed OBS.csv on a failed write"
cmp -s "$d/v.png" "$d/v.keep" || fail "render changed the image on a failed write"
ls -a "$d" | grep -q '\.tmp\.' && fail "a temporary file was left behind"
# Bounded inputs and messages that say what is wrong (io/limits.h, io/csv.h).
expect 1 "is a directory" "$zc" calibrate --observations "$d" -o "$d/x.yaml"
expect 1 "binary data (a NUL byte at offset 0)" "$zc" calibrate --observations /dev/zero -o "$d/x.yaml"
expect 1 "raise it with --max-input-bytes" "$zc" calibrate --observations "$d/obs.csv" --max-input-bytes 100 -o "$d/x.yaml"
expect 1 "raise it with --max-records" "$zc" calibrate --observations "$d/obs.csv" --max-records 10 -o "$d/x.yaml"
expect 2 "not a positive integer" "$zc" calibrate --observations "$d/obs.csv" --max-records -3 -o "$d/x.yaml"
printf 'image,point,X,Y,Z,x,y,sigma\nimg,p,0,0,0,1,2,1e300\n' >"$d/s.csv"
expect 1 "s.csv:2:17: column 'sigma': '1e300' px gives no finite positive weight" "$zc" calibrate --observations "$d/s.csv" -o "$d/x.yaml"
echo "cli_calibrate: all checks passed"
