#!/usr/bin/env bash
# Size and stack report of a Cortex-M archive; fails on heap/stdio references, any
# .data/.bss, .text above MAX_TEXT_BYTES or a public call's stack above MAX_STACK_BYTES.
# usage: cross-report.sh ARCHIVE LABEL SU_DIR [MAX_TEXT_BYTES] [MAX_STACK_BYTES]
#
# Stack: with gcc's call graphs (-fcallgraph-info=su: SU_DIR/*.ci) the worst stack of every
# public (external) function is the largest sum of frames along any call path from it,
# printed with that path. Where the graph is open: an indirect call counts as the deepest
# function of the caller's file whose address is taken (relocations of the archive: the
# callbacks); calls to functions outside the archive (libm, memcpy, soft-float helpers)
# count 0 and are listed: the whole stack, theirs included, is measured on the target by
# `make qemu-test`. Recursion (also through a pointer) is reported and fails.
# Without .ci files only single frames (-fstack-usage: SU_DIR/*.su) can be reported.
set -euo pipefail
ar=$1; label=$2; sudir=$3; max_text=${4:-0}; max_stack=${5:-0}
echo "== make cross: $label ($ar), arm-none-eabi Cortex-M4F, float"
arm-none-eabi-size -t "$ar" | sed 's/^/   /'
read -r text data bss < <(arm-none-eabi-size -t "$ar" | awk '/\(TOTALS\)/ {print $1, $2, $3}')
echo "   .text $text B, .data $data B, .bss $bss B"
fail=0
shopt -s nullglob
ci_files=("$sudir"/*.ci)
if [ ${#ci_files[@]} -gt 0 ]; then
  echo "   worst stack per public call (bytes, call graph of -fcallgraph-info=su), largest first:"
  # functions whose address is taken (data or MOVW/MOVT relocations): the indirect targets
  taken=$(arm-none-eabi-objdump -r "$ar" | awk '$2 ~ /^R_ARM_(ABS32|THM_MOVW_ABS_NC|THM_MOVT_ABS)$/ {print $3}' | sort -u | tr '\n' ' ')
  report=$(cat "${ci_files[@]}" | awk -v taken="$taken" '
    function field(s, key,   i, rest) {
      i = index(s, key ": \""); if (i == 0) return ""
      rest = substr(s, i + length(key) + 3); return substr(rest, 1, index(rest, "\"") - 1)
    }
    /^node:/ {
      t = field($0, "title"); l = field($0, "label")
      n = split(l, parts, "\\\\n"); name[t] = parts[1]
      if (n >= 3 && parts[3] ~ /bytes/) {
        split(parts[3], b, " "); own[t] = b[1] + 0; defined[t] = 1
        file[t] = substr(parts[2], 1, index(parts[2], ":") - 1)
      }
      else if (t != "__indirect_call") external[t] = 1
      next
    }
    /^edge:/ {
      s = field($0, "sourcename"); d = field($0, "targetname")
      if (!((s SUBSEP d) in seen)) { seen[s, d] = 1; ncallee[s]++; callee[s, ncallee[s]] = d }
      if (d == "__indirect_call") indirect[s] = 1
      next
    }
    # depth(f): own frame plus the deepest callee; best[f] = callee on that path.
    function depth(f,   i, c, dc, m) {
      if (f in memo) return memo[f]
      if (f in active) { recursion = recursion " " name[f]; return 0 }
      if (!(f in defined)) { ext_used[f] = 1; return 0 }
      active[f] = 1; m = 0; best[f] = ""
      for (i = 1; i <= ncallee[f]; i++) {
        c = callee[f, i]; dc = (c == "__indirect_call") ? ind_depth[file[f]] : depth(c)
        if (best[f] == "" || dc > m) { m = dc; best[f] = c }
      }
      delete active[f]; memo[f] = own[f] + m; return memo[f]
    }
    function path(f,   p, g) {
      p = name[f] "(" own[f] ")"
      while (best[f] != "") {
        g = f; f = best[f]
        if (f == "__indirect_call") {
          p = p " > [indirect, deepest candidate: " path(ind_target[file[g]]) "]"; break
        }
        p = p " > " name[f] ((f in defined) ? "(" own[f] ")" : "(ext)")
      }
      return p
    }
    END {
      # callbacks: the deepest functions from which no indirect call can be reached
      for (changed = 1; changed;) {
        changed = 0
        for (f in ncallee) if (!(f in indirect))
          for (i = 1; i <= ncallee[f]; i++)
            if (callee[f, i] in indirect) { indirect[f] = 1; changed = 1; break }
      }
      # an indirect call may reach any function of the archive whose address is taken
      # (counted per caller file: lib passes only file-local callbacks, and one reaching an
      # indirect call again would be recursion through a pointer, reported as unbounded)
      nt = split(taken, tk, " "); for (i = 1; i <= nt; i++) is_taken[tk[i]] = 1
      for (f in defined) if ((name[f] in is_taken) && (f in indirect)) recursion = recursion " " name[f] "(via pointer)"
      for (f in defined) if ((name[f] in is_taken) && !(f in indirect)) {
        d = depth(f)
        if (!(file[f] in ind_depth) || d > ind_depth[file[f]]) { ind_depth[file[f]] = d; ind_target[file[f]] = f }
      }
      worst = 0
      for (f in defined) if (index(f, ":") == 0) {   # public: title without a file prefix
        d = depth(f); if (d > worst) worst = d
        printf "%d\t%s\n", d, path(f)
      }
      ext = ""; for (f in ext_used) ext = ext " " f
      printf "WORST\t%d\n", worst
      printf "EXTERNAL\t%s\n", ext
      printf "RECURSION\t%s\n", recursion
    }')
  echo "$report" | grep -vE '^(WORST|EXTERNAL|RECURSION)' | sort -rn | head -40 |
    awk -F'\t' '{printf "   %6d  %s\n", $1, $2}'
  worst=$(echo "$report" | awk -F'\t' '$1 == "WORST" {print $2}')
  ext=$(echo "$report" | awk -F'\t' '$1 == "EXTERNAL" {print $2}')
  rec=$(echo "$report" | awk -F'\t' '$1 == "RECURSION" {print $2}')
  echo "   worst public call: $worst B (calls outside the archive counted 0:$ext)"
  if [ -n "${rec// /}" ]; then echo "FAIL: $label has recursion:$rec"; fail=1; fi
else
  echo "   stack use per function (bytes, -fstack-usage), largest first:"
  cat "$sudir"/*.su | awk -F'\t' '{n=split($1,a,":"); printf "   %6d  %-8s %s\n", $2, $3, a[n]}' | sort -rn | head -40
  worst=$(cat "$sudir"/*.su | awk -F'\t' 'BEGIN{m=0} {if ($2+0 > m) m=$2+0} END{print m}')
  echo "   worst single frame: $worst B (no call graph: build with -fcallgraph-info=su for call paths)"
fi
dyn=$(cat "$sudir"/*.su | awk -F'\t' '$3 ~ /dynamic/ {n=split($1,a,":"); print a[n]}' | tr '\n' ' ')
if [ -n "$dyn" ]; then echo "FAIL: $label has dynamic stack frames: $dyn"; fail=1; fi
bad=$(arm-none-eabi-nm -u "$ar" | awk '{print $2}' | grep -E '^(malloc|calloc|realloc|free|printf|fprintf|sprintf|snprintf|puts|putchar|fopen|fwrite|_sbrk|_malloc_r|_free_r)$' || true)
if [ -n "$bad" ]; then echo "FAIL: $label references heap/stdio: $bad"; fail=1; fi
if [ "$data" -ne 0 ] || [ "$bss" -ne 0 ]; then echo "FAIL: $label has .data/.bss ($data/$bss B)"; fail=1; fi
if [ "$max_text" -gt 0 ] && [ "$text" -gt "$max_text" ]; then echo "FAIL: $label .text $text B > $max_text B"; fail=1; fi
if [ "$max_stack" -gt 0 ] && [ "$worst" -gt "$max_stack" ]; then echo "FAIL: $label stack $worst B > $max_stack B"; fail=1; fi
echo "   undefined symbols: $(arm-none-eabi-nm -u "$ar" | awk '{print $2}' | sort -u | tr '\n' ' ')"
[ "$max_text" -gt 0 ] && echo "   limits: .text <= $max_text B, stack <= $max_stack B: $([ $fail -eq 0 ] && echo ok || echo FAILED)"
exit $fail
