#!/usr/bin/env bash
# Robustness checks of `asbench run` on the default device (lavapipe here): crashing, hanging and
# out-of-memory cases in worker processes, SIGINT, the quick tier under validation, shards.
#   robustness.sh ASBENCH_TESTING SOURCE_DIR TEST_NAME   (the binary with the test hooks)
# The test hooks (ASBENCH_TEST_*_CASE) act on copies of the smoke case under new names.
source "$(dirname "$0")/../asbench_script.sh"

# copies_of_smoke NAME...: one copy of cases/quick/smoke.json per name, in $work/cases.
copies_of_smoke() {
  mkdir -p "$work/cases"
  for n in "$@"; do
    pycheck "$src/cases/quick/smoke.json" "$work/cases/$n.json" "$n" <<'EOF'
import json, sys
case = json.load(open(sys.argv[1]))
case["name"] = sys.argv[3]
json.dump(case, open(sys.argv[2], "w"), indent=1)
EOF
  done
}

# report_complete DIR: every file of a report folder exists and junit.xml / results.json parse.
report_complete() {
  for f in results.json summary.md junit.xml report.html; do
    [ -s "$1/$f" ] || fail "report file $f missing or empty in $1"
  done
  python3 -c 'import json,sys,xml.dom.minidom as m; json.load(open(sys.argv[1])); m.parse(sys.argv[2])' \
    "$1/results.json" "$1/junit.xml" || fail "a report file does not parse"
}

case "$name" in
  crash_and_hang_are_recorded)
    copies_of_smoke a_passes b_crashes c_hangs d_passes
    # A baseline in which every case passed, so the comparison has something to flag.
    run run "$work/cases" --tier all --no-baseline --reports "$work/r0" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the run without hooks exited $rc: $out"
    run baseline update "$work/r0/latest" --output "$work/baseline.json"
    [ "$rc" -eq 0 ] || fail "baseline update exited $rc: $out"
    # --case-timeout 20: the passing cases finish well inside it on a loaded 2-core machine (their
    # cold pipeline compile took seconds there); the hanging one is killed at it.
    start=$(date +%s)
    out=$(ASBENCH_TEST_CRASH_CASE=b_crashes ASBENCH_TEST_HANG_CASE=c_hangs \
      "$asbench" run "$work/cases" --tier all --baseline "$work/baseline.json" --case-timeout 20 \
      --reports "$work/r" --cache-dir "$work/c" 2>&1)
    rc=$?
    grep -q '^REGRESSION .*b_crashes' <<<"$out" || fail "the crash is not a regression against the baseline: $out"
    grep -q '^REGRESSION .*c_hangs' <<<"$out" || fail "the timeout is not a regression against the baseline: $out"
    grep -q 'a_passes' <<<"$(grep '^REGRESSION' <<<"$out")" && fail "a passing case regressed: $out"
    took=$(( $(date +%s) - start ))
    [ "$rc" -eq 1 ] || fail "a crashed and a timed-out case must exit 1, got $rc: $out"
    report_complete "$work/r/latest"
    check_results "$work/r/latest/results.json" '
check(r["complete"] is True, r["complete"])
check(sorted(by) == ["a_passes", "b_crashes", "c_hangs", "d_passes"], sorted(by))
check(by["a_passes"]["verdict"] == "passed" and by["d_passes"]["verdict"] == "passed")
check(by["a_passes"]["batches"] and by["d_passes"]["builds"], "results of passing cases are not complete")
check(by["b_crashes"]["verdict"] == "crashed", by["b_crashes"])
check("SIGSEGV" in by["b_crashes"]["reason"], by["b_crashes"]["reason"])
check(by["c_hangs"]["verdict"] == "timed_out", by["c_hangs"])
check("timed out" in by["c_hangs"]["reason"] and "SIGKILL" in by["c_hangs"]["reason"], by["c_hangs"]["reason"])
check(19.9 <= by["c_hangs"]["wall_seconds"] < 120, by["c_hangs"]["wall_seconds"])
'
    grep -q 'SIGSEGV' "$work/r/latest/junit.xml" || fail "junit.xml does not carry the crash reason"
    grep -q 'timed out' "$work/r/latest/summary.md" || fail "summary.md does not carry the timeout reason"
    [ "$took" -lt 300 ] || fail "the run took ${took}s: the hanging worker was not killed in time"
    ;;
  out_of_memory_is_named)
    copies_of_smoke a_exhausts_memory b_passes
    # Under ASan the allocator must return null (and new throw) rather than abort.
    out=$(ASBENCH_TEST_OOM_CASE=a_exhausts_memory ASAN_OPTIONS="${ASAN_OPTIONS:-}:allocator_may_return_null=1" \
      "$asbench" run "$work/cases" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "an out-of-memory case must exit 1, got $rc: $out"
    check_results "$work/r/latest/results.json" '
c = by["a_exhausts_memory"]
check(c["verdict"] == "error", c)
check(c["reason"].startswith("out of memory"), c["reason"])
check(by["b_passes"]["verdict"] == "passed", by["b_passes"])
'
    ;;
  interrupt_writes_incomplete_report | terminate_writes_incomplete_report | hangup_writes_incomplete_report)
    signal=INT
    [ "$name" = terminate_writes_incomplete_report ] && signal=TERM
    [ "$name" = hangup_writes_incomplete_report ] && signal=HUP
    copies_of_smoke a_passes b_hangs c_never_starts
    ASBENCH_TEST_HANG_CASE=b_hangs "$asbench" run "$work/cases" --tier all --no-baseline -v \
      --reports "$work/r" --cache-dir "$work/c" >"$work/log" 2>&1 &
    pid=$!
    for _ in $(seq 1 600); do
      grep -q 'start b_hangs' "$work/log" && break
      sleep 0.1
    done
    grep -q 'start b_hangs' "$work/log" || { kill -KILL "$pid"; fail "the hanging case never started: $(cat "$work/log")"; }
    sleep 1
    kill -"$signal" "$pid"
    wait "$pid"
    rc=$?
    [ "$rc" -eq 1 ] || fail "an interrupted run must exit 1, got $rc: $(cat "$work/log")"
    grep -q "interrupted by SIG$signal" "$work/log" || fail "no interruption message: $(cat "$work/log")"
    report_complete "$work/r/latest"
    check_results "$work/r/latest/results.json" '
