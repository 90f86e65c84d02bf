#!/usr/bin/env bash
# End-to-end checks of the asbench binary on the default device (lavapipe here).
#   e2e.sh ASBENCH SOURCE_DIR TEST_NAME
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

case "$name" in
  devices)
    run devices
    [ "$rc" -eq 0 ] || fail "devices exited $rc: $out"
    grep -q 'acceleration structure: yes, ray tracing pipeline: yes' <<<"$out" || fail "no ray-tracing device listed: $out"
    grep -q 'timestamp period' <<<"$out" || fail "no timestamp properties: $out"
    ;;
  smoke_passes)
    run run "$src/cases/quick/smoke.json" --tier all --no-baseline --validate --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "smoke run exited $rc: $out"
    results="$work/r/latest/results.json"
    [ -f "$results" ] || fail "no $results"
    grep -q '"verdict": "passed"' "$results" || fail "smoke did not pass: $(head -c 2000 "$results")"
    grep -q '"driver_name": "llvmpipe"' "$results" || fail "no device identity in results"
    grep -q '"tlas_build\|"operation": "build"' "$results" || fail "no build records"
    ;;
  smoke_corrupted_fails)
    run run "$src/cases/quick/smoke.json" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c" \
      --test-corrupt-instance-transform
    [ "$rc" -eq 1 ] || fail "a corrupted instance transform must fail the case (exit 1), got $rc: $out"
    results="$work/r/latest/results.json"
    grep -q '"verdict": "failed"' "$results" || fail "verdict is not failed"
    grep -q '"reproduce"' "$results" || fail "no per-ray diff with a reproducer in results.json"
    ;;
  bad_case_is_rejected)
    mkdir -p "$work/cases"
    printf '{\n  "name": "bad",\n  "geometries": [{"name": "g", "positions": [[0,0,0],[1,0,0],[0,1,0]]}],\n  "tlas": {"instances": [{"blas": "g", "mask": 300}]}\n}\n' >"$work/cases/bad.json"
    run run "$work/cases/bad.json" --tier all --no-baseline --reports "$work/r"
    [ "$rc" -eq 2 ] || fail "bad input must exit 2, got $rc: $out"
    grep -q 'bad.json:4:[0-9]*: .*/tlas/instances/0/mask' <<<"$out" || fail "no file:line:column and pointer: $out"
    [ ! -e "$work/r" ] || fail "a report was written for bad input"
    ;;
  missing_case_file)
    run validate "$work/nope.json"
    [ "$rc" -eq 2 ] || fail "a missing file must exit 2, got $rc"
    grep -q 'nope.json' <<<"$out" || fail "the message does not name the file: $out"
    ;;
  *)
    fail "unknown test $name"
    ;;
esac
echo "PASS: $name"
