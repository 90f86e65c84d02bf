#!/usr/bin/env python3
# cases/schema.json against the case loader, with a real JSON Schema validator (Debian's
# python3-jsonschema, draft 2020-12):
#   - every shipped case, and every file of tests/model/good_cases, is valid by both;
#   - every single-mistake copy of a base case made below, and every JSON file of
#     tests/model/bad_cases, is rejected by the loader (`asbench validate`, exit 2), and by the
#     schema unless its rule is one of the loader-only rules that cases/README.md lists (then the
#     schema must accept it, so that the list stays true);
#   - where the schema rejects a mutant, its most relevant error is at (or under) the value changed.
#   test_schema_mutants.py ASBENCH REPOSITORY_ROOT
import copy
import json
import os
import re
import subprocess
import sys
import tempfile

try:
    import jsonschema
except ImportError:
    sys.exit("python3-jsonschema is not installed (scripts/setup installs it)")

asbench, root = sys.argv[1], sys.argv[2]
cases_dir = os.path.join(root, "cases")
model_tests = os.path.join(root, "tests", "model")
failures = []


def fail(text):
    failures.append(text)


def loader_only_rules():
    text = open(os.path.join(cases_dir, "README.md"), encoding="utf-8").read()
    section = re.search(r"### Rules only the loader checks\n(.*?)\n## ", text, re.S)
    if not section:
        sys.exit("cases/README.md has no section 'Rules only the loader checks'")
    return set(re.findall(r"^- `(\w+)`:", section.group(1), re.M))


schema = json.load(open(os.path.join(cases_dir, "schema.json"), encoding="utf-8"))
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
loader_only = loader_only_rules()


def schema_errors(document):
    return list(validator.iter_errors(document))


def loader_accepts(folder):
    """The files of `folder` that `asbench validate` accepts (one run over the folder)."""
    done = subprocess.run([asbench, "validate", folder], capture_output=True, text=True, timeout=120)
    return {os.path.basename(line.split(": ok (")[0]) for line in done.stdout.splitlines() if ": ok (" in line}


# ---------------------------------------------------------------------------------------------
# Shipped and good cases: valid by both.
shipped = []
for top in (cases_dir, os.path.join(model_tests, "good_cases")):
    for folder, _, names in os.walk(top):
        shipped += [os.path.join(folder, n) for n in names if n.endswith(".json") and n != "schema.json"]
for path in sorted(shipped):
    errors = schema_errors(json.load(open(path, encoding="utf-8")))
    if errors:
        best = jsonschema.exceptions.best_match(errors)
        fail(f"{path}: the schema rejects a good case at /{'/'.join(map(str, best.absolute_path))}: {best.message[:200]}")
if subprocess.run([asbench, "validate", cases_dir], capture_output=True).returncode != 0:
    fail("asbench validate cases/ rejects a shipped case")

# ---------------------------------------------------------------------------------------------
# The base case: triangles and AABBs, two BLASes, a TLAS, explicit rays, an SBT; valid by both.
base = {
    "$schema": "../schema.json",
    "name": "mutant.base",
    "description": "the case every mutant is one mistake away from",
    "tier": "quick",
    "tags": ["a", "b"],
    "geometries": [
        {"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], "indices": [0, 1, 2, 1, 3, 2],
         "vertex_stride": 12},
        {"name": "box", "type": "aabbs", "boxes": [[-1, -1, -1, 1, 1, 1]], "stride": 24},
    ],
    "blases": [
        {"name": "tris", "geometries": ["tri"], "build_flags": ["prefer_fast_trace", "allow_compaction"], "compact": True},
        {"name": "boxes", "geometries": ["box"]},
    ],
    "tlas": {"instances": [{"blas": "tris", "mask": 255, "flags": ["force_opaque"]},
                           {"blas": "boxes", "sbt_offset": 1, "transform": {"translate": [5, 0, 0]}}],
             "build_flags": ["prefer_fast_trace"]},
    "ray_batches": [{"name": "down", "rays": [{"origin": [0.2, 0.2, 1], "direction": [0, 0, -1], "tmin": 0, "tmax": 10}],
                     "flags": ["opaque"]}],
    "sbt": {"hit_groups": [{}, {"intersection": True}]},
    "check": {"probes": ["hit"], "apis": ["pipeline"]},
}


def at(document, pointer):
    """The parent object or array of `pointer` and the last key."""
    parts = [int(p) if p.isdigit() else p for p in pointer.strip("/").split("/")]
    node = document
    for p in parts[:-1]:
        node = node[p]
    return node, parts[-1]


