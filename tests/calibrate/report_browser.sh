#!/usr/bin/env bash
# `zoomcal report` rendered in a real browser: a small generated calibration (simulated
# observations of one setting, a 3 x 2 zoom/focus grid with its table, a synthetic zoom
# sequence) is reported, and headless Chromium loads the page, dumps its DOM and takes a
# screenshot. Checks: the report names every figure it drew, the browser's DOM has that many
# figures each with an SVG, nothing is fetched from outside the file, no console message,
# and the screenshot is not blank (grey-level spread, share of non-white and dark pixels).
# Skips with a message (exit 0) only when Chromium is absent or cannot start here.
# Usage: report_browser.sh ZOOMCAL PNG_STATS [KEEP_DIR]
# PNG_STATS '-': the report's own checks only, no browser (make test's sanitized variant: the
# browser is not the project's code, and the plain variant runs it).
set -uo pipefail
zc=$1
stats=$2
if [ $# -ge 3 ]; then d=$3; rm -rf "$d"; mkdir -p "$d"; else d=$(mktemp -d); trap 'rm -rf "$d"' EXIT; fi
fail() { echo "report_browser: FAIL: $*"; exit 1; }
run() { "$@" >"$d/out" 2>&1 || { cat "$d/out"; fail "'$*' exited $?"; }; }

# One setting: simulated observations (3 images of the paper's 3-plane object) calibrated.
run "$zc" simulate --report none --images 3 --out-dir "$d/sim" --write-observations "$d/obs.csv"
run "$zc" calibrate --observations "$d/obs.csv" --image-size 700x700 -o "$d/result.yaml"
# A zoom lens: 3 zoom x 2 focus settings (fx 1300..11000 px, barrel distortion fading), its table.
awk 'BEGIN { print "zoom,focus,fx,fy,x0,y0,a1,sigma_fx,sigma_a1"
    for (z = 0; z <= 1000; z += 500) for (f = 0; f <= 1000; f += 1000) {
        fx = 1300 * exp(log(11000 / 1300) * z / 1000) * (1 + 0.03 * (f / 1000 - 0.5))
        printf "%d,%d,%.4f,%.4f,322.4,236.8,%.6g,%.4f,%.3g\n", z, f, fx, fx * 1.0004, -2e-3 * (1 - 0.8 * z / 1000), fx * 1e-4, 2e-5 } }' >"$d/grid.csv"
run "$zc" table build --grid "$d/grid.csv" --image-size 640x480 -o "$d/lens.zct"
# A zoom sequence: a 9 x 11 grid of points moving away from (322.4, 236.8) by 8 % per step.
awk 'BEGIN { srand(7); print "image,point,X,Y,Z,x,y"
    for (k = 0; k < 4; k++) for (i = 0; i < 9; i++) for (j = 0; j < 11; j++) {
        s = 1 + 0.08 * k
        printf "zoom_%d.png,%d_%d,%d,%d,0,%.4f,%.4f\n", k, i, j, 20 * j, 20 * i,
            322.4 + s * (j - 5) * 24 + 0.02 * (rand() - 0.5), 236.8 + s * ((i - 4) * 24 + 5) + 0.02 * (rand() - 0.5) } }' >"$d/zoom.csv"
run "$zc" principal-point --observations "$d/zoom.csv" --output "$d/pp.yaml"

run "$zc" report --result "$d/result.yaml" --observations "$d/obs.csv" --grid "$d/grid.csv" --table "$d/lens.zct" \
    --principal-point "$d/pp.yaml" --zoom-observations "$d/zoom.csv" -o "$d/report.html"
cat "$d/out"
n=$(sed -n 's/.*: \([0-9]*\) figures.*/\1/p' "$d/out")
[ -n "$n" ] && [ "$n" -ge 8 ] || fail "the report drew '${n:-?}' figures, expected at least 8"
[ "$(grep -c '<figure class="zc-figure"' "$d/report.html")" -eq "$n" ] || fail "the HTML does not hold $n figures"
# Self-contained: no scripts, no stylesheets or images from elsewhere, no URLs.
if grep -Eiq '<script|<link|<img|<iframe|src=|url\((["'"'"'])?(https?|file):|(xlink:)?href=["'"'"'](https?|file|//)' "$d/report.html"; then
    grep -Eio '.{0,40}(<script|<link|<img|src=|https?:).{0,40}' "$d/report.html" | head -3
    fail "the report refers to outside resources"
fi

if [ "$stats" = - ]; then
    echo "report_browser: the report's checks passed ($n figures); the browser checks run in the plain variant"
    exit 0
fi
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "report_browser: SKIP the browser checks: chromium is not installed (make deps installs it)"
    exit 0
fi
flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run --disable-extensions
       --disable-background-networking --disable-sync --user-data-dir="$d/profile")
timeout 120 "$browser" "${flags[@]}" --dump-dom "file://$d/report.html" >"$d/dom.html" 2>"$d/dom.err"
rc=$?
if [ $rc -ne 0 ] || [ ! -s "$d/dom.html" ]; then
    tail -5 "$d/dom.err"
    echo "report_browser: SKIP the browser checks: chromium cannot start here (exit $rc)"
    exit 0
fi
[ "$(grep -o '<figure class="zc-figure"' "$d/dom.html" | wc -l)" -eq "$n" ] || fail "the browser's DOM does not hold $n figures"
[ "$(grep -o '<svg' "$d/dom.html" | wc -l)" -ge "$n" ] || fail "the browser's DOM has fewer SVGs than figures"
timeout 120 "$browser" "${flags[@]}" --enable-logging=stderr --v=0 --window-size=1100,9000 \
    --screenshot="$d/shot.png" "file://$d/report.html" >"$d/shot.out" 2>"$d/shot.err" || { tail -5 "$d/shot.err"; fail "the screenshot failed"; }
if grep -Ei 'CONSOLE|Uncaught|net::ERR|Failed to load|Not allowed to load' "$d/shot.err" | grep -v 'ERR_INTERNET_DISCONNECTED' >"$d/console"; then
    head -5 "$d/console"
    fail "the browser reported console messages or failed loads"
fi
read -r w h mean sd nonwhite dark < <("$stats" "$d/shot.png") || fail "cannot read the screenshot"
echo "report_browser: screenshot ${w}x${h}, grey mean $mean, sd $sd, non-white $nonwhite, dark $dark"
awk -v sd="$sd" -v nw="$nonwhite" -v dk="$dark" 'BEGIN { exit !(sd > 20 && nw > 0.05 && dk > 0.003) }' ||
    fail "the screenshot looks blank (sd $sd, non-white $nonwhite, dark $dark)"
echo "report_browser: all checks passed ($n figures)"
