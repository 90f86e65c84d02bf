#!/usr/bin/env bash
# End-to-end checks of the asbench binary on the default device (lavapipe here).
#   e2e.sh ASBENCH SOURCE_DIR TEST_NAME
source "$(dirname "$0")/../asbench_script.sh"

# timed_case FILE: a small grid whose BLAS build and trace are timed.
timed_case() {
  mkdir -p "$(dirname "$1")"
  printf '{"name": "ab", "tier": "perf", "tags": ["perf", "order.as_generated"], "geometries": [{"name": "grid", "generator": {"kind": "grid", "nx": 40, "ny": 40}}], "blases": [{"name": "grid", "geometries": ["grid"]}], "ray_batches": [{"name": "rays", "generator": {"kind": "ortho_grid", "width": 256, "height": 256}}], "check": {"timed": ["blas_build", "trace"], "reference_sample": 1024}}\n' >"$1"
}

# small_ply FILE: six vertices (one unused, one repeated) and a triangle and a quad, as PLY.
small_ply() {
  printf 'ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.1 0.2 0.3\n1 0 0\n3 0 5 3\n4 0 1 2 3\n' >"$1"
}

case "$name" in
  measure_mesh_table)
    # Two build preferences of a PLY mesh through assimp, traced: the table, a normal run folder,
    # and emitted cases that the loader accepts and that run again as they are.
    small_ply "$work/quad.ply"
    run measure "$work/quad.ply" --build-flags prefer_fast_trace+allow_compaction --build-flags low_memory \
      --trace 16x16 --time-budget 0.05 --reports "$work/r" --cache-dir "$work/c" --emit-case "$work/emitted"
    [ "$rc" -eq 0 ] || fail "measure exited $rc: $out"
    grep -q '| mesh | build flags | BLAS | triangles | size (B) |' <<<"$out" || fail "no table: $out"
    grep -qE '^\| quad.ply \| prefer_fast_trace\+allow_compaction \| mesh \| 3 \| [0-9]+ \| [0-9]+ \| [0-9.]+ \| [0-9]+ \| [0-9.]+ \| [0-9.]+ \[' <<<"$out" ||
      fail "no compacted row with sizes and a build interval: $out"
    grep -qE '^\| quad.ply \| low_memory \| mesh \| 3 \| .*\| - \| - \| [0-9.]+ \[.*\| - \| [0-9.]+ \[' <<<"$out" ||
      fail "no low_memory row with a build and a trace interval: $out"
    results="$work/r/latest/results.json"
    [ -f "$results" ] || fail "no $results"
    grep -q '"name": "measure.quad.low_memory"' "$results" || fail "the measured case is not in results.json"
    grep -q '"compact:mesh"' "$results" || fail "the compaction copy was not timed"
    [ -f "$work/r/latest/report.html" ] || fail "no report.html"
    [ "$(ls "$work/emitted" | wc -l)" -eq 2 ] || fail "not two emitted cases: $(ls "$work/emitted")"
    run validate "$work/emitted"
    [ "$rc" -eq 0 ] || fail "the loader rejects an emitted case: $out"
    run run "$work/emitted/measure.quad.low_memory.json" --no-baseline --time-budget 0.05 --reports "$work/r2" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "an emitted case does not run: $out"
    ;;
  measure_bad_input)
    small_ply "$work/quad.ply"
    run measure "$work/missing.ply" --reports "$work/r"
    [ "$rc" -eq 2 ] || fail "a missing mesh must exit 2, got $rc: $out"
    grep -q "missing.ply' does not exist" <<<"$out" || fail "the message does not name the mesh: $out"
    run measure "$work/quad.ply" --build-flags prefer_fast_trace+prefer_fast_build --reports "$work/r"
    [ "$rc" -eq 2 ] || fail "conflicting build flags must exit 2, got $rc: $out"
    grep -q 'must not be used together' <<<"$out" || fail "the conflict is not named: $out"
    run measure "$work/quad.ply" --build-flags prefer_fast_trac --reports "$work/r"
    [ "$rc" -eq 2 ] || fail "an unknown build flag must exit 2, got $rc: $out"
    grep -q 'prefer_fast_trac' <<<"$out" || fail "the unknown flag is not named: $out"
    run measure "$work/quad.ply" --trace 0x16 --reports "$work/r"
    [ "$rc" -eq 2 ] || fail "a bad --trace must exit 2, got $rc: $out"
    [ ! -e "$work/r" ] || fail "a report was written for bad input"
    ;;
  bare_case_name_missing_mesh)
    # A case named by its bare file name (no folder) whose mesh is absent: the mesh is named.
    printf '{"name": "bare", "geometries": [{"name": "m", "mesh": {"path": "absent.ply"}}], "blases": [{"name": "m", "geometries": ["m"]}]}\n' >"$work/bare.json"
    out=$(cd "$work" && "$asbench" validate bare.json 2>&1)
    rc=$?
    [ "$rc" -eq 2 ] || fail "validate must exit 2, got $rc: $out"
    grep -q "absent.ply" <<<"$out" || fail "validate does not name the mesh: $out"
    grep -q "absolute" <<<"$out" && fail "validate fails on the path itself: $out"
    out=$(cd "$work" && "$asbench" run bare.json --no-baseline --reports "$work/r" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "run must fail the case (exit 1), got $rc: $out"
    grep -q "absent.ply' does not exist" "$work/r/latest/results.json" || fail "the reason does not name the mesh: $out"
    grep -q "absolute" "$work/r/latest/results.json" && fail "the case fails on the path itself: $out"
    ;;
  devices)
    run devices
    [ "$rc" -eq 0 ] || fail "devices exited $rc: $out"
    grep -q 'acceleration structure: yes, ray tracing pipeline: yes' <<<"$out" || fail "no ray-tracing device listed: $out"
    grep -q 'timestamp period' <<<"$out" || fail "no timestamp properties: $out"
    grep -q 'accelerationStructureIndirectBuild: ' <<<"$out" || fail "no indirect-build feature: $out"
    grep -Eq 'limit violations: [0-9]+ of 19 checks' <<<"$out" || fail "no required-limit checks: $out"
    ;;
  smoke_passes)
    run run "$src/cases/quick/smoke.json" --tier all --no-baseline --validate --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "smoke run exited $rc: $out"
    results="$work/r/latest/results.json"
    [ -f "$results" ] || fail "no $results"
    pycheck "$results" <<'EOF_PY' || fail "smoke did not pass as it should: $(head -c 2000 "$results")"