def set_(pointer, value):
    def apply(d):
        parent, key = at(d, pointer)
        if isinstance(parent, list) and key == len(parent):
            parent.append(value)
        else:
            parent[key] = value
    return apply


def delete(*pointers):
    def apply(d):
        for pointer in pointers:
            parent, key = at(d, pointer)
            del parent[key]
    return apply


def both(*changes):
    def apply(d):
        for change in changes:
            change(d)
    return apply


# (id, the pointer of the mistake, the loader-only rule or None, the change)
G, B, R = "/geometries", "/blases", "/ray_batches/0"
mutants = [
    ("name_with_space", "/name", None, set_("/name", "has space")),
    ("name_too_long", "/name", None, set_("/name", "n" * 129)),
    ("geometry_name_with_space", G + "/0/name", None,
     both(set_(G + "/0/name", "t r i"), set_(B + "/0/geometries/0", "t r i"))),
    ("tag_twice", "/tags", None, set_("/tags", ["a", "a"])),
    ("tier_unknown", "/tier", None, set_("/tier", "slow")),
    ("unknown_key", G + "/0", None, set_(G + "/0/colour", 1)),
    ("aabb_stride_28", G + "/1/stride", None, set_(G + "/1/stride", 28)),
    ("aabb_stride_16", G + "/1/stride", None, set_(G + "/1/stride", 16)),
    ("positions_with_generator", G + "/0", None, set_(G + "/0/generator", {"kind": "grid"})),
    ("boxes_with_generator", G + "/1", None, set_(G + "/1/generator", {"kind": "aabb_grid"})),
    ("triangles_without_source", G + "/0", None, delete(G + "/0/positions", G + "/0/indices")),
    ("vertex_stride_odd", G + "/0/vertex_stride", None, set_(G + "/0/vertex_stride", 13)),
    ("vertex_stride_below_format", G + "/0/vertex_stride", None, set_(G + "/0/vertex_stride", 8)),
    ("vertex_stride_not_component_multiple", G + "/0/vertex_stride", None, set_(G + "/0/vertex_stride", 14)),
    ("nan_y_vertex", G + "/0/positions/1/1", None, set_(G + "/0/positions/1/1", "nan")),
    ("transform_offset_not_16", G + "/0/range/transform_offset", None,
     both(set_(G + "/0/transform", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]), set_(G + "/0/range", {"transform_offset": 8}))),
    ("mesh_path_empty", G + "/0/mesh/path", None,
     both(delete(G + "/0/positions", G + "/0/indices"), set_(G + "/0/mesh", {"path": ""}))),
    ("fast_trace_with_fast_build", B + "/0/build_flags", None, set_(B + "/0/build_flags/2", "prefer_fast_build")),
    ("tlas_fast_trace_with_fast_build", "/tlas/build_flags", None, set_("/tlas/build_flags/1", "prefer_fast_build")),
    ("compact_without_allow_compaction", B + "/1", None, set_(B + "/1/compact", True)),
    ("updates_without_allow_update", B + "/0", None,
     set_(B + "/0/updates", [{"geometries": [{"geometry": "tri", "positions": [[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1]]}]}])),
    ("update_with_positions_and_deform", B + "/0/updates/0/geometries/0", None,
     both(set_(B + "/0/build_flags/2", "allow_update"),
          set_(B + "/0/updates", [{"geometries": [{"geometry": "tri", "positions": [[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1]],
                                                   "deform": {"kind": "wave"}}]}]))),
    ("mask_too_big", "/tlas/instances/0/mask", None, set_("/tlas/instances/0/mask", 256)),
    ("force_opaque_with_force_no_opaque", "/tlas/instances/0/flags", None,
     set_("/tlas/instances/0/flags/1", "force_no_opaque")),
    ("tmin_negative", R + "/rays/0/tmin", None, set_(R + "/rays/0/tmin", -1)),
    ("tmin_nan", R + "/rays/0/tmin", None, set_(R + "/rays/0/tmin", "nan")),
    ("tmax_minus_inf", R + "/rays/0/tmax", None, set_(R + "/rays/0/tmax", "-inf")),
    ("batch_tmin_negative", R + "/tmin", None,
     both(delete(R + "/rays"), set_(R + "/generator", {"kind": "ortho_grid", "width": 2, "height": 2}), set_(R + "/tmin", -1))),
    ("zero_direction", R + "/rays/0/direction", None, set_(R + "/rays/0/direction", [0, 0.0, -0.0])),
    ("infinite_direction", R + "/rays/0/direction", None, set_(R + "/rays/0/direction/2", "-inf")),
    ("nan_origin", R + "/rays/0/origin", None, set_(R + "/rays/0/origin/0", "nan")),
    ("rays_with_generator", R, None, set_(R + "/generator", {"kind": "ortho_grid", "width": 2, "height": 2})),
    ("ray_flags_opaque_no_opaque", R + "/flags", None, set_(R + "/flags/1", "no_opaque")),
    ("ray_flags_skip_both", R + "/flags", None, set_(R + "/flags", ["skip_triangles", "skip_aabbs"])),
    ("ray_flags_skip_and_cull", R + "/flags", None, set_(R + "/flags", ["skip_triangles", "cull_back_facing_triangles"])),
    ("ray_skip_triangles_pipeline_skip_aabbs", R, None,
     both(set_(R + "/flags", ["skip_triangles"]), set_(R + "/pipeline_flags", ["skip_aabbs"]))),
    ("ray_sbt_offset_16", R + "/sbt_offset", None, set_(R + "/sbt_offset", 16)),
    ("any_hit_action_without_any_hit", "/sbt/hit_groups/0", None, set_("/sbt/hit_groups/0/any_hit_action", "ignore")),
    ("no_probes", "/check/probes", None, set_("/check/probes", [])),
    ("no_apis", "/check/apis", None, set_("/check/apis", [])),
    ("include_empty_path", "/include/0", None, set_("/include", [""])),
    # Loader-only rules (cases/README.md).
    ("tmax_below_tmin", R + "/rays/0/tmax", "tmax_below_tmin",
     both(set_(R + "/rays/0/tmin", 2), set_(R + "/rays/0/tmax", 1))),
    ("singular_instance_transform", "/tlas/instances/1/transform", "singular_transform",
     set_("/tlas/instances/1/transform", {"scale": [1, 0, 1]})),
    ("singular_geometry_transform", G + "/0/transform", "singular_transform",
     set_(G + "/0/transform", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0])),
    ("duplicate_geometry_name", G + "/1/name", "duplicate_name", set_(G + "/1/name", "tri")),
    ("unknown_blas", "/tlas/instances/0/blas", "cross_reference", set_("/tlas/instances/0/blas", "nothing")),
    ("unknown_geometry_in_blas", B + "/1/geometries/0", "cross_reference", set_(B + "/1/geometries/0", "nothing")),
    ("inverted_box", G + "/1/boxes/0", "inverted_box", set_(G + "/1/boxes/0", [1, -1, -1, -1, 1, 1])),
    ("float_beyond_float32", R + "/rays/0/origin/0", "float32_range", set_(R + "/rays/0/origin/0", 1e39)),
    ("index_past_vertices", G + "/0/indices/5", "data_layout", set_(G + "/0/indices/5", 9)),
    ("blas_of_triangles_and_aabbs", B + "/0/geometries", "mixed_geometry_types", set_(B + "/0/geometries/1", "box")),
    ("miss_index_beyond_miss_shaders", R + "/miss_index", "sbt_reach", set_(R + "/miss_index", 3)),
    ("aabbs_without_intersection_group", "/tlas/instances/1/sbt_offset", "sbt_reach",
     set_("/tlas/instances/1/sbt_offset", 0)),
]

