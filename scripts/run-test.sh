#!/usr/bin/env bash
# run-test.sh BUILD BINARY STAMP: runs one test program, prints its output (cmocka's summary lines
# included) as one block when it ends, and records "exit-status seconds" in STAMP for
# scripts/test-summary.sh. Exits 0 whatever the test did, so that every test runs; the summary
# decides. Each test gets its own TMPDIR, so parallel tests never share scratch files.
set -u
build=$1 bin=$2 stamp=$3
scratch=$(mktemp -d)
log="$scratch/.log"
start=$(date +%s%N)
TMPDIR="$scratch" "$bin" >"$log" 2>&1
rc=$?
secs=$(( ($(date +%s%N) - start) / 1000000 ))
secs=$(printf '%d.%03d' $((secs / 1000)) $((secs % 1000)))
verdict=ok
[ "$rc" -eq 0 ] || verdict="FAILED (exit $rc)"
{ echo "== [$build] $bin"; cat "$log"; echo "== [$build] $bin: $verdict in $secs s"; } >"$scratch/.block"
cat "$scratch/.block"
echo "$rc $secs" >"$stamp"
rm -rf "$scratch"
exit 0
