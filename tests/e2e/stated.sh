#!/usr/bin/env bash
# Stated expectations and the ports of the CTS Amber ray-tracing scripts (cases/quick/amber_*.json):
#   stated.sh ASBENCH SOURCE_DIR TEST_NAME
# amber_ports_pass: every port passes with its statements checked. amber_mutations_<case>: the
# port with one wrong stated value is an oracle disagreement (exit 1) in every output; with one
# wrong device value (asbench_testing's ASBENCH_TEST_CORRUPT_RECORD) it fails (exit 1).
source "$(dirname "$0")/../asbench_script.sh"

# wrong_expectation IN OUT: the case with its first stated t moved by 0.25.
wrong_expectation() {
  python3 - "$1" "$2" <<'PY'
import json, sys
case = json.load(open(sys.argv[1]))
def first_expect(batches):
    for b in batches:
        if "t" in b.get("expect", {}): return b["expect"]
        for r in b.get("rays", []):
            if "t" in r.get("expect", {}): return r["expect"]
e = first_expect(case["ray_batches"])
e["t"] += 0.25
json.dump(case, open(sys.argv[2], "w"), indent=1)
PY
}

results_verdicts() {  # results.json FILE -> "name verdict" lines
  python3 -c 'import json,sys; [print(c["name"], c["verdict"]) for c in json.load(open(sys.argv[1]))["cases"]]' "$1"
}

case "$name" in
  amber_ports_pass)
    run run "$src"/cases/quick/amber_*.json --tier all --no-baseline --validate --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the Amber ports must pass (exit $rc): $out"
    results="$work/r/latest/results.json"
    n=$(results_verdicts "$results" | grep -c ' passed$')
    [ "$n" -ge 9 ] || fail "expected at least 9 passing Amber ports, got $n: $(results_verdicts "$results")"
    python3 - "$results" <<'PY' || fail "a port checked no statement"
import json, sys
for c in json.load(open(sys.argv[1]))["cases"]:
    checked = sum(b.get("statements_checked", 0) for b in c["batches"])
    if checked == 0:
        sys.exit(f'{c["name"]}: no stated expectation was checked')
PY
    ;;
  amber_mutations_*)
    port="$src/cases/quick/amber_${name#amber_mutations_}.json"
    [ -f "$port" ] || fail "no port $port"
    mkdir -p "$work/cases"
    wrong_expectation "$port" "$work/cases/wrong.json" || fail "cannot mutate $port"
    run run "$work/cases/wrong.json" --tier all --no-baseline --reports "$work/r1" --cache-dir "$work/c"
    [ "$rc" -eq 1 ] || fail "a wrong stated t must exit 1, got $rc: $out"
    grep -q 'oracle_disagreement' <<<"$out" || fail "the console does not say oracle_disagreement: $out"
    folder="$work/r1/latest"
    results_verdicts "$folder/results.json" | grep -q ' oracle_disagreement$' ||
      fail "results.json verdict: $(results_verdicts "$folder/results.json")"
    grep -q '"rule": "E2 oracle disagreement"' "$folder/results.json" || fail "results.json has no E2 mismatch"
    grep -q 'oracle_disagreement' "$folder/summary.md" || fail "summary.md does not name the disagreement"
    grep -q '<error [^>]*type="oracle_disagreement"' "$folder/junit.xml" || fail "junit.xml has no <error> for it"
    grep -q 'oracle_disagreement' "$folder/report.html" || fail "report.html does not name it"
    out=$(ASBENCH_TEST_CORRUPT_RECORD=1 "$ASBENCH_TESTING" run "$port" --tier all --no-baseline \
      --reports "$work/r2" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "a wrong device value must exit 1, got $rc: $out"
    results_verdicts "$work/r2/latest/results.json" | grep -q ' failed$' ||
      fail "a wrong device value must fail the case: $(results_verdicts "$work/r2/latest/results.json")"
    ;;
  *) fail "unknown test $name" ;;
esac