ids = [m[0] for m in mutants]
if len(set(ids)) != len(ids):
    fail("two mutants share an id")
if len(mutants) < 30:
    fail(f"only {len(mutants)} mutants; the corpus must have at least 30")
for mutant_id, _, rule, _ in mutants:
    if rule is not None and rule not in loader_only:
        fail(f"mutant {mutant_id}: rule {rule} is not in cases/README.md's list of loader-only rules {sorted(loader_only)}")

if schema_errors(base):
    fail("the base case is invalid by the schema: " + jsonschema.exceptions.best_match(schema_errors(base)).message)

with tempfile.TemporaryDirectory() as folder:
    json.dump(base, open(os.path.join(folder, "base.json"), "w"))
    documents = {}
    for mutant_id, pointer, rule, change in mutants:
        document = copy.deepcopy(base)
        change(document)
        document["name"] = document["name"] if mutant_id.startswith("name_") else "mutant." + mutant_id
        documents[mutant_id] = document
        json.dump(document, open(os.path.join(folder, mutant_id + ".json"), "w"), indent=1)
    accepted = loader_accepts(folder)
    if "base.json" not in accepted:
        fail("the loader rejects the base case: asbench validate " + os.path.join(folder, "base.json"))
    for mutant_id, pointer, rule, change in mutants:
        if mutant_id + ".json" in accepted:
            fail(f"mutant {mutant_id}: the loader accepts it")
        errors = schema_errors(documents[mutant_id])
        if rule is not None:
            if errors:
                fail(f"mutant {mutant_id}: the schema rejects it, but its rule {rule} is listed as loader-only")
            continue
        if not errors:
            fail(f"mutant {mutant_id}: the schema accepts it ({pointer})")
            continue
        best = jsonschema.exceptions.best_match(errors)
        where = "/" + "/".join(map(str, best.absolute_path))
        if not (where + "/").startswith(pointer.rstrip("/") + "/"):
            fail(f"mutant {mutant_id}: the schema reports it at {where}, not at {pointer}: {best.message[:160]}")