import json
r = json.load(open(sys.argv[1]))
check([c["name"] for c in r["cases"]] == ["smoke"], [c["name"] for c in r["cases"]])
check(r["cases"][0]["verdict"] == "passed", r["cases"][0]["verdict"], r["cases"][0].get("reason"))
check(r["complete"] is True, r["complete"])
check(r["device"]["driver_name"] == "llvmpipe", r["device"])
check(any(b["operation"] == "build" for b in r["cases"][0]["builds"]), "no build records")
EOF_PY
    ;;
  position_fetch_is_checked)
    # Position fetch (positions.fetch): runs under --validate (exempt, with the reason in its
    # result) and is judged against the baseline: lavapipe 25.0.7 fetches the first geometry's
    # vertices for a hit on the second (its expected failure), so only the first geometry's
    # batches must pass there. Skipped where the device lacks the extension. One ulp of one
    # fetched coordinate in the device's record fails the case made of the first geometry alone.
    "$asbench" devices 2>&1 | grep -q "position fetch: yes" || { echo "SKIP: the device lacks VK_KHR_ray_tracing_position_fetch"; exit 77; }
    run run "$src/cases/quick/positions_fetch.json" --validate --baselines "$src/baselines" --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "positions.fetch must pass or fail as its baseline expects under --validate (exempt), got $rc: $out"
    pycheck "$work/r/latest/results.json" <<'EOF_PY' || fail "positions.fetch was not judged, exempt from validation, in every place"
import json
case = json.load(open(sys.argv[1]))["cases"][0]
check(case["verdict"] in ("passed", "expected_failure"), case["verdict"], case.get("reason"))
check(case["facts"]["validation"].startswith("exempt from --validate: Debian 12's validation layer"), case["facts"])
for item in ["any_hit", "closest_hit", "ray_query"]:
    check(case["facts"].get("covers:position_fetch:" + item) == "yes", item, case["facts"])
batches = {b["batch"]: b for b in case["batches"]}
for name in ["plain", "moved", "plain [ray_query]", "moved [ray_query]"]:
    check(batches[name]["errors"]["positions"]["count"] > 0, name, batches[name]["errors"])
for name in ["plain", "plain [ray_query]"]:
    check(batches[name]["failures"] == 0, name, batches[name]["failures_by_rule"])
EOF_PY
    python3 - "$src/cases/quick/positions_fetch.json" "$work/plain.json" <<'EOF_PY' || fail "cannot write the plain-only case"
import json, sys
case = json.load(open(sys.argv[1]))
case["name"] = "positions.fetch_plain"
case["geometries"] = [g for g in case["geometries"] if g["name"] == "plain"]
for blas in case["blases"]:
    blas["geometries"] = ["plain"]
