#!/usr/bin/env bash
# Mistakes that once gave a green run, and reads without bound: each must exit non-zero with a
# message that names what is wrong.
#   mistakes.sh ASBENCH SOURCE_DIR TEST_NAME
source "$(dirname "$0")/../asbench_script.sh"

# mesh_case FILE PATH [OPTIONAL]: a case whose one geometry is the mesh file PATH.
mesh_case() {
  mkdir -p "$(dirname "$1")"
  printf '{"name": "%s", "tier": "quick", "geometries": [{"name": "m", "mesh": {"path": "%s"%s}}], "blases": [{"name": "b", "geometries": ["m"]}], "ray_batches": [{"name": "r", "generator": {"kind": "at_primitives"}}]}\n' \
    "$(basename "$1" .json)" "$2" "${3:+, \"optional\": true}" >"$1"
}

expect() {  # expect RC WHAT PATTERN: the last run exited RC and its output matches PATTERN
  [ "$rc" -eq "$1" ] || fail "$2: exit $rc, want $1: $out"
  grep -q -- "$3" <<<"$out" || fail "$2: the message does not say \"$3\": $out"
}

case "$name" in
  mesh_mistakes_fail)
    # A mistyped absolute path, a folder, a symlink loop and /dev/zero as the mesh: `validate`
    # refuses each (exit 2) and a run fails the case (exit 1), both naming the path and why.
    mkdir -p "$work/meshes/a_folder.obj"
    ln -s loop.obj "$work/meshes/loop.obj"
    i=0
    for path in /no/such/dir/mesh.obj "$work/meshes/a_folder.obj" "$work/meshes/loop.obj" /dev/zero; do
      i=$((i + 1))
      mesh_case "$work/c$i/mesh$i.json" "$path"
      run validate "$work/c$i/mesh$i.json"
      expect 2 "validate $path" "$path"
      run run "$work/c$i/mesh$i.json" --no-baseline --reports "$work/r$i" --cache-dir "$work/c"
      expect 1 "run $path" "$path"
      check_results "$work/r$i/latest/results.json" 'check([c["verdict"] for c in r["cases"]] == ["error"], "the one case is not an error", [c["verdict"] for c in r["cases"]])'
    done
    grep -q 'does not exist' "$work"/r1/latest/summary.md || fail "the summary does not say the file is missing"
    ;;
  optional_mesh_skips_unless_required)
    # A case that marks its mesh optional (another package installs it) is skipped where the mesh
    # is absent; --require-all makes that a failure for CI.
    mesh_case "$work/cases/opt.json" "/no/such/package/model.obj" optional
    run run "$work/cases/opt.json" --no-baseline --reports "$work/r" --cache-dir "$work/c"
    expect 0 "optional absent mesh" "skipped"
    check_results "$work/r/latest/results.json" '
check([c["verdict"] for c in r["cases"]] == ["skipped"], [c["verdict"] for c in r["cases"]])
check("is not installed on this machine" in r["cases"][0]["reason"], "no reason for the skip", r["cases"][0]["reason"])
'
    run run "$work/cases/opt.json" --no-baseline --require-all --reports "$work/r2" --cache-dir "$work/c"
    expect 1 "--require-all" "failed"
    ;;
  selection_mistakes_exit_2)
    # Nothing selected is a mistake, never "0 case(s)" and exit 0; a file named runs whatever its tier.
    run run "$src/cases" --filter 'no_such_case*' --no-baseline --reports "$work/r"
    expect 2 "--filter matching nothing" "no case selected"
    mkdir -p "$work/empty"
    run run "$work/empty" --no-baseline --reports "$work/r"
    expect 2 "an empty folder" "holds no case file"
    [ ! -e "$work/r" ] || fail "a report was written for a mistake"
    run run "$src/cases/quick/smoke.json" --tier perf --no-baseline --reports "$work/r3" --cache-dir "$work/c"
    expect 0 "a quick case named with --tier perf" "passed"
    ;;
  option_mistakes_exit_2)
    for shard in 0/2/3 0/2junk 4294967297/4294967298 2/2 -1/2 /2; do
      run run "$src/cases/quick/smoke.json" --shard "$shard" --no-baseline --reports "$work/r"
      expect 2 "--shard $shard" "shard"
    done
    for value in nan inf -1 0 1e400 0.5x; do
      run run "$src/cases/quick/smoke.json" --target-error "$value" --no-baseline --reports "$work/r"
      expect 2 "--target-error $value" "target-error"
    done
    [ ! -e "$work/r" ] || fail "a report was written for a bad option"
    ;;
  merge_of_missing_shard_is_incomplete)
    for k in 0 1; do
      run run "$src/cases/quick/smoke.json" "$src/cases/quick/api_range_first_vertex.json" --shard "$k/2" \
        --no-baseline --reports "$work/s$k" --cache-dir "$work/c"
      [ "$rc" -le 1 ] || fail "shard $k/2 exited $rc: $out"
    done
    run merge "$work/s0/latest" --reports "$work/m"
    expect 1 "merge of shard 0 alone" "1 of 2 shards: shard(s) 1 missing"
    check_results "$work/m/latest/results.json" 'check(r["complete"] is False, "the merge of one shard of two reads as complete")'
    grep -q 'INCOMPLETE RUN' "$work/m/latest/summary.md" || fail "summary.md does not say the run is incomplete"
    run merge "$work/s0/latest" "$work/s0/latest" --reports "$work/m2"
    expect 2 "the same shard twice" "given twice"
    run run "$src/cases/quick/smoke.json" --shard 1/2 --tier all --no-baseline --reports "$work/other" --cache-dir "$work/c"
    run merge "$work/s0/latest" "$work/other/latest" --reports "$work/m3"
    expect 2 "shards of different selections" "different selections"
    run merge "$work/s0/latest" "$work/s1/latest" --reports "$work/m4"
    expect 1 "both shards (api.range_first_vertex fails on lavapipe)" "merged 2 shard"
    check_results "$work/m4/latest/results.json" '