# ---------------------------------------------------------------------------------------------
# tests/model/bad_cases: each file that is JSON is rejected by the loader (test_case_loader.cpp
# checks its message) and by the schema, unless its rule is loader-only.
bad_case_rules = {
    "aabb_without_intersection_group": "sbt_reach", "hit_group_beyond_sbt": "sbt_reach", "miss_index_beyond": "sbt_reach",
    "duplicate_geometry_name": "duplicate_name", "duplicate_key": "duplicate_key", "float_out_of_range": "float32_range",
    "generator_target_missing": "cross_reference", "instance_missing_blas_many": "cross_reference",
    "unknown_blas_name": "cross_reference", "unknown_geometry_in_blas": "cross_reference",
    "include_error": "include", "include_missing_file": "include", "index_past_vertices": "data_layout",
    "index_too_big_for_uint16": "data_layout", "index_type_without_indices": "data_layout",
    "primitive_offset_alignment_indexed": "data_layout", "primitive_offset_alignment_nonindexed": "data_layout",
    "range_past_data": "data_layout", "inverted_aabb": "inverted_box", "mixed_types_in_blas": "mixed_geometry_types",
    "singular_geometry_transform": "singular_transform", "singular_instance_transform": "singular_transform",
    "tmax_less_than_tmin": "tmax_below_tmin", "update_positions_count": "update_vertex_count",
    "expect_exact_any_hit_without_no_duplicate": "stated_expectation", "expect_hit_kind_with_ray_query": "stated_expectation",
    "expect_skip_closest_hit_t": "stated_expectation", "expect_t_outside_interval": "stated_expectation",
    "launch_size_not_ray_count": "launch_size", "launch_with_ray_query": "launch_api",
    "per_ray_miss_index_masked_beyond": "sbt_reach", "per_ray_sbt_offset_beyond": "sbt_reach",
    "positions_default_blas": "build_flag_needed", "positions_without_data_access": "build_flag_needed",
    "query_readback_compacted_without_allow_compaction": "build_flag_needed",
}
bad_dir = os.path.join(model_tests, "bad_cases")
checked = []
for name in sorted(os.listdir(bad_dir)):
    if not name.endswith(".json"):
        continue
    stem = name[:-5]
    try:
        document = json.load(open(os.path.join(bad_dir, name), encoding="utf-8"))
    except ValueError:
        continue  # not JSON: the loader's syntax errors (`syntax`), which test_case_loader.cpp checks
    rule = bad_case_rules.get(stem)
    if rule is not None and rule not in loader_only:
        fail(f"bad case {stem}: rule {rule} is not in cases/README.md's loader-only list")
    errors = schema_errors(document)
    if rule is None and not errors:
        fail(f"bad case {stem}: the schema accepts it (add the rule to make_schema.py, or list it as loader-only)")
    if rule is not None and errors:
        fail(f"bad case {stem}: the schema rejects it, but it is listed as loader-only ({rule})")
    checked.append(os.path.join(bad_dir, name))
done = subprocess.run([asbench, "validate"] + checked, capture_output=True, text=True, timeout=120)
for line in done.stdout.splitlines():
    if ": ok (" in line:
        fail("the loader accepts the bad case " + line.split(": ok (")[0])

for line in failures:
    print("FAIL:", line)
print(f"{len(shipped)} good files, {len(mutants)} mutants ({sum(1 for m in mutants if m[2])} loader-only), "
      f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