case["ray_batches"] = [b for b in case["ray_batches"] if b["name"] == "plain"]
json.dump(case, open(sys.argv[2], "w"), indent=1)
EOF_PY
    run run "$work/plain.json" --no-baseline --reports "$work/p" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the first geometry alone must pass, got $rc: $out"
    out=$(ASBENCH_TEST_CORRUPT_POSITIONS=1 "$ASBENCH_TESTING" run "$work/plain.json" \
      --no-baseline --reports "$work/t" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "one ulp of one fetched coordinate must fail the case (exit 1), got $rc: $out"
    pycheck "$work/t/latest/results.json" <<'EOF_PY' || fail "the corrupted position is not named by R9.1"
import json
case = json.load(open(sys.argv[1]))["cases"][0]
check(case["verdict"] == "failed", case["verdict"])
failed = [b for b in case["batches"] if b["failures"] > 0]
check(len(failed) == len(case["batches"]), [(b["batch"], b["failures"]) for b in case["batches"]])
check(all(list(b["failures_by_rule"]) == ["R9.1 fetched positions"] and b["failures"] == 1 for b in failed),
      [(b["batch"], b["failures_by_rule"]) for b in failed])
EOF_PY
    ;;
  any_hit_log_overflow_is_a_failure)
    # 20 any-hits on one ray (tests/e2e/cases/any_hit_log_layers.json): at a capacity of 32 the log
    # holds them and the case passes; at 8, and at the default 16, it overflows, and the case fails
    # naming the ray and the capacity instead of passing on the entries that fitted.
    layers="$src/tests/e2e/cases/any_hit_log_layers.json"
    run run "$layers" --no-baseline --reports "$work/r32" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "20 invocations in a log of 32 must pass, got $rc: $out"
    sed 's/"any_hit_log_capacity": 32/"any_hit_log_capacity": 8/' "$layers" >"$work/cap8.json"
    sed 's/, "any_hit_log_capacity": 32//' "$layers" >"$work/default.json"
    for capacity in 8 16; do
      file="$work/cap$capacity.json"
      [ "$capacity" -eq 16 ] && file="$work/default.json"
      run run "$file" --no-baseline --reports "$work/r$capacity" --cache-dir "$work/c"
      [ "$rc" -eq 1 ] || fail "an overflowing log (capacity $capacity) must fail the case (exit 1), got $rc: $out"
      pycheck "$work/r$capacity/latest/results.json" "$capacity" <<'EOF_PY' || fail "capacity $capacity: not a log overflow failure naming ray 0"
