#!/usr/bin/env bash
# Faults around a run, and what each must leave: a parent killed with SIGKILL at random moments,
# two runs at once into one reports folder, a damaged baseline and an unusable reports folder.
#   faults.sh ASBENCH SOURCE_DIR TEST_NAME
# Each trial checks the run's folder as a user would read it afterwards (`asbench merge` finishes
# a killed run's journal into a report).
source "$(dirname "$0")/../asbench_script.sh"

# copies_of_smoke NAME...: one copy of cases/quick/smoke.json per name, in $work/cases.
copies_of_smoke() {
  mkdir -p "$work/cases"
  for n in "$@"; do
    python3 -c 'import json, sys; c = json.load(open(sys.argv[1])); c["name"] = sys.argv[3]; json.dump(c, open(sys.argv[2], "w"))' \
      "$src/cases/quick/smoke.json" "$work/cases/$n.json" "$n"
  done
}

# finished_names LOG: the cases the progress lines say finished ("[k/N] passed NAME (...)").
finished_names() {
  sed -n 's/^\[[0-9]*\/[0-9]*\] [a-z_]* \([^ ]*\) (.*/\1/p' "$1" | sort
}

case "$name" in
  parent_kill_leaves_readable_run)
    # 20 trials: the parent is killed with SIGKILL at a random moment of a six-case run. Each time
    # `latest` names the killed run, and its folder reads back (merge) as an incomplete run holding
    # every case the progress lines said had finished, and at most the one being journaled.
    copies_of_smoke c1 c2 c3 c4 c5 c6
    run run "$work/cases" --tier all --no-baseline --reports "$work/warm" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the warm-up run exited $rc: $out"
    RANDOM=11
    for trial in $(seq 1 20); do
      reports="$work/r$trial"
      "$asbench" run "$work/cases" --tier all --no-baseline --reports "$reports" --cache-dir "$work/c" \
        >"$work/log$trial" 2>&1 &
      pid=$!
      sleep "$(( RANDOM % 30 / 10 )).$(( RANDOM % 10 ))"
      kill -KILL "$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      [ -L "$reports/latest" ] || { [ ! -e "$reports" ] && continue; fail "trial $trial: no latest link in $reports"; }
      run merge "$reports/latest" --reports "$work/m$trial"
      [ "$rc" -le 1 ] || fail "trial $trial: the killed run does not read back (exit $rc): $out"
      finished=$(finished_names "$work/log$trial")
      pycheck "$work/m$trial/latest/results.json" "$reports/latest" $finished <<'EOF_PY' || fail "trial $trial: $(cat "$work/log$trial")"
import json, os, sys
merged = json.load(open(sys.argv[1]))
finished = set(sys.argv[3:])
names = [c["name"] for c in merged["cases"]]
check(len(names) == len(set(names)), ("a case twice", names))
check(finished <= set(names), ("finished cases lost", sorted(finished - set(names))))
check(len(names) <= len(finished) + 1, ("cases that never finished", names, sorted(finished)))
if len(names) < 6:
    check(merged["complete"] is False, "an unfinished run reads as complete")
os.path.isdir(sys.argv[2]) or sys.exit("latest names no folder")
EOF_PY
    done
    ;;
  concurrent_runs_keep_both_reports)
    # 20 trials of two runs started together into one reports folder: two folders, two run ids,
    # both complete, both with the case.
    copies_of_smoke only
    run run "$work/cases" --tier all --no-baseline --reports "$work/warm" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the warm-up run exited $rc: $out"
    for trial in $(seq 1 20); do
      reports="$work/r$trial"
      "$asbench" run "$work/cases" --tier all --no-baseline --reports "$reports" --cache-dir "$work/c" -q >"$work/a$trial" 2>&1 &
      a=$!
      "$asbench" run "$work/cases" --tier all --no-baseline --reports "$reports" --cache-dir "$work/c" -q >"$work/b$trial" 2>&1 &
      b=$!
      wait "$a"; rc_a=$?
      wait "$b"; rc_b=$?
      [ "$rc_a" -eq 0 ] && [ "$rc_b" -eq 0 ] || fail "trial $trial: exits $rc_a and $rc_b: $(cat "$work/a$trial" "$work/b$trial")"
      pycheck "$reports" <<'EOF_PY' || fail "trial $trial: a report was lost"
