#!/usr/bin/env bash
# Run every test binary given; print each one's output (cmocka's summary lines included),
# then a one-line verdict per variant. Exit non-zero when any failed.
set -u
build=$1; shift
failed=()
n=0
for t in "$@"; do
  n=$((n + 1))
  echo "== [$build] $t"
  if ! "$t"; then failed+=("$t"); fi
done
if [ ${#failed[@]} -ne 0 ]; then
  echo "== [$build] FAILED ${#failed[@]} of $n: ${failed[*]}"
  exit 1
fi
echo "== [$build] all $n test programs passed"
