# Shared by the command-line checks (cli_calibrate.sh, cli_export.sh, cli_table_export.sh):
# source it with the check's name in $name and the zoomcal binary in $1. Sets zc (absolute
# path), here (this folder), d (a scratch folder removed on exit), and defines
#   fail MESSAGE...            prints "<name>: FAIL: MESSAGE" and exits 1
#   expect CODE PATTERN CMD... CMD must exit CODE and print PATTERN (stdout or stderr)
zc=$(realpath "$1")
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
fail() { echo "$name: FAIL: $*"; exit 1; }
expect() {
  local code=$1 pat=$2; shift 2
  "$@" >"$d/out" 2>&1; local rc=$?
  [ "$rc" -eq "$code" ] || { cat "$d/out"; fail "'$*' exited $rc, expected $code"; }
  grep -q -- "$pat" "$d/out" || { cat "$d/out"; fail "'$*' did not print '$pat'"; }
}