import json
case = json.load(open(sys.argv[1]))["cases"][0]
capacity = sys.argv[2]
check(case["verdict"] == "failed", case["verdict"], case["reason"])
check("any-hit log capacity" in case["reason"], case["reason"])
batch = case["batches"][0]
check(batch["failures_by_rule"] == {"any-hit log capacity": 1}, batch["failures_by_rule"])
m = batch["first_mismatches"][0]
check(m["ray"] == 0 and m["rule"] == "any-hit log capacity", m)
check(m["expected"].startswith("at most " + capacity + " "), m["expected"])
check(m["observed"] == "20 invocations, " + capacity + " logged", m["observed"])
EOF_PY
    done
    ;;
  smoke_corrupted_fails)
    # The shipped binary has no such hook: the test binary's environment hook shifts instance 0.
    out=$(ASBENCH_TEST_CORRUPT_INSTANCE=1 "$ASBENCH_TESTING" run "$src/cases/quick/smoke.json" --tier all \
      --no-baseline --reports "$work/r" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "a corrupted instance transform must fail the case (exit 1), got $rc: $out"
    results="$work/r/latest/results.json"
    pycheck "$results" <<'EOF_PY' || fail "the corrupted smoke case is not a failure with reproducers, each API's batch failing"
import json
cases = json.load(open(sys.argv[1]))["cases"]
check(len(cases) == 1 and cases[0]["verdict"] == "failed", [(c["name"], c["verdict"]) for c in cases])
check("reproduce" in json.dumps(cases[0]), "no per-ray diff with a reproducer in results.json")
# Every API the case checks, each ray-query stage included, is judged and fails on its own.
batches = {b["batch"]: b for b in cases[0]["batches"]}
for api in ["", " [ray_query]", " [ray_query@fragment]", " [ray_query@vertex]", " [ray_query@raygen]",
            " [ray_query@closest_hit]"]:
    check(batches["grid" + api]["failures"] > 0, api, sorted(batches))
EOF_PY
    ;;
  bad_case_is_rejected)
    mkdir -p "$work/cases"
    printf '{\n  "name": "bad",\n  "geometries": [{"name": "g", "positions": [[0,0,0],[1,0,0],[0,1,0]]}],\n  "tlas": {"instances": [{"blas": "g", "mask": 300}]}\n}\n' >"$work/cases/bad.json"
    run run "$work/cases/bad.json" --tier all --no-baseline --reports "$work/r"
    [ "$rc" -eq 2 ] || fail "bad input must exit 2, got $rc: $out"
    grep -q 'bad.json:4:[0-9]*: .*/tlas/instances/0/mask' <<<"$out" || fail "no file:line:column and pointer: $out"
    [ ! -e "$work/r" ] || fail "a report was written for bad input"
    ;;
  binary_batch_validates)
    # 1M explicit rays, the positions and the indices in .npy files: the case loads; a changed,
    # a short and a missing file are named with the case file and the JSON path, exit 2.
    python3 "$src/scripts/make-binary-case" "$work/b" --rays 1048576 >/dev/null || fail "make-binary-case failed"
    run validate "$work/b/binary_rays.json"
    [ "$rc" -eq 0 ] || fail "the generated case does not validate: $out"
    printf 'x' | dd of="$work/b/binary_rays.rays.npy" bs=1 seek=4000 conv=notrunc status=none
    run validate "$work/b/binary_rays.json"
    [ "$rc" -eq 2 ] || fail "a changed binary file must exit 2, got $rc: $out"
    grep -q 'binary_rays.json:[0-9]*:[0-9]*: error: /ray_batches/0/rays: binary file binary_rays.rays.npy: sha256 checksum mismatch' <<<"$out" ||
      fail "the mismatch is not named with the case file, the pointer and the binary file: $out"
    truncate -s 1000 "$work/b/binary_rays.positions.npy"
    rm "$work/b/binary_rays.indices.npy"
    run validate "$work/b/binary_rays.json"
    grep -q '/geometries/0/positions: binary file binary_rays.positions.npy: ' <<<"$out" || fail "the short file is not named: $out"
    grep -q '/geometries/0/indices: binary file binary_rays.indices.npy: no such file' <<<"$out" || fail "the missing file is not named: $out"
    # Raw little-endian files with dtype and shape in the case load too.
    python3 "$src/scripts/make-binary-case" "$work/raw" --rays 1000 --format raw --ray-width 6 >/dev/null || fail "make-binary-case --format raw failed"
    run validate "$work/raw/binary_rays.json"
    [ "$rc" -eq 0 ] || fail "the raw case does not validate: $out"
    ;;
  binary_batch_runs)
    # A binary batch traces and passes; the same case with its rays file changed is a case error
    # (the other cases still run), not an abort of the run.
    python3 "$src/scripts/make-binary-case" "$work/b" --rays 4096 --grid 8 --tier quick >/dev/null || fail "make-binary-case failed"
    run run "$work/b/binary_rays.json" --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "the binary case does not pass: $out"
    cp "$src/cases/quick/smoke.json" "$work/b/"
    printf 'x' | dd of="$work/b/binary_rays.rays.npy" bs=1 seek=200 conv=notrunc status=none
    run run "$work/b" --tier quick --no-baseline --reports "$work/r2" --cache-dir "$work/c"
    [ "$rc" -eq 1 ] || fail "a changed rays file must fail its case (exit 1), got $rc: $out"
    check_results "$work/r2/latest/results.json" '
check(by["smoke"]["verdict"] == "passed", by["smoke"]["verdict"])
bad = [c for c in r["cases"] if c["name"] != "smoke"]
check(len(bad) == 1 and bad[0]["verdict"] == "error", bad)
check("sha256 checksum mismatch" in bad[0]["reason"] and "/ray_batches/0/rays" in bad[0]["reason"], bad[0]["reason"])
'
    ;;
  missing_case_file)
    run validate "$work/nope.json"
    [ "$rc" -eq 2 ] || fail "a missing file must exit 2, got $rc"
    grep -q 'nope.json' <<<"$out" || fail "the message does not name the file: $out"
    ;;
  ledger_skips_unneeded_work)
    # smoke: triangles only, no compaction, no any-hit, no built-ins, traced through a pipeline
    # and a ray query in five stages: raygen, miss, closest-hit; the compute, fragment (with its
    # full-screen vertex shader), vertex and raygen query modules, the closest-hit query module
    # with the trigger raygen, and the trigger miss both ray-tracing stages share (11); no
    # compaction query, the skips listed.
    run run "$src/cases/quick/smoke.json" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "smoke exited $rc: $out"
    results="$work/r/latest/results.json"
    check_results "$results" '
check(list(by) == ["smoke"], list(by))
ledger = by["smoke"]["ledger"]
check(ledger["shaders_compiled"] == 11, "smoke compiles exactly raygen, miss, closest-hit and the 8 modules of the ray-query stages", ledger)
check(all(b["compacted_size"] is None for b in by["smoke"]["builds"]), "a compaction query ran", by["smoke"]["builds"])
for skipped in ("compaction of mesh: not asked for", "intersection shader: no AABB geometry reached",
                "built-in probes: not asked for"):
    check(skipped in ledger["skipped"], "not in the ledger:", skipped, ledger["skipped"])