check(r["complete"] is False, r["complete"])
check(sorted(by) == ["a_passes", "b_hangs"], sorted(by))
check(by["a_passes"]["verdict"] == "passed", by["a_passes"])
check(by["b_hangs"]["verdict"] == "skipped", by["b_hangs"])
check("interrupted by SIG'"$signal"'" in by["b_hangs"]["reason"], by["b_hangs"]["reason"])
'
    grep -q 'run_complete' "$work/r/latest/junit.xml" || fail "junit.xml has no incomplete-run marker"
    ls "$work/r"/*/*.tmp* >/dev/null 2>&1 && fail "temporary files were left behind"
    ;;
  no_isolation_matches_isolation)
    copies_of_smoke a_case b_case
    run run "$work/cases" --tier all --no-baseline --no-isolation --reports "$work/in" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "--no-isolation exited $rc: $out"
    run run "$work/cases" --tier all --no-baseline --reports "$work/iso" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "isolated run exited $rc: $out"
    pycheck "$work/in/latest/results.json" "$work/iso/latest/results.json" <<'EOF' || fail "the two modes disagree"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
check(a["device"] == b["device"], (a["device"], b["device"]))
for x, y in zip(a["cases"], b["cases"]):
    check(x["name"] == y["name"] and x["verdict"] == y["verdict"], (x["name"], x["verdict"], y["verdict"]))
    check([v["rays_checked"] for v in x["batches"]] == [v["rays_checked"] for v in y["batches"]])
    check(x["ledger"]["structures_built"] + x["ledger"]["structures_reused"] ==
          y["ledger"]["structures_built"] + y["ledger"]["structures_reused"])
check(len(a["cases"]) == len(b["cases"]) == 2)
EOF
    ;;
  quick_tier_validates_clean)
    # CI's gate: under the validation layer and against the committed baseline of this device and
    # driver version (lavapipe 25.0.7 in CI), whose expected failures are its known bugs; any other
    # failure or any size change fails. Without one for this driver version: skipped.
    run run "$src/cases" --tier quick --validate --baselines "$src/baselines" \
      --reports "$work/r" --cache-dir "$work/c"
    require_own_baseline "$work/r/latest/results.json"
    [ "$rc" -eq 0 ] || fail "the quick tier under --validate exited $rc: $out"
    check_results "$work/r/latest/results.json" '
check(r["cases"], "no quick case ran")
check("--validate" in r["command_line"], r["command_line"])
noisy = {c["name"]: c["validation_messages"] for c in r["cases"] if c["validation_messages"]}
check(not noisy, noisy)
bad = {c["name"]: c["verdict"] for c in r["cases"] if c["verdict"] not in ("passed", "skipped", "expected_failure")}
check(not bad, bad)
'
    ;;
  shards_merge_to_every_case_once)
    worst=0
    for k in 0 1; do
      run run "$src/cases" --tier quick --no-baseline --shard "$k/2" --reports "$work/shard$k" --cache-dir "$work/c"
      # Whether the cases pass is quick_tier_validates_clean's business; here the split is.
      [ "$rc" -eq 0 ] || [ "$rc" -eq 1 ] || fail "shard $k/2 exited $rc: $out"
      [ "$rc" -gt "$worst" ] && worst=$rc
    done
    run merge "$work/shard0/latest" "$work/shard1/latest" --reports "$work/merged"
    # The merge exits as the whole run would have: 1 when a shard had a case that failed.
    [ "$rc" -eq "$worst" ] || fail "merge exited $rc where its shards' worst was $worst: $out"
    report_complete "$work/merged/latest"
    pycheck "$src/cases" "$work/shard0/latest/results.json" "$work/shard1/latest/results.json" \
      "$work/merged/latest/results.json" <<'EOF' || fail "the merged run does not hold every quick case exactly once"
import json, os, sys
quick = set()
for root, dirs, files in os.walk(sys.argv[1]):
    dirs[:] = [d for d in dirs if d != "scenes"]
    for f in files:
        if f.endswith(".json") and f != "schema.json":
            case = json.load(open(os.path.join(root, f)))
            if case.get("tier", "quick") == "quick":
                quick.add(case["name"])
s0, s1, merged = ([c["name"] for c in json.load(open(p))["cases"]] for p in sys.argv[2:5])
check(s0 and s1, ("a shard is empty", s0, s1))
check(not set(s0) & set(s1), ("shards overlap", set(s0) & set(s1)))
check(len(merged) == len(set(merged)), ("a case appears twice", merged))
check(set(merged) == quick, (sorted(merged), sorted(quick)))
check(merged == sorted(merged), merged)
check(json.load(open(sys.argv[4]))["complete"] is True)
EOF
    ;;
  *)
    fail "unknown test $name"
    ;;
esac
echo "PASS: $name"
