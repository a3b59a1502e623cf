#!/usr/bin/env bash
# Runs the README's shell examples as written: every ```sh block, in order, in one scratch folder,
# with the built tools first on PATH. A block whose first line is "# needs hardware" (a camera, a
# lens controller, GPIO) is only checked for syntax. Fails, naming the block and its first line,
# when any command of a block fails.
# usage: run_readme.sh README.md BUILD_DIR
set -euo pipefail
readme=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
build=$(cd "$2" && pwd)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
awk -v dir="$scratch" '
  /^```sh[[:space:]]*$/ { n++; f = sprintf("%s/block_%02d.sh", dir, n); inblock = 1; start[n] = NR; next }
  /^```/ && inblock { inblock = 0; close(f); next }
  inblock { print > f }
' "$readme"
ran=0 checked=0
for b in "$scratch"/block_*.sh; do
  [ -e "$b" ] || { echo "run_readme: no \`\`\`sh blocks in $readme"; exit 1; }
  first=$(head -1 "$b")
  if ! bash -n "$b"; then echo "run_readme: $(basename "$b") ($first): syntax error"; exit 1; fi
  if [ "$first" = "# needs hardware" ]; then checked=$((checked + 1)); continue; fi
  if ! (cd "$scratch" && PATH="$build/bin:$PATH" bash -euo pipefail "$b" > "$b.log" 2>&1); then
    echo "run_readme: $(basename "$b") (starting '$first') failed; its output:"
    tail -30 "$b.log"
    exit 1
  fi
  ran=$((ran + 1))
done
echo "run_readme: $ran README blocks ran as written, $checked hardware blocks syntax-checked"