'
    ;;
  ledger_second_run_uses_caches)
    # The reference result and the pipeline come from the disk caches on the second run.
    export XDG_CACHE_HOME="$work/xdg"
    run run "$src/cases/quick/smoke.json" --tier all --no-baseline --reports "$work/r1" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "first run exited $rc: $out"
    check_results "$work/r1/latest/results.json" 'check(by["smoke"]["ledger"]["reference_computed"] == 1, "the first run did not compute the reference")'
    run run "$src/cases/quick/smoke.json" --tier all --no-baseline --reports "$work/r2" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "second run exited $rc: $out"
    r2="$work/r2/latest/results.json"
    check_results "$r2" '
check(by["smoke"]["ledger"]["reference_computed"] == 0, "the second run recomputed the reference")
check(by["smoke"]["ledger"]["reference_cache_hits"] == 1, "the second run did not read the reference cache")
'
    ls "$work/c"/pipelines-*.bin >/dev/null 2>&1 || fail "no pipeline cache file was written"
    # The pipelines come from the caches: where the driver reports creation feedback hits (NVIDIA
    # does), every pipeline of the second run is a hit. lavapipe 25.0 reports none (measured: its
    # VkPipelineCache data is a 113-byte header; it keeps compiled shaders in Mesa's disk cache,
    # under XDG_CACHE_HOME), so there the second run's pipeline time must show the cache: 20.4 s
    # cold against 0.50 s warm here (lavapipe, loaded 2-core VM); a quarter is asked.
    pycheck "$work/r1/latest/results.json" "$r2" <<'EOF_PY' || fail "the second run's pipelines did not come from the caches"
import json
first, second = (json.load(open(p))["cases"][0]["ledger"] for p in sys.argv[1:3])
check(second["pipelines_created"] >= 1, second)
check(not second["cache_problems"], second["cache_problems"])
if second["pipeline_cache_hits"] > 0 or json.load(open(sys.argv[2]))["device"]["driver_name"] != "llvmpipe":
    check(second["pipeline_cache_hits"] == second["pipelines_created"], second)
else:
    check(second["pipeline_seconds"] < first["pipeline_seconds"] / 4, first["pipeline_seconds"], second["pipeline_seconds"])
EOF_PY
    ;;
  identical_blas_is_built_once)
    # Two cases with the same BLAS content in one run: the second reuses the first's build.
    mkdir -p "$work/cases"
    for n in one two; do
      printf '{"name": "%s", "geometries": [{"name": "g", "generator": {"kind": "grid", "nx": 8, "ny": 8}}], "ray_batches": [{"generator": {"kind": "ortho_grid", "width": 4, "height": 4}}]}\n' "$n" >"$work/cases/$n.json"
    done
    run run "$work/cases" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "exited $rc: $out"
    check_results "$work/r/latest/results.json" '
check(sorted(by) == ["one", "two"] and all(c["verdict"] == "passed" for c in r["cases"]), [(c["name"], c["verdict"]) for c in r["cases"]])
check(by["one"]["ledger"]["structures_reused"] == 0 and by["two"]["ledger"]["structures_reused"] == 1,
      "the identical BLAS was built twice", by["one"]["ledger"], by["two"]["ledger"])
'
    ;;
  identical_pipeline_is_created_once)
    # Two cases with the same pipeline needs in one run: the second binds the first's pipelines.
    # A case that reaches AABBs needs an intersection shader, so a pipeline of its own.
    mkdir -p "$work/cases"
    for n in a_first b_same_needs; do
      printf '{"name": "%s", "geometries": [{"name": "g", "generator": {"kind": "grid", "nx": 8, "ny": 8}}], "ray_batches": [{"generator": {"kind": "ortho_grid", "width": 4, "height": 4}}]}\n' "$n" >"$work/cases/$n.json"
    done
    printf '{"name": "c_aabbs", "geometries": [{"name": "boxes", "type": "aabbs", "boxes": [[-1, -1, 0, 1, 1, 1]]}], "ray_batches": [{"generator": {"kind": "ortho_grid", "width": 4, "height": 4}}], "sbt": {"hit_groups": [{"intersection": true}]}}\n' >"$work/cases/c_aabbs.json"
    run run "$work/cases" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "exited $rc: $out"
    pycheck "$work/r/latest/results.json" <<'EOF_PY' || fail "pipelines were not shared as they should be"
