# Sourced by the shell tests that drive the asbench binary (tests/e2e/e2e.sh,
# tests/robustness/robustness.sh), each called as: SCRIPT ASBENCH SOURCE_DIR TEST_NAME.
# Sets asbench, src, name and a scratch folder $work removed on exit; defines fail and run.
set -uo pipefail
asbench=$1
src=$2
name=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

run() {  # run ARGS... -> sets rc, out (stdout+stderr)
  out=$("$asbench" "$@" 2>&1)
  rc=$?
}
