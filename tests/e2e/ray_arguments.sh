#!/usr/bin/env bash
# Per-ray and raw traceRayEXT arguments (cases/README.md "per_ray", "raw_arguments").
#   ray_arguments.sh ASBENCH SOURCE_DIR TEST_NAME
# ray_arguments_cases_pass: the quick-tier cases pass under the validation layer, every ray judged
#   with its own arguments and gl_CullMaskEXT compared where maintenance1 is present.
# ray_arguments_mutation_caught: asbench_testing's ASBENCH_TEST_CORRUPT_RAY_ARGUMENT traces one
#   ray with one argument changed on the device side only; the case fails on that ray, by the rule
#   that argument answers to, and on no other ray.
source "$(dirname "$0")/../asbench_script.sh"

case "$name" in
ray_arguments_cases_pass)
  run run "$src/cases/quick/rays_per_ray_arguments.json" "$src/cases/quick/rays_raw_arguments.json" \
    --validate --no-baseline --reports "$work/r" --cache-dir "$work/c"
  [ "$rc" -eq 0 ] || fail "the per-ray cases must pass under --validate, exit $rc: $out"
  check_results "$work/r/latest/results.json" '
for name in ("rays.per_ray_arguments", "rays.raw_arguments"):
    c = by[name]
    check(c["verdict"] == "passed", name, c["verdict"], c.get("reason"))
    check(not c.get("validation_messages"), name, c.get("validation_messages"))
    for b in c["batches"]:
        check(b["rays_checked"] == b["rays"] and b["rays_skipped_undefined"] == 0, name, b["batch"], b["rays_checked"])
        check(b["failures"] == 0, name, b["batch"], b["failures_by_rule"])
    check(c["facts"].get("covers:control:per_ray_arguments") == "yes" or name == "rays.raw_arguments", name)
    check(c["facts"].get("covers:control:raw_arguments") == "yes" or name == "rays.per_ray_arguments", name)
'
  ;;
ray_arguments_mutation_caught)
  [ -n "${ASBENCH_TESTING:-}" ] || fail "ASBENCH_TESTING (the asbench_testing binary) is not set"
  # One instance (mask 1) of one triangle, four hit groups, two miss shaders; rays 0 and 1 hit
  # (SBT offsets 0 and 1: groups 0 and 1), rays 2 and 3 miss by their cull mask 0 (miss shaders 0
  # and 1).
  cat >"$work/case.json" <<'JSON'
{
  "name": "rays.argument_mutation",
  "geometries": [{"name": "tri", "positions": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]}],
  "tlas": {"instances": [{"blas": "tri", "mask": 1}]},
  "ray_batches": [{"name": "four", "rays": [{"origin": [0, 0, 1], "direction": [0, 0, -1]}, {"origin": [0.1, 0, 1], "direction": [0, 0, -1]},
                                        {"origin": [0, 0.1, 1], "direction": [0, 0, -1]}, {"origin": [0.1, 0.1, 1], "direction": [0, 0, -1]}],
                   "per_ray": {"cull_mask": [1, 1, 0, 0], "sbt_offset": [0, 1], "miss_index": [0, 1]}}],
  "sbt": {"hit_groups": [{}, {}, {}, {}], "miss_shaders": 2},
  "check": {"probes": ["hit", "builtins"]}
}
JSON
  run run "$work/case.json" --no-baseline --reports "$work/r0" --cache-dir "$work/c"
  [ "$rc" -eq 0 ] || fail "the untampered case must pass, exit $rc: $out"
  for spec in "sbt_offset:0:R5.6 SBT hit group" "cull_mask:1:R5.5 miss" "miss_index:3:R5.6 SBT miss index" \
              "cull_mask:2:R3 instance mask"; do
    field=${spec%%:*}; rest=${spec#*:}; ray=${rest%%:*}; rule=${rest#*:}
    out=$(ASBENCH_TEST_CORRUPT_RAY_ARGUMENT="$field:$ray" "$ASBENCH_TESTING" run "$work/case.json" --no-baseline \
      --reports "$work/r-$field-$ray" --cache-dir "$work/c" 2>&1)
    rc=$?
    [ "$rc" -eq 1 ] || fail "$field of ray $ray changed on the device must exit 1, got $rc: $out"
    check_results "$work/r-$field-$ray/latest/results.json" "
c = by['rays.argument_mutation']
check(c['verdict'] == 'failed', c['verdict'])
bad = [m for b in c['batches'] for m in b['first_mismatches'] if m['severity'] == 'failure']
check(any(m['ray'] == $ray and m['rule'] == '$rule' for m in bad), '$field', $ray, '$rule', bad)
check(all(m['ray'] == $ray for m in bad), 'only ray $ray fails', bad)
"
  done
  ;;
*) fail "unknown test $name" ;;
esac