import json, sys
by = {c["name"]: c["ledger"] for c in json.load(open(sys.argv[1]))["cases"]}
first, same, aabbs = by["a_first"], by["b_same_needs"], by["c_aabbs"]
check(first["pipelines_created"] >= 1 and first["pipelines_reused"] == 0, first)
check(same["pipelines_created"] == 0 and same["pipelines_reused"] >= 1, same)
check(same["pipelines_reused"] == first["pipelines_created"], (first, same))
check(aabbs["pipelines_created"] >= 1, aabbs)
# A new pipeline's first dispatch is one ray of its own (where a driver may compile, outside the
# batch's timed trace); a shared pipeline has had it: the first case traces twice, the second once.
stamps = lambda ledger: ledger["queries_by_type"]["timestamp"]
check(stamps(first) == 2 * stamps(same), (first, same))
EOF_PY
    ;;
  stress_ci_subset_matches_lavapipe_baseline)
    # The reduced stress set (issue: it must run inside CI's budget) against the committed
    # baseline of this driver version: lavapipe's NaN-AABB bug is an expected failure there.
    run run "$src/cases" --tier stress --filter 'stress.ci.*' --baselines "$src/baselines" \
      --reports "$work/r" --cache-dir "$work/c" -q
    require_own_baseline "$work/r/latest/results.json"
    [ "$rc" -eq 0 ] || fail "the CI stress subset does not match the lavapipe baseline (exit $rc): $out"
    check_results "$work/r/latest/results.json" '
check(len(r["cases"]) >= 30, "the CI stress subset is 33 cases", len(r["cases"]))
check(all(c["name"].startswith("stress.ci.") for c in r["cases"]), [c["name"] for c in r["cases"]])
check(all(any(m.startswith("stress:") for m in c["metrics"]) for c in r["cases"] if c["verdict"] == "passed"),
      "a passing stress case recorded no stress metric")
'
    ;;
  compare_same_device_contains_one)
    # A against itself: every timed metric gets a ratio from at least 8 interleaved rounds, whose
    # interval holds 1 (a 50% threshold: a chance "slower" must not fail this test).
    timed_case "$work/cases/ab.json"
    run compare "$work/cases/ab.json" --tier all --threshold 0.5 --time-budget 1 --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "compare of a device with itself exited $rc: $out"
    [ -f "$work/r/latest/a/results.json" ] || fail "no side A results"
    pycheck "$work/r/latest/results.json" <<'EOF_PY' || fail "the A/B comparison is not as it should be: $out"
import json, sys
r = json.load(open(sys.argv[1]))
ab = r["ab"]
metrics = {m["metric"]: m for m in ab["metrics"]}
if sorted(metrics) != ["blas_build:grid", "trace:rays"]: sys.exit(f"metrics {sorted(metrics)}")
for m in metrics.values():
    if m["rounds"] < 8: sys.exit(f"{m['metric']}: {m['rounds']} rounds")
    if not (0.5 < m["ratio"] < 2): sys.exit(f"{m['metric']}: ratio {m['ratio']}")
    if m["verdict"] in ("slower", "faster"): sys.exit(f"{m['metric']}: {m['verdict']}")
if r["cases"][0]["verdict"] != "passed": sys.exit(r["cases"][0]["verdict"])
EOF_PY
    ;;
  compare_throttled_b_is_slower)
    # B's worker in a cgroup held to 10% of one CPU: far slower, a regression everywhere.
    group=/sys/fs/cgroup/cpu/asbench-e2e-$$
    mkdir "$group" 2>/dev/null || { echo "SKIP: no writable cgroup v1 cpu controller"; exit 77; }
    trap 'rmdir "$group" 2>/dev/null; rm -rf "$work"' EXIT
    echo 10000 >"$group/cpu.cfs_period_us" && echo 1000 >"$group/cpu.cfs_quota_us" || fail "cannot set the quota"
    timed_case "$work/cases/ab.json"
    run compare "$work/cases/ab.json" --tier all --b-cgroup "$group" --time-budget 1 --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 1 ] || fail "a throttled B must regress (exit 1), got $rc: $out"
    pycheck "$work/r/latest" <<'EOF_PY' || fail "the regression does not show: $out"
import json, sys, xml.dom.minidom
r = json.load(open(sys.argv[1] + "/results.json"))
trace = [m for m in r["ab"]["metrics"] if m["metric"] == "trace:rays"][0]
if trace["verdict"] != "slower" or trace["ratio"] < 2 or trace["ci_low"] <= 1: sys.exit(str(trace))
case = r["cases"][0]
if case["verdict"] != "regressed": sys.exit(case["verdict"])
if not any(c["metric"] == "trace:rays" and c["regression"] for c in case["changes"]): sys.exit(str(case["changes"]))
failures = xml.dom.minidom.parse(sys.argv[1] + "/junit.xml").getElementsByTagName("failure")
if not failures or failures[0].getAttribute("type") != "regression": sys.exit("no regression failure in junit.xml")
EOF_PY
    ;;
  reference_cache_corruption_is_caught)
    # Every reference-cache entry damaged four ways (bits flipped, truncated, values edited at the
    # same length, replaced by a folder): each is named by path, recomputed and replaced, and the
    # verdicts equal the clean run's; a known lavapipe failure (api.range_first_vertex) stays a failure.
    mkdir -p "$work/cases"
    cp "$src/cases/quick/smoke.json" "$src/cases/quick/api_range_first_vertex.json" "$work/cases/"
    run run "$work/cases" --tier all --no-baseline --reports "$work/r0" --cache-dir "$work/c0"
    [ "$rc" -eq 1 ] || fail "the clean run must fail api.range_first_vertex (exit 1), got $rc: $out"
    for kind in flip truncate edit folder; do
      rm -rf "$work/c"; cp -r "$work/c0" "$work/c"
      pycheck "$work/c/reference" "$kind" <<'EOF_PY' || fail "cannot damage the cache ($kind)"
