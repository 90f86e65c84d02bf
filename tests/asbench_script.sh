# Sourced by the shell tests that drive the asbench binary (tests/e2e/e2e.sh,
# tests/robustness/robustness.sh), each called as: SCRIPT ASBENCH SOURCE_DIR TEST_NAME.
# Sets asbench, src, name and a scratch folder $work removed on exit; defines fail, run and pycheck.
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

# pycheck ARGS... <<'EOF_PY': python3 on the program from stdin (sys.argv[1:] = ARGS), with
# check(ok, *why): a failed check exits 1 with its reasons. Unlike Python's assert, it is not
# removed by PYTHONOPTIMIZE or -O.
pycheck() {
  local program
  program=$(cat)
  python3 -c "import sys
def check(ok, *why):
    if not ok:
        sys.exit('check failed: ' + ' '.join(repr(w) for w in why))
$program" "$@"
}

# check_results FILE PYTHON: runs PYTHON (pycheck's check() at hand) with `r` the parsed
# results.json FILE and `by` its cases by name; fails the test with PYTHON when a check fails.
check_results() {
  pycheck "$1" "$2" <<'EOF_PY' || fail "results check failed: $2"
import json
r = json.load(open(sys.argv[1]))
by = {c["name"]: c for c in r["cases"]}
exec(sys.argv[2])
EOF_PY
}

# require_own_baseline RESULTS: exits 77 (ctest SKIP) unless baselines/ in the source holds the
# baseline of the run's own device and driver version (its baseline_key). Exact structure sizes
# and known driver bugs are judged only against the baseline of the same driver version: another
# lavapipe's sizes differ without being wrong.
require_own_baseline() {
  local key
  key=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["device"]["baseline_key"])' "$1") ||
    fail "no device baseline_key in $1"
  [ -f "$src/baselines/$key.json" ] && return 0
  echo "SKIP: no committed baseline for this device and driver ($key): its sizes and known bugs are not judged against another version's"
  exit 77
}