check(r["complete"] is True, "both shards do not make a complete run")
check(sorted(by) == ["api.range_first_vertex", "smoke"], "each case once", [c["name"] for c in r["cases"]])
'
    ;;
  incomplete_run_makes_no_baseline)
    run run "$src/cases/quick/smoke.json" --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "smoke exited $rc: $out"
    python3 -c 'import json,sys; p=sys.argv[1]; r=json.load(open(p)); r["complete"]=False; json.dump(r,open(p,"w"))' \
      "$work/r/latest/results.json"
    run baseline update "$work/r/latest" --output "$work/baseline.json"
    expect 2 "baseline update of an incomplete run" "incomplete"
    [ ! -e "$work/baseline.json" ] || fail "a baseline was written from an incomplete run"
    ;;
  missing_probes_exit_3)
    run run "$src/cases/quick/smoke.json" --no-baseline --spirv-dir "$work/no_spirv" --reports "$work/r"
    expect 3 "a missing SPIR-V folder" "compiled probes are missing"
    ;;
  unbounded_inputs_are_refused)
    # /dev/zero as an include and as the case file, a FIFO as the case file, a file over
    # --max-input-mib: each refused at once (exit 2) without reading past the bound.
    mkdir -p "$work/cases"
    printf '{"name": "z", "include": ["/dev/zero"]}\n' >"$work/cases/zero_include.json"
    mkfifo "$work/fifo.json"
    python3 -c 'import sys; open(sys.argv[1], "w").write("{\"name\": \"big\", \"description\": \"" + "x" * (3 << 20) + "\"}")' "$work/big.json"
    for input in "$work/cases/zero_include.json" /dev/zero "$work/fifo.json"; do
      start=$(date +%s%N)
      out=$(timeout 60 "$asbench" run "$input" --no-baseline --reports "$work/r" 2>&1); rc=$?
      took_ms=$(( ($(date +%s%N) - start) / 1000000 ))
      expect 2 "$input" "not a regular file\|is a device\|is a FIFO"
      [ "$took_ms" -lt 30000 ] || fail "$input: took $took_ms ms (a blocking read stops only at the 60 s timeout)"
      echo "$input: exit $rc in $took_ms ms"
    done
    run --max-input-mib 1 validate "$work/big.json"
    expect 2 "a 3 MiB case with --max-input-mib 1" "more than the limit"
    run validate "$work/big.json"
    expect 0 "the same case under the default limit" "ok"
    ;;
  unreadable_file_under_a_folder_is_an_error_of_its_own)
    # A symbolic-link loop among the cases is reported by path as an error in every output; the
    # other cases run.
    mkdir -p "$work/cases"
    cp "$src/cases/quick/smoke.json" "$work/cases/"
    ln -s loop.json "$work/cases/loop.json"
    run run "$work/cases" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c"
    expect 1 "a symlink loop among the cases" "loop.json"
    pycheck "$work/r/latest" "$work/cases/loop.json" <<'EOF_PY' || fail "the loop is not an error in every output"
import json, sys
folder, loop = sys.argv[1:3]
by = {c["name"]: c for c in json.load(open(folder + "/results.json"))["cases"]}
check(by["smoke"]["verdict"] == "passed", by["smoke"]["verdict"])
check(by[loop]["verdict"] == "error" and "loop of symbolic links" in by[loop]["reason"], by[loop])
for f in ("summary.md", "junit.xml", "report.html"):
    check("loop.json" in open(folder + "/" + f).read(), f)
EOF_PY
    ;;
  *)
    fail "unknown test $name"
    ;;
esac
echo "PASS: $name"
