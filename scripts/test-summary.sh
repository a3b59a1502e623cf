#!/usr/bin/env bash
# test-summary.sh BUILD BINARY...: one verdict line for a variant from the stamps scripts/run-test.sh
# left (BINARY.ran: "exit-status seconds"), with the slowest programs; exit 1 when any failed or
# did not run.
set -u
build=$1; shift
failed=()
times=()
for t in "$@"; do
  if [ ! -f "$t.ran" ]; then failed+=("$t (did not run)"); continue; fi
  read -r rc secs <"$t.ran"
  [ "$rc" = 0 ] || failed+=("$t")
  times+=("$secs $t")
done
slowest=$(printf '%s\n' "${times[@]}" | sort -rn | head -3 | awk '{printf "%s%s %s s", (NR>1?", ":""), $2, $1}')
if [ ${#failed[@]} -ne 0 ]; then
  echo "== [$build] FAILED ${#failed[@]} of $#: ${failed[*]}"
  exit 1
fi
echo "== [$build] all $# test programs passed (slowest: $slowest)"
