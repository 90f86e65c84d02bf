#!/usr/bin/env bash
# End-to-end checks of `asbench fuzz` on the default device (lavapipe here).
#   fuzz_e2e.sh ASBENCH SOURCE_DIR TEST_NAME   (ASBENCH_TESTING: the binary with the test hooks)
source "$(dirname "$0")/../asbench_script.sh"

# finding_check FUZZ_JSON PYTHON_EXPRESSION MESSAGE: the expression over `j` (fuzz.json) holds.
json_check() {
  python3 - "$1" "$2" <<'PY' || fail "$3: $(head -c 3000 "$1")"
import json, sys
j = json.load(open(sys.argv[1]))
sys.exit(0 if eval(sys.argv[2]) else 1)
PY
}

case "$name" in
  bad_options_are_rejected)
    for bad in "--seconds nan" "--seconds 0" "--max-rays 0" "--aabb-weight 1.5" "--cases 0" "--batch 0"; do
      # shellcheck disable=SC2086
      run fuzz $bad --out "$work/o"
      [ "$rc" -eq 2 ] || fail "fuzz $bad must exit 2, got $rc: $out"
      grep -q -- "${bad%% *}" <<<"$out" || fail "fuzz $bad: the message does not name the option: $out"
    done
    [ ! -e "$work/o" ] || fail "an output folder was made for bad options"
    ;;
  corrupted_instance_is_shrunk)
    # The test binary shifts instance 0 on the device side only: the fuzzer must find it and
    # shrink it to one instance, one primitive and one ray, and the reproducer passes unshifted.
    out=$(ASBENCH_TEST_CORRUPT_INSTANCE=1 "$ASBENCH_TESTING" fuzz --seed 1 --cases 4 --no-baseline \
      --out "$work/o" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "a corrupted instance must give a new finding (exit 1), got $rc: $out"
    json_check "$work/o/fuzz.json" 'j["cases_run"] == 4 and len(j["findings"]) >= 1' "no finding"
    json_check "$work/o/fuzz.json" \
      'all(f["after"]["instances"] == 1 and f["after"]["primitives"] == 1 and f["after"]["rays"] == 1 and f["reproduced"] for f in j["findings"])' \
      "a finding is not shrunk to one instance, one primitive and one ray"
    file=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["findings"][0]["file"])' "$work/o/fuzz.json")
    grep -q '"name": "fuzz.seed_' "$work/o/$file" || fail "the reproducer is not named by its seed"
    run validate "$work/o/$file"
    [ "$rc" -eq 0 ] || fail "the reproducer does not load: $out"
    run run "$work/o/$file" --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the reproducer must pass on the device without the corruption, exit $rc: $out"
    for f in results.json report.html fuzz.md; do [ -s "$work/o/$f" ] || fail "no $f"; done
    ;;
  same_seed_same_findings)
    for k in 1 2; do
      ASBENCH_TEST_CORRUPT_INSTANCE=1 "$ASBENCH_TESTING" fuzz --seed 11 --cases 6 --no-baseline \
        --out "$work/o$k" --cache-dir "$work/c" >"$work/log$k" 2>&1
    done
    diff -r "$work/o1/findings" "$work/o2/findings" || fail "the same seed gave different reproducers"
    strip='[(f["signature"], f["seed"], f["after"], f["before"], f["candidates_judged"], f["occurrences"]) for f in json.load(open(p))["findings"]]'
    python3 -c "import json,sys; a,b=[$strip for p in sys.argv[1:]]; sys.exit(0 if a == b and a else 1)" \
      "$work/o1/fuzz.json" "$work/o2/fuzz.json" || fail "the same seed gave different findings: $(cat "$work/log1" "$work/log2")"
    ;;
  update_after_serialization_validates)
    # A serialized BLAS that is then updated: the update must start from a structure that a build
    # with ALLOW_UPDATE made, not from the deserialized copy (VUID-...-pInfos-03667).
    run run "$src/tests/fuzz/cases/update_after_serialization.json" --validate --no-baseline \
      --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -le 1 ] || fail "run --validate exited $rc: $out"
    check_results "$work/r/latest/results.json" '
c = by["fuzz.update_after_serialization"]
check(not c["validation_messages"], c["validation_messages"][:1])
ops = [b["operation"] for b in c["builds"] if b["structure"] == "quad"]
check("serialize" in ops and "update" in ops, ops)
check(any(b["batch"].endswith("@quad#update1") and b["rays_checked"] > 0 for b in c["batches"]),
      [b["batch"] for b in c["batches"]])
'
    ;;
  validate_fifty_seeds | validate_ten_seeds)
    # Every generated case is valid usage: seeds 1 to 50 (or 10) under the validation layer, with
    # 16 shrink candidates per finding (cases too), and no message.
    n=50
    [ "$name" = validate_ten_seeds ] && n=10
    run fuzz --seed 1 --cases "$n" --validate --no-baseline --max-shrink-candidates 16 --out "$work/o" \
      --cache-dir "$work/c"
    [ "$rc" -le 1 ] || fail "fuzz --validate exited $rc: $out"
    json_check "$work/o/fuzz.json" "j['cases_run'] == $n and j['cases_with_validation_messages'] == 0" \
      "a generated case made the validation layer speak"
    ;;
  *) fail "unknown test $name" ;;
esac
exit 0