import os, random, shutil, sys
folder, kind = sys.argv[1], sys.argv[2]
entries = sorted(os.listdir(folder))
if not entries: sys.exit("no cache entry to damage")
random.seed(7)
for name in entries:
    path = os.path.join(folder, name)
    data = bytearray(open(path, "rb").read())
    if kind == "flip":
        for _ in range(4):
            i = random.randrange(len(data)); data[i] ^= 1 << random.randrange(8)
    elif kind == "truncate":
        data = data[: len(data) * 2 // 3]
    elif kind == "edit":  # the same length, a value changed well inside the payload
        i = len(data) * 3 // 4; data[i] = (data[i] + 1) % 256
    if kind == "folder":
        os.remove(path); os.makedirs(os.path.join(path, "inside"))
    else:
        open(path, "wb").write(bytes(data))
EOF_PY
      run run "$work/cases" --tier all --no-baseline --reports "$work/r-$kind" --cache-dir "$work/c"
      [ "$rc" -eq 1 ] || fail "$kind: exit $rc (want 1, as the clean run): $out"
      grep -q "reference cache entry rejected, recomputed: $work/c/reference/" <<<"$out" || fail "$kind: no path named: $out"
      "$src/scripts/same-verdicts" "$work/r0/latest" "$work/r-$kind/latest" >/dev/null ||
        fail "$kind: the verdicts differ from the clean run's"
      pycheck "$work/r-$kind/latest/results.json" <<'EOF_PY' || fail "$kind: the ledger does not say it"
import json, sys
cases = json.load(open(sys.argv[1]))["cases"]
if not all(c["ledger"]["cache_problems"] and c["ledger"]["reference_computed"] for c in cases): sys.exit(1)
EOF_PY
      "$asbench" cache verify --cache-dir "$work/c" >/dev/null || fail "$kind: the replaced entries do not verify"
    done
    ;;
  oversized_case_is_skipped_with_its_estimate)
    # A 16k x 16k grid (537 million triangles) cannot fit here: it is skipped from its estimate
    # before anything is generated (the run takes seconds, not the tens of GiB generating needs),
    # and so is a small grid under --memory-limit-mib; the smoke case beside them still runs.
    mkdir -p "$work/cases"
    printf '{"name": "huge_grid", "tier": "stress", "geometries": [{"name": "g", "generator": {"kind": "grid", "nx": 16384, "ny": 16384}}], "blases": [{"name": "b", "geometries": ["g"]}], "ray_batches": [{"name": "r", "generator": {"kind": "ortho_grid", "width": 64, "height": 64}}]}\n' >"$work/cases/huge.json"
    cp "$src/cases/quick/smoke.json" "$work/cases/"
    run run "$work/cases" --tier all --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "a skipped case and a passing one must exit 0, got $rc: $out"
    pycheck "$work/r/latest/results.json" <<'EOF_PY' || fail "the oversized case is not skipped with its estimate: $out"
import json, sys
by = {c["name"]: c for c in json.load(open(sys.argv[1]))["cases"]}
huge = by["huge_grid"]
check(huge["verdict"] == "skipped", huge["verdict"])
check("too large for this machine" in huge["reason"] and "536870912 triangles" in huge["reason"], huge["reason"])
check(huge["ledger"]["estimated_device_bytes"] > 50 * 2**30, huge["ledger"])
check(huge["wall_seconds"] < 30, huge["wall_seconds"])  # generating would take minutes
check(by["smoke"]["verdict"] == "passed", by["smoke"]["verdict"])
check(0 < by["smoke"]["ledger"]["estimated_device_bytes"] < 2**20, by["smoke"]["ledger"])
EOF_PY
    run run "$src/cases/perf/grid_200k.json" --no-baseline --memory-limit-mib 16 --reports "$work/r2" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "--memory-limit-mib run exited $rc: $out"
    check_results "$work/r2/latest/results.json" '
