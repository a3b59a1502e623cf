#!/usr/bin/env bash
# make demo: the main job of zoomcal on built-in data, end to end, on a simulated zoom lens
# whose true intrinsics at every motor setting are known:
#   render captures -> detect -> principal point by zooming -> calibrate every zoom/focus
#   setting -> build the table -> look it up between the settings, against the truth.
set -euo pipefail
B=${BUILD:-build}
Z="$B/bin/zoomcal"
OUT="$B/demo"
RUN="$OUT/run"
rm -rf "$RUN"
mkdir -p "$RUN/captures"
q() { "$@" > "$RUN/log.txt" 2>&1 || { cat "$RUN/log.txt"; exit 1; }; }

# The simulated lens (640 x 480): fx from 1300 px (zoom 0) to 11000 px (zoom 1000), 3 % focus
# breathing over focus 0..1000, fy/fx = 1.0004, barrel distortion fading towards tele, and a
# principal point that does not move.
W=640 H=480 PX=322.4 PY=236.8
fx_of() { awk -v z="$1" -v f="$2" 'BEGIN { printf "%.6f", 1300 * exp(log(11000 / 1300) * z / 1000) * (1 + 0.03 * (f / 1000 - 0.5)) }'; }
a1_of() { awk -v z="$1" 'BEGIN { printf "%.6g", -2e-3 * (1 - 0.8 * z / 1000) }'; }
render() { # zoom focus eye_x eye_y eye_z file
    local fx; fx=$(fx_of "$1" "$2")
    q "$Z" render --target "$RUN/grid.yaml" -o "$6" --image-size ${W}x${H} \
        --f "$fx,$(awk -v f="$fx" 'BEGIN { printf "%.6f", f * 1.0004 }')" --pp $PX,$PY \
        --radial "$(a1_of "$1"),0,0" --eye "$3,$4,$5" --look-at 100,80,0 --up 0,1,0 \
        --blur 0.8 --noise 2 --seed $RANDOM
}

echo "== 1. the camera model (lib/): project, distort, undistort"
"$B/demo/model_demo" | tail -3

echo
echo "== 2. the target: a flat line grid with a centre dot (paper section 6.1.2), 11 x 9 crossings, 20 mm"
q "$Z" target grid --rows 9 --cols 11 --spacing 20 -o "$RUN/grid.yaml"
cat "$RUN/log.txt"

echo
echo "== 3. principal point by zooming (section 6.1): the target still, zoom 0..300, 4 captures"
for z in 0 100 200 300; do render $z 500 160 60 1262 "$RUN/zoom_$z.png"; done
q "$Z" detect "$RUN"/zoom_*.png --target "$RUN/grid.yaml" -o "$RUN/zoom.csv"
"$Z" principal-point --observations "$RUN/zoom.csv" --output "$RUN/pp.yaml" | sed -n 1,3p
X0=$(awk '/^x0:/ { print $2 }' "$RUN/pp.yaml")
Y0=$(awk '/^y0:/ { print $2 }' "$RUN/pp.yaml")
echo "   truth: x0 = $PX, y0 = $PY"

echo
echo "== 4. captures over the zoom x focus grid: 4 zoom x 2 focus settings, 3 views each, with a manifest"
manifest="$RUN/captures/captures.csv"
echo "file,zoom,focus,iris,frames,timestamp" > "$manifest"
n=0
for z in 0 333 667 1000; do
    for f in 0 1000; do
        # The target fills about 2/3 of the width: camera distance proportional to fx.
        d=$(awk -v fx="$(fx_of $z $f)" 'BEGIN { printf "%.1f", fx * 200 / 420 }')
        for v in "0.45 0.05" "-0.35 0.3" "0.05 -0.45"; do
            set -- $v
            eye=$(awk -v d="$d" -v a="$1" -v b="$2" 'BEGIN { n = sqrt(1 + a*a + b*b); printf "%.1f %.1f %.1f", 100 + d*a/n, 80 + d*b/n, d/n }')
            n=$((n + 1))
            file=$(printf "capture_%04d.png" $n)
            render $z $f $eye "$RUN/captures/$file"
            echo "$file,$z,$f,,1,$((1765597513 + n))" >> "$manifest"
        done
    done
done
q "$Z" detect "$RUN"/captures/capture_*.png --target "$RUN/grid.yaml" -o "$RUN/obs.csv"
tail -1 "$RUN/log.txt"

echo
echo "== 5. calibration of every setting (section 3, multi-image adjustment), principal point fixed from step 3"
"$Z" grid --observations "$RUN/obs.csv" --manifest "$manifest" --principal-point "$RUN/pp.yaml" \
    -o "$RUN/grid.csv"
echo "   truth fx at the settings:"
for z in 0 333 667 1000; do printf "   zoom %-5s focus 0: %9.2f   focus 1000: %9.2f\n" $z "$(fx_of $z 0)" "$(fx_of $z 1000)"; done

echo
echo "== 6. the zoom/focus table (tables/FORMAT.md), and its C source for the firmware"
q "$Z" table build --grid "$RUN/grid.csv" --image-size ${W}x${H} -o "$RUN/lens.zct" --emit-c "$RUN/lens.c"
"$Z" table info "$RUN/lens.zct" | sed -n "1,/^zc_table_lookup takes/p" # sed reads it all (no SIGPIPE under pipefail)

echo
echo "== 7. lookups between the calibrated settings (lib's bicubic Hermite patch), against the truth"
printf "   %-6s %-6s %12s %12s %10s\n" zoom focus "fx table" "fx truth" "error"
for zf in "167 500" "500 250" "833 750" "100 900"; do
    set -- $zf
    got=$("$Z" table lookup "$RUN/lens.zct" --zoom $1 --focus $2 | awk '$1 == "fx" { print $2 }')
    truth=$(fx_of $1 $2)
    awk -v z=$1 -v f=$2 -v g="$got" -v t="$truth" 'BEGIN { printf "   %-6s %-6s %12.2f %12.2f %9.3f%%\n", z, f, g, t, 100 * (g - t) / t }'
done

echo
echo "== 8. the report in the browser: the lens (grid, table, principal point) and one setting (zoom 0,"
echo "   focus 0, its 3 views) calibrated alone with full statistics"
awk -F, '/^#/ || $1 == "image" || $1 ~ /capture_000[123][.]png$/' "$RUN/obs.csv" > "$RUN/setting.csv"
q "$Z" calibrate --observations "$RUN/setting.csv" --image-size ${W}x${H} -o "$RUN/result.yaml"
"$Z" report --result "$RUN/result.yaml" --observations "$RUN/setting.csv" --grid "$RUN/grid.csv" \
    --table "$RUN/lens.zct" --principal-point "$RUN/pp.yaml" --zoom-observations "$RUN/zoom.csv" \
    --title "zoomcal demo: a simulated 640 x 480 zoom lens" -o "$RUN/report.html" | sed 's/^/   /'
echo
echo "demo: done; every file is in $RUN (captures, observations, GRID.csv, lens.zct, lens.c)"
echo "demo: the report: $RUN/report.html"
