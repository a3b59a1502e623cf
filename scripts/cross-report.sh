#!/usr/bin/env bash
# Size and stack report of a Cortex-M archive; fails on heap/stdio references or any .data/.bss.
# usage: cross-report.sh ARCHIVE LABEL SU_DIR [MAX_TEXT_BYTES] [MAX_STACK_BYTES]
set -euo pipefail
ar=$1; label=$2; sudir=$3; max_text=${4:-0}; max_stack=${5:-0}
echo "== make cross: $label ($ar), arm-none-eabi Cortex-M4F, float"
arm-none-eabi-size -t "$ar" | sed 's/^/   /'
read -r text data bss < <(arm-none-eabi-size -t "$ar" | awk '/\(TOTALS\)/ {print $1, $2, $3}')
echo "   .text $text B, .data $data B, .bss $bss B"
echo "   stack use per function (bytes, -fstack-usage), largest first:"
cat "$sudir"/*.su | awk -F'\t' '{n=split($1,a,":"); printf "   %6d  %-8s %s\n", $2, $3, a[n]}' | sort -rn | head -40
worst=$(cat "$sudir"/*.su | awk -F'\t' 'BEGIN{m=0} {if ($2+0 > m) m=$2+0} END{print m}')
echo "   worst single frame: $worst B"
fail=0
bad=$(arm-none-eabi-nm -u "$ar" | awk '{print $2}' | grep -E '^(malloc|calloc|realloc|free|printf|fprintf|sprintf|snprintf|puts|putchar|fopen|fwrite|_sbrk)$' || true)
if [ -n "$bad" ]; then echo "FAIL: $label references heap/stdio: $bad"; fail=1; fi
if [ "$data" -ne 0 ] || [ "$bss" -ne 0 ]; then echo "FAIL: $label has .data/.bss ($data/$bss B)"; fail=1; fi
if [ "$max_text" -gt 0 ] && [ "$text" -gt "$max_text" ]; then echo "FAIL: $label .text $text B > $max_text B"; fail=1; fi
if [ "$max_stack" -gt 0 ] && [ "$worst" -gt "$max_stack" ]; then echo "FAIL: $label stack frame $worst B > $max_stack B"; fail=1; fi
echo "   undefined symbols: $(arm-none-eabi-nm -u "$ar" | awk '{print $2}' | sort -u | tr '\n' ' ')"
exit $fail