case = by["perf.grid_200k"]
check(case["verdict"] == "skipped", case["verdict"], case["reason"])
check(case["reason"].startswith("too large for this machine: ") and "> the limit of 16 MiB" in case["reason"], case["reason"])
'
    ;;
  benchmark_smoke)
    # asbench_benchmark on one tiny perf case: one Google Benchmark per timed metric, with manual
    # (GPU timestamp) times, parsed from its JSON output; a filter that matches none exits 2.
    # Its caches go to a scratch XDG_CACHE_HOME; Mesa's shader cache stays where it was (warm).
    export MESA_SHADER_CACHE_DIR="${MESA_SHADER_CACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}}"
    export XDG_CACHE_HOME="$work/xdg"
    mkdir -p "$work/cases"
    printf '{"name": "tiny", "tier": "perf", "geometries": [{"name": "grid", "generator": {"kind": "grid", "nx": 8, "ny": 8}}], "blases": [{"name": "grid", "geometries": ["grid"]}], "ray_batches": [{"name": "rays", "generator": {"kind": "ortho_grid", "width": 16, "height": 16}}], "check": {"timed": ["blas_build", "trace"]}}\n' >"$work/cases/tiny.json"
    bench=${ASBENCH_BENCHMARK:?ASBENCH_BENCHMARK names the asbench_benchmark binary}
    "$bench" --cases "$work/cases" --benchmark_min_time=0.01 --benchmark_format=json >"$work/bench.json" 2>"$work/bench.err" ||
      fail "asbench_benchmark exited $?: $(cat "$work/bench.err")"
    pycheck "$work/bench.json" <<'EOF_PY' || fail "the benchmark output is not as it should be: $(head -c 3000 "$work/bench.json")"
import json
out = json.load(open(sys.argv[1]))
by = {b["name"]: b for b in out["benchmarks"]}
check(sorted(by) == ["tiny/blas_build:grid/manual_time", "tiny/trace:rays/manual_time"], sorted(by))
for name, b in by.items():
    check("error_occurred" not in b, name, b.get("error_message"))
    check(b["iterations"] >= 1, name, b["iterations"])
    check(0 < b["real_time"] < 1000 and b["time_unit"] == "ms", name, b["real_time"], b["time_unit"])
    check(b["items_per_second"] > 0, name, b.get("items_per_second"))
# Items: 128 triangles per build, 256 rays per trace, so items per second = items / time.
build, trace = by["tiny/blas_build:grid/manual_time"], by["tiny/trace:rays/manual_time"]
check(abs(build["items_per_second"] * build["real_time"] / 1e3 - 128) < 1, build)
check(abs(trace["items_per_second"] * trace["real_time"] / 1e3 - 256) < 1, trace)
EOF_PY
    "$bench" --cases "$work/cases" --benchmark_filter=nothing_matches >/dev/null 2>"$work/none.err"
    rc=$?
    [ "$rc" -eq 2 ] || fail "a filter that matches nothing must exit 2, got $rc"
    grep -q 'matched none of the 2 benchmark' "$work/none.err" || fail "no message: $(cat "$work/none.err")"
    ;;
  unsupported_builds_are_skipped)
    # Host and indirect builds: no device here has them and the runner has no such path; a case
    # that asks for one is skipped with the feature's name, and the case beside it still runs.
    mkdir -p "$work/cases"
    for feature in host_commands indirect_build; do
      printf '{"name": "needs_%s", "requires": ["%s"], "geometries": [{"name": "t", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}], "ray_batches": [{"rays": [{"origin": [0.2, 0.2, 1]}]}]}\n' \
        "$feature" "$feature" >"$work/cases/$feature.json"
    done
    cp "$src/cases/quick/smoke.json" "$work/cases/"
    run run "$work/cases" --no-baseline --reports "$work/r" --cache-dir "$work/c"
    [ "$rc" -eq 0 ] || fail "skipped cases and a passing one must exit 0, got $rc: $out"
    python3 - "$work/r/latest/results.json" <<'EOF_PY' || fail "the unsupported builds are not skipped with their reason: $out"
import json, sys
doc = json.load(open(sys.argv[1]))
by = {c["name"]: c for c in doc["cases"]}
for name, feature in (("needs_host_commands", "accelerationStructureHostCommands"),
                      ("needs_indirect_build", "accelerationStructureIndirectBuild")):
    c = by[name]
    assert c["verdict"] == "skipped", (name, c["verdict"])
    assert feature in c["reason"], (name, c["reason"])
    assert not c["builds"], (name, c["builds"])
assert by["smoke"]["verdict"] == "passed", by["smoke"]["verdict"]
EOF_PY
    ;;
  *)
    fail "unknown test $name"
    ;;
esac
echo "PASS: $name"
