#!/usr/bin/env bash
# End-to-end check of `zoomcal simulate`, `calibrate` and `principal-point` exit codes and
# messages: simulated observations calibrate (exit 0, RESULT.yaml with the statistics),
# bad input exits 1 naming file and line, usage errors exit 2.
set -uo pipefail
zc=$1
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
fail() { echo "cli_calibrate: FAIL: $*"; exit 1; }
expect() { # expect CODE PATTERN CMD...
  local code=$1 pat=$2; shift 2
  "$@" >"$d/out" 2>&1; local rc=$?
  [ "$rc" -eq "$code" ] || { cat "$d/out"; fail "'$*' exited $rc, expected $code"; }
  grep -q -- "$pat" "$d/out" || { cat "$d/out"; fail "'$*' did not print '$pat'"; }
}
expect 0 "wrote" "$zc" simulate --report none --images 4 --out-dir "$d/sim" --write-observations "$d/obs.csv"
expect 0 "converged" "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 -o "$d/r.yaml"
for key in sigma0 rms correlation residuals removed_blunders camera_matrix distortion_coefficients extrinsic_parameters; do
  grep -q "$key" "$d/r.yaml" || fail "RESULT.yaml has no $key"
done
# A non-finite coordinate on line 5.
awk -F, 'NR==5{$6="inf"}1' OFS=, "$d/obs.csv" >"$d/bad.csv"
expect 1 "bad.csv:5" "$zc" calibrate --observations "$d/bad.csv" -o "$d/x.yaml"
# The same point id with two world positions (line 2's point moved on its next appearance).
id=$(awk -F, 'NR==2{print $2}' "$d/obs.csv")
awk -F, -v id="$id" 'NR>2 && $2==id && !done {$5=$5+7; done=1}1' OFS=, "$d/obs.csv" >"$d/ids.csv"
expect 1 "same point id" "$zc" calibrate --observations "$d/ids.csv" -o "$d/x.yaml"
# Not separable: fixing nothing on a single image of one plane.
head -1 "$d/obs.csv" >"$d/plane.csv"
awk -F, '$1=="img1" && $5==0' OFS=, "$d/obs.csv" >>"$d/plane.csv"
expect 1 "do not determine\|does not determine" "$zc" calibrate --observations "$d/plane.csv" --fix a1,a2,a3,p1,p2,p3 -o "$d/x.yaml"
expect 1 "cannot open" "$zc" calibrate --observations "$d/missing.csv" -o "$d/x.yaml"
expect 2 "unknown option" "$zc" calibrate --observations "$d/obs.csv" --bogus -o "$d/x.yaml"
expect 2 "unknown parameter" "$zc" calibrate --observations "$d/obs.csv" --fix q9 -o "$d/x.yaml"
expect 2 "unknown scenario" "$zc" simulate --scenario nope --out-dir "$d/sim"
expect 1 "3 lines\|parallel" "$zc" principal-point --observations "$d/obs.csv" --min-extent 100000
echo "cli_calibrate: all checks passed"
