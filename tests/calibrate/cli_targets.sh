#!/usr/bin/env bash
# End-to-end check of `zoomcal target`, `render`, `detect` and `jitter`: a rendered grid is
# detected within 0.15 px of the renderer's truth (exit 0), bad input exits 1 naming the
# file, usage errors exit 2.
set -uo pipefail
zc=$1
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
run() { # run CODE PATTERN CMD...: exit status CODE and PATTERN in the output, else fail
  local code=$1 pat=$2; shift 2; "$@" >"$d/out" 2>&1; local rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -q -- "$pat" "$d/out"; then
    cat "$d/out"; echo "cli_targets: FAIL: '$*' exited $rc (expected $code, '$pat')"; exit 1; fi
}
run 0 "35 control points" "$zc" target grid --rows 5 --cols 7 --line-width 1.5 -o "$d/T.yaml"
run 2 "unknown target kind" "$zc" target hexagon -o "$d/x.yaml"
run 2 "rows" "$zc" target grid --rows 1 -o "$d/x.yaml"
view=(--target "$d/T.yaml" --image-size 320x240 --f 900 --eye 60,40,700 --look-at 60,40,0 --up 0,1,0 --supersample 2 --blur 0.8 --noise 2)
run 0 "35 of 35" "$zc" render "${view[@]}" --supersample 6 -o "$d/img.png" --truth "$d/truth.csv"
run 2 "--image-size" "$zc" render "${view[@]}" --image-size 320 -o "$d/x.png"
run 0 "--size is deprecated" "$zc" render --target "$d/T.yaml" --size 64x48 --f 90 --eye 60,40,700 --look-at 60,40,0 --up 0,1,0 --supersample 1 -o "$d/alias.png"
mkdir "$d/ov"
run 0 "35 points identified" "$zc" detect "$d/img.png" --target "$d/T.yaml" -o "$d/obs.csv" --overlay "$d/ov"
[ -s "$d/ov/img.png.overlay.png" ] || { echo "cli_targets: FAIL: no overlay"; exit 1; }
grep -v '^#' "$d/obs.csv" | head -1 | grep -q '^image,point,X,Y,Z,x,y,sigma$' || { echo "cli_targets: FAIL: OBS.csv header"; exit 1; }
# The image size travels in OBS.csv (and in the renderer's truth), and "wrote" goes to stderr.
grep -qx '# image_size: 320x240' "$d/obs.csv" || { echo "cli_targets: FAIL: OBS.csv has no image_size"; exit 1; }
grep -qx '# image_size: 320x240' "$d/truth.csv" || { echo "cli_targets: FAIL: truth has no image_size"; exit 1; }
"$zc" detect "$d/img.png" --target "$d/T.yaml" --output "$d/obs2.csv" 2>"$d/err" >"$d/out"
grep -q "wrote $d/obs2.csv" "$d/err" && [ ! -s "$d/out" ] || { echo "cli_targets: FAIL: detect --output / wrote on stderr"; exit 1; }
cmp -s "$d/obs.csv" "$d/obs2.csv" || { echo "cli_targets: FAIL: detect -o and --output differ"; exit 1; }
# every detected point within 0.15 px of its truth: measured 0.02 px per axis, except the
# four crossings around the centre dot, whose windows hold the dot (0.1 px, and their
# reported sigma says so: 0.06 px against 0.003)
worst=$(awk -F, '/^#/||$1=="image"{next} NR==FNR{tx[$2]=$6; ty[$2]=$7; next}
  {dx=$6-tx[$2]; dy=$7-ty[$2]; e=sqrt(dx*dx+dy*dy); if(e>m)m=e} END{print m+0}' "$d/truth.csv" "$d/obs.csv")
awk -v w="$worst" 'BEGIN{exit !(w < 0.15)}' || { echo "cli_targets: FAIL: worst error $worst px"; exit 1; }
echo "cli_targets: worst detection error $worst px"
echo "not an image" >"$d/text.png"
run 1 "text.png: cannot decode" "$zc" detect "$d/text.png" --target "$d/T.yaml" -o "$d/x.csv"
run 1 "missing.png: cannot open" "$zc" detect "$d/missing.png" --target "$d/T.yaml" -o "$d/x.csv"
run 1 "T2.yaml" "$zc" detect "$d/img.png" --target "$d/T2.yaml" -o "$d/x.csv"
run 2 "missing required option --target" "$zc" detect "$d/img.png" -o "$d/x.csv"
for s in 1 2 3 4; do
  run 0 "8-bit" "$zc" render "${view[@]}" --jitter 0.3 --seed $s -o "$d/f$s.png"
done
run 0 "2-frame averaged" "$zc" jitter "$d"/f{1,2,3,4}.png --target "$d/T.yaml" --average 2
# detect -j N: the same OBS.csv and the same messages, in command-line order, for any N; the
# first failing image in that order is the one reported; a progress line only on a terminal
# (forced here with ZC_PROGRESS=1), none in a pipe.
imgs=("$d"/f{1,2,3,4}.png "$d/img.png" "$d/text.png" "$d/f1.png")
for j in 1 3; do
  "$zc" detect "${imgs[@]}" --target "$d/T.yaml" -o "$d/par.csv" --keep-going -j $j 2>"$d/par$j.err" \
    || { cat "$d/par$j.err"; echo "cli_targets: FAIL: detect -j $j"; exit 1; }
  mv "$d/par.csv" "$d/par$j.csv"
done
cmp -s "$d/par1.csv" "$d/par3.csv" || { echo "cli_targets: FAIL: detect -j 1 and -j 3 wrote different OBS.csv"; exit 1; }
cmp -s "$d/par1.err" "$d/par3.err" || { diff "$d/par1.err" "$d/par3.err"; echo "cli_targets: FAIL: detect -j 1 and -j 3 printed differently"; exit 1; }
grep -c "points identified" "$d/par3.err" | grep -qx 6 || { cat "$d/par3.err"; echo "cli_targets: FAIL: detect -j 3 lost an image"; exit 1; }
grep -q $'\r' "$d/par3.err" && { echo "cli_targets: FAIL: a progress line in a pipe"; exit 1; }
run 1 "text.png: cannot decode" "$zc" detect "$d/f1.png" "$d/text.png" "$d/missing.png" "$d/f2.png" --target "$d/T.yaml" -o "$d/x.csv" -j 3
ZC_PROGRESS=1 "$zc" detect "${imgs[@]}" --target "$d/T.yaml" -o "$d/x.csv" --keep-going -j 2 2>"$d/prog.err" >/dev/null
grep -q $'\rzoomcal detect: 7/7 images' "$d/prog.err" || { cat -A "$d/prog.err"; echo "cli_targets: FAIL: no progress line"; exit 1; }
run 2 "option --jobs" "$zc" detect "$d/f1.png" --target "$d/T.yaml" -o "$d/x.csv" -j 0
run 2 "same name" "$zc" detect "$d/f1.png" "$d/ov/../f1.png" --target "$d/T.yaml" -o "$d/x.csv" --overlay "$d/ov"
run 2 "at least 2N" "$zc" jitter "$d"/f{1,2,3}.png --target "$d/T.yaml" --average 2
echo "cli_targets: target, render, detect and jitter behave"