import json, os, sys
folders = [f for f in os.listdir(sys.argv[1]) if f != "latest"]
check(len(folders) == 2, folders)
ids = set()
for f in folders:
    r = json.load(open(os.path.join(sys.argv[1], f, "results.json")))
    check(r["complete"] is True and [c["name"] for c in r["cases"]] == ["only"], (f, r["complete"]))
    ids.add(r["run_id"])
check(len(ids) == 2, ids)
EOF_PY
    done
    ;;
  damaged_baseline_fails_fast)
    # Each damaged baseline is refused before any case runs: exit 2, the path named, no run folder.
    copies_of_smoke only
    run run "$work/cases" --tier all --no-baseline --reports "$work/r0" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the first run exited $rc: $out"
    run baseline update "$work/r0/latest" --output "$work/good.json"
    [ "$rc" -eq 0 ] || fail "baseline update exited $rc: $out"
    head -c 300 "$work/good.json" >"$work/truncated.json"
    echo 'not json' >"$work/text.json"
    python3 -c 'import json,sys; b=json.load(open(sys.argv[1])); b["schema_version"]=99; json.dump(b,open(sys.argv[2],"w"))' "$work/good.json" "$work/schema.json"
    python3 -c 'import json,sys; b=json.load(open(sys.argv[1])); b["baseline_key"]="nvidia-h200-580.159.4"; json.dump(b,open(sys.argv[2],"w"))' "$work/good.json" "$work/device.json"
    mkdir "$work/folder.json"
    mkfifo "$work/fifo.json"
    : >"$work/empty.json"
    for kind in truncated text schema device folder fifo empty; do
      start=$(date +%s)
      run run "$work/cases" --tier all --baseline "$work/$kind.json" --reports "$work/r-$kind" --cache-dir "$work/c"
      [ "$rc" -eq 2 ] || fail "$kind baseline: exit $rc, want 2: $out"
      grep -q "$work/$kind.json" <<<"$out" || fail "$kind baseline: the path is not named: $out"
      grep -q "nothing was run" <<<"$out" || fail "$kind baseline: does not say nothing was run: $out"
      [ ! -e "$work/r-$kind" ] || fail "$kind baseline: a run folder was written"
      [ $(( $(date +%s) - start )) -lt 30 ] || fail "$kind baseline: took too long (a FIFO read?)"
    done
    ;;
  unusable_reports_folder_fails_fast)
    # A reports folder that cannot be made (its parent is a file, or it is a file) is found before
    # any case runs: exit 3 (environment), the path named, nothing run.
    copies_of_smoke only
    : >"$work/a_file"
    for reports in "$work/a_file/reports" "$work/a_file"; do
      run run "$work/cases" --tier all --no-baseline --reports "$reports" --cache-dir "$work/c" -v
      [ "$rc" -eq 3 ] || fail "reports $reports: exit $rc, want 3: $out"
      grep -q "nothing was run" <<<"$out" || fail "reports $reports: does not say nothing was run: $out"
      grep -q "start only" <<<"$out" && fail "reports $reports: a case ran: $out"
    done
    if [ "$(id -u)" != 0 ]; then  # permissions bind only those who are not root
      mkdir "$work/ro"; chmod 555 "$work/ro"
      run run "$work/cases" --tier all --no-baseline --reports "$work/ro" --cache-dir "$work/c"
      [ "$rc" -eq 3 ] || fail "read-only reports: exit $rc, want 3: $out"
    fi
    ;;
  *)
    fail "unknown test $name"
    ;;
esac
echo "PASS: $name"
