#!/usr/bin/env python3
# Writes cases/schema.json: the object definitions below plus one $defs entry per generator use,
# read from the table in harness/model/generator_specs.cpp. Run it after changing the table or the
# loader's keys; tests/model/test_schema.cpp checks that the schema and the loader agree.
#   python3 tests/model/tools/make_schema.py [repository root]
import re, json
import os, sys
root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..', '..')
src=open(os.path.join(root, 'harness/model/generator_specs.cpp')).read()
big=1e30
def ev(x):
    x=x.strip()
    x=x.replace('big','1e30')
    m=re.fullmatch(r'1 << (\d+)',x)
    if m: return 1<<int(m.group(1))
    v=float(x)
    return int(v) if v.is_integer() and abs(v)<1e15 else v
params={}
for m in re.finditer(r'constexpr std::array (\w+)\{(.*?)\n\};', src, re.S):
    name=m.group(1); body=m.group(2)
    ps=[]
    # P{...} entries, or NAME[i]: entry i of an earlier array; a description may be split into
    # adjacent string literals.
    entry=r'P\{"(\w+)",\s*([^,]+),\s*([^,]+),\s*([^,]+),\s*(true|false),\s*(true|false),\s*((?:"[^"]*"\s*)+)\}|(\w+)\[(\d+)\]'
    for pm in re.finditer(entry, body):
        if pm.group(8):
            ps.append(params[pm.group(8)][int(pm.group(9))])
            continue
        desc=''.join(re.findall(r'"([^"]*)"', pm.group(7)))
        ps.append(dict(name=pm.group(1),min=ev(pm.group(2)),max=ev(pm.group(3)),default=ev(pm.group(4)),integer=pm.group(5)=='true',required=pm.group(6)=='true',desc=desc))
    params[name]=ps
specs=[]
for m in re.finditer(r'GeneratorSpec\{GeneratorUse::(\w+),\s*"(\w+)",\s*"([^"]*)",\s*(\w+)\}', src):
    specs.append((m.group(1),m.group(2),m.group(3),params[m.group(4)]))
defname={'triangles':'triangle_generator','aabbs':'aabb_generator','rays':'ray_generator','instances':'instance_generator_call','deformation':'deformation_generator','motion':'motion_generator'}
defs={}
for use,dn in defname.items():
    alts=[]
    for u,kind,desc,ps in specs:
        if u!=use: continue
        props={"kind":{"enum":[kind]},"seed":{"type":"integer","minimum":0,"description":"random seed (default 1)"}}
        if use=='rays' and kind.startswith('at_'):
            props["geometry"]={"type":"string","description":"name of the geometry aimed at (default: the first geometry)"}
        for p in ps:
            d={"type":"integer" if p['integer'] else "number","minimum":p['min'],"maximum":p['max'],"default":p['default'],"description":p['desc']}
            props[p['name']]=d
        alt={"type":"object","description":desc,"properties":props,"required":["kind"]+[p['name'] for p in ps if p['required']],"additionalProperties":False}
        alts.append(alt)
    defs[dn]={"oneOf":alts}
gen=defs

def ref(n): return {"$ref":"#/$defs/"+n}
def enum_list(values, desc=None):
    d={"type":"array","items":{"enum":values}}
    if desc: d["description"]=desc
    return d
name={"$ref":"#/$defs/name"}
schema_ref={"type":"string","description":"the path or URL of this schema, for editors; the loader ignores its value"}
u32={"type":"integer","minimum":0,"maximum":4294967295}
num_special={"oneOf":[{"type":"number"},{"enum":["nan","inf","-inf"]}]}
vec3={"type":"array","items":{"type":"number"},"minItems":3,"maxItems":3}
vec3s={"type":"array","items":ref("special_number"),"minItems":3,"maxItems":3}
# An inline array, or an object naming a binary file (an array's "items" and rules keep their place).
def or_binary(array):
    return dict(array,type=["array","object"],**{"if":{"type":"object"},"then":ref("binary_array")})
def obj(props, required=(), desc=None):
    d={"type":"object","properties":props,"additionalProperties":False}
    if required: d["required"]=list(required)
    if desc: d["description"]=desc
    return d
build_flags=enum_list(["allow_update","allow_compaction","prefer_fast_trace","prefer_fast_build","low_memory","allow_data_access"],"VkBuildAccelerationStructureFlagBitsKHR names (default [\"prefer_fast_trace\"])")
instance_fields={
 "transform":ref("instance_transform"),
 "custom_index":{"type":"integer","minimum":0,"maximum":16777215,"description":"24 bits (default 0)"},
 "mask":{"type":"integer","minimum":0,"maximum":255,"description":"8 bits (default 255)"},
 "sbt_offset":{"type":"integer","minimum":0,"maximum":16777215,"description":"24 bits (default 0)"},
 "flags":enum_list(["triangle_facing_cull_disable","triangle_flip_facing","force_opaque","force_no_opaque"]),
 "blas":{"oneOf":[name,{"type":"null"}],"description":"BLAS name, or null for an inactive instance (default: the only BLAS)"},
}
defs={
 "name":{"type":"string","description":"1 to 128 of A-Z a-z 0-9 _ - ."},
 "special_number":num_special,
 "binary_array":obj({"file":{"type":"string","minLength":1,"description":"a .npy file, or raw little-endian bytes (then dtype and shape are needed); relative to the case file"},
   "dtype":{"enum":["float32","uint32","uint16"]},"shape":{"type":"array","items":u32,"minItems":1,"maxItems":2},
   "sha256":{"type":"string","pattern":"^[0-9a-f]{64}$","description":"SHA-256 of the whole file"},
   "xxh3_128":{"type":"string","pattern":"^[0-9a-f]{32}$","description":"XXH3-128 of the whole file (xxh128sum)"}},
   required=["file"],desc="an array read from a binary file (cases/README.md, \"Binary arrays\")"),
 "matrix3x4":{"oneOf":[{"type":"array","items":{"type":"number"},"minItems":12,"maxItems":12},
                       {"type":"array","items":{"type":"array","items":{"type":"number"},"minItems":4,"maxItems":4},"minItems":3,"maxItems":3}],
              "description":"row-major 3x4: 12 numbers or 3 rows of 4"},
 "instance_transform":{"oneOf":[ref("matrix3x4"),ref("transform_parts")]},
 "transform_parts":obj({"translate":vec3,"rotate_degrees":dict(vec3,description="XYZ Euler angles: about x first, then y, then z"),
                        "scale":{"oneOf":[{"type":"number"},vec3]}},desc="translate * rotate * scale"),
 "case":obj({
   "$schema":schema_ref,"name":name,"description":{"type":"string"},"tags":{"type":"array","items":name},
   "tier":{"enum":["quick","full","stress","perf"]},
   "requires":enum_list(["ray_tracing_pipeline","ray_query","position_fetch","ray_tracing_maintenance1","primitive_culling","host_commands","indirect_build"]),
   "include":{"type":"array","items":{"type":"string"},"description":"files whose geometries, blases, tlas.instances and ray_batches come first"},
   "geometries":{"type":"array","items":ref("geometry")},
   "blases":{"type":"array","items":ref("blas")},
   "tlas":ref("tlas"),
   "ray_batches":{"type":"array","items":ref("ray_batch")},
   "sbt":ref("sbt"),"check":ref("check"),"stress":ref("stress")}, desc="an asbench case"),
 "include_file":obj({"$schema":schema_ref,"include":{"type":"array","items":{"type":"string"}},
   "geometries":{"type":"array","items":ref("geometry")},"blases":{"type":"array","items":ref("blas")},
   "tlas":ref("include_tlas"),"ray_batches":{"type":"array","items":ref("ray_batch")}},desc="a file named by include"),
 "include_tlas":obj({"instances":{"type":"array","items":ref("instance_entry")}}),
 "geometry":{"oneOf":[ref("triangle_geometry"),ref("aabb_geometry")]},
 "triangle_geometry":obj({
   "name":name,"type":{"enum":["triangles"]},
   "positions":or_binary({"type":"array","items":vec3s}),
   "indices":or_binary({"type":"array","items":{"type":"integer","minimum":0,"maximum":4294967295}}),
   "generator":ref("triangle_generator"),"mesh":ref("mesh"),
   "vertex_format":{"enum":["r32g32b32_sfloat","r32g32_sfloat","r16g16b16a16_sfloat","r16g16b16a16_snorm","r16g16_sfloat","r16g16_snorm",
     "r32g32b32a32_sfloat","r16g16b16_sfloat","r16g16b16a16_unorm","r16g16_unorm","r8g8b8a8_unorm","r8g8b8a8_snorm",
     "r8g8_unorm","r8g8_snorm","a2b10g10r10_unorm_pack32"],
     "description":"the first six every device supports; the others where the device gives the format VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR (else the case is skipped)"},
   "vertex_stride":dict(u32,description="bytes; 0: packed"),
   "padding_byte":{"type":"integer","minimum":0,"maximum":255,"description":"the byte of every padding byte: range offsets, first_vertex * stride, stride tails (default 127, 0x7f)"},
   "index_type":{"enum":["uint16","uint32","none"]},
   "transform":ref("matrix3x4"),
   "flags":enum_list(["opaque","no_duplicate_any_hit"]),
   "order":{"enum":["as_generated","spatially_sorted","shuffled"]},
   "order_seed":{"type":"integer","minimum":0},
   "range":ref("triangle_range")},required=["name"]),
 "aabb_geometry":dict(obj({
   "name":name,"type":{"enum":["aabbs"]},
   "boxes":{"type":"array","items":{"type":"array","items":ref("special_number"),"minItems":6,"maxItems":6}},
   "generator":ref("aabb_generator"),"shape":{"enum":["box","sphere","reports"]},
   "reports":{"type":"array","items":{"type":"array","items":ref("procedural_report")},
     "description":"shape reports: per box (or one list for every box), the reports the intersection shader issues in order"},
   "stride":{"type":"integer","minimum":24,"maximum":4294967295},
   "flags":enum_list(["opaque","no_duplicate_any_hit"]),
   "range":ref("aabb_range")},required=["name"]),anyOf=[{"required":["type"]},{"required":["boxes"]}]),
 "procedural_report":obj({"t":{"type":"number"},"hit_kind":{"type":"integer","minimum":0,"maximum":255},
   "after_any_hit":{"enum":["accept","ignore","terminate"]}},required=["t"]),
 "mesh":obj({"path":{"type":"string"},"mesh":{"type":"string"},
   "optional":{"type":"boolean","description":"a file another package installs: absent, the case is skipped (--require-all: failed)"}},required=["path"]),
 "triangle_range":obj({"primitive_count":u32,"primitive_offset":u32,"first_vertex":u32,"transform_offset":u32}),
 "aabb_range":obj({"primitive_count":u32,"primitive_offset":u32}),
 "blas":obj({"name":name,"geometries":{"type":"array","items":name},"build_flags":build_flags,
   "compact":{"type":"boolean"},"serialize":{"type":"boolean"},"updates":{"type":"array","items":ref("update_step")},
   "clone":{"type":"boolean","description":"a CLONE copy, traced in place of the BLAS"},
   "create_generic":{"type":"boolean","description":"created as VK_ACCELERATION_STRUCTURE_TYPE_GENERIC_KHR, built as bottom level"},
   "geometry_pointers":{"type":"boolean","description":"geometries passed through ppGeometries"},
   "update_out_of_place":{"type":"boolean","description":"each update into a second structure; the source is kept and traced"},
   "shared_buffer":{"type":"boolean","description":"placed at a non-zero 256-aligned offset of one buffer shared by the case's structures, filled with garbage first"}},required=["name","geometries"]),
 "update_step":obj({"geometries":{"type":"array","items":ref("geometry_update")}},required=["geometries"]),
 "geometry_update":obj({"geometry":name,"positions":or_binary({"type":"array","items":vec3s}),"deform":ref("deformation_generator"),
   "transform":dict(ref("matrix3x4"),description="new values of the geometry transform (the geometry must have one)")},required=["geometry"]),
 "tlas":obj({"instances":{"type":"array","items":ref("instance_entry")},"build_flags":build_flags,
   "frames":{"type":"array","items":ref("frame")},"frames_as_update":{"type":"boolean"},
   "compact":{"type":"boolean","description":"a compaction copy (needs allow_compaction), traced"},
   "serialize":{"type":"boolean","description":"serialization round trip with the header's BLAS handles checked and patched, traced"},
   "clone":{"type":"boolean","description":"a CLONE copy, traced"},
   "create_generic":{"type":"boolean","description":"created as VK_ACCELERATION_STRUCTURE_TYPE_GENERIC_KHR, built as top level"},
   "instance_pointers":{"type":"boolean","description":"instances passed through arrayOfPointers"},
   "primitive_offset":{"type":"integer","minimum":0,"maximum":1048576,"description":"bytes (a multiple of 16) before the instances (or their pointers): the build range's primitiveOffset"},
   "shared_buffer":{"type":"boolean","description":"placed at a non-zero 256-aligned offset of one buffer shared by the case's structures, filled with garbage first"},
   "instances_written_late":{"type":"boolean","description":"the instance data written after the first build was recorded, before its submission (zeros when recorded)"}}),
 "instance_entry":{"oneOf":[ref("instance"),ref("instance_generator")]},
 "instance":obj(instance_fields),
 "instance_generator":obj(dict(instance_fields,generator=ref("instance_generator_call")),required=["generator"]),
 "frame":dict(obj({"motion":ref("motion_generator"),"instances":{"type":"array","items":ref("instance_change")}}),
   anyOf=[{"required":["motion"]},{"required":["instances"]}]),
 "instance_change":obj({"instance":dict(u32,description="index of an instance of the TLAS, generated ones counted"),
   "transform":ref("instance_transform"),"custom_index":instance_fields["custom_index"],"mask":instance_fields["mask"],
   "sbt_offset":instance_fields["sbt_offset"],"flags":instance_fields["flags"],
   "blas":dict(name,description="another BLAS; an active instance stays active")},required=["instance"]),
 "ray_batch":obj({"name":name,"rays":or_binary({"type":"array","items":ref("ray")}),"generator":ref("ray_generator"),
   "tmin":ref("special_number"),"tmax":ref("special_number"),
   "flags":enum_list(["opaque","no_opaque","terminate_on_first_hit","skip_closest_hit_shader","cull_back_facing_triangles","cull_front_facing_triangles","cull_opaque","cull_no_opaque","skip_triangles","skip_aabbs"]),
   "cull_mask":dict(u32,description="8 bits are used; above 255 only with raw_arguments"),
   "sbt_offset":dict(u32,description="4 bits are used; above 15 only with raw_arguments"),
   "sbt_stride":dict(u32,description="4 bits are used; above 15 only with raw_arguments"),
   "miss_index":dict(u32,description="16 bits are used; above 65535 only with raw_arguments"),
   "raw_arguments":{"type":"boolean","description":"cull_mask, sbt_offset, sbt_stride and miss_index may carry bits above their widths, which the device must ignore"},
   "per_ray":ref("per_ray"),
   "pipeline_flags":enum_list(["skip_triangles","skip_aabbs"]),
   "launch":ref("launch"),"expect":ref("expectation")}),
 "per_ray":dict(obj({"flags":{"type":"array","minItems":1,"maxItems":4096,"items":ref("ray_flags")},
     **{k:{"type":"array","minItems":1,"maxItems":4096,"items":u32} for k in ("cull_mask","sbt_offset","sbt_stride","miss_index")},
     "seed":{"type":"integer","minimum":0,"description":"a seeded choice per ray and list instead of cycling"}},
     desc="arguments that differ per ray: ray i takes element i mod each list's size, or a seeded choice"),
   anyOf=[{"required":[k]} for k in ("flags","cull_mask","sbt_offset","sbt_stride","miss_index")]),
 "ray_flags":enum_list(["opaque","no_opaque","terminate_on_first_hit","skip_closest_hit_shader","cull_back_facing_triangles","cull_front_facing_triangles","cull_opaque","cull_no_opaque","skip_triangles","skip_aabbs"]),
 "launch":obj({"command":{"enum":["trace_rays","indirect","indirect2"],"description":"vkCmdTraceRaysKHR, vkCmdTraceRaysIndirectKHR or vkCmdTraceRaysIndirect2KHR (default trace_rays)"},
     "size":{"type":"array","items":{"type":"integer","minimum":0,"maximum":16777216},"minItems":3,"maxItems":3,
       "description":"[width, height, depth]; the product is the ray count, or a 0 makes a zero-sized launch"},
     "acceleration_structure":{"enum":["tlas","null"],"description":"the case's TLAS (default), or a null descriptor (VK_EXT_robustness2 nullDescriptor): every ray must miss"}},
     desc="how the batch is launched (default: vkCmdTraceRaysKHR over its own layout, depth 1)"),
 "ray":obj({"origin":vec3s,"direction":vec3s,"tmin":ref("special_number"),"tmax":ref("special_number"),
   "expect":ref("expectation")}),
 "expectation":obj({"outcome":{"enum":["hit","miss"]},"t":{"type":"number"},
   "t_tolerance":{"type":"number","minimum":0,"description":"absolute (default 1e-5 * max(1, |t|))"},
   "instance":{"type":"integer","minimum":0,"maximum":16777215},
   "custom_index":{"type":"integer","minimum":0,"maximum":16777215},
   "geometry":{"type":"integer","minimum":0,"maximum":16777215},"primitive":u32,
   "hit_kind":{"oneOf":[{"type":"integer","minimum":0,"maximum":255},{"enum":["front_facing","back_facing"]}],
     "description":"pipeline only; 254/255 front/back-facing triangles, otherwise what an intersection shader reported"},
   "any_hit_count":{"oneOf":[u32,obj({"at_least":u32},required=["at_least"])],
     "description":"exact only where every geometry is no_duplicate_any_hit (or 0)"},
   "miss_index":{"type":"integer","minimum":0,"maximum":65535},
   "barycentric_u":{"type":"number"},"barycentric_v":{"type":"number"},
   "barycentric_tolerance":{"type":"number","minimum":0,"description":"absolute (default 1e-5)"}},
   desc="stated expectations, checked beside the reference (cases/README.md)"),
 "sbt":obj({"hit_groups":{"type":"array","items":ref("hit_group")},"miss_shaders":{"type":"integer","minimum":1,"maximum":65536}}),
 "hit_group":obj({"closest_hit":{"type":"boolean"},"any_hit":{"type":"boolean"},
   "any_hit_action":{"enum":["accept","ignore","terminate","ignore_even_primitives"]},"intersection":{"type":"boolean"}}),
 "check":obj({"probes":enum_list(["hit","builtins","any_hit_log","positions"]),"apis":enum_list(["pipeline","ray_query","ray_query@fragment","ray_query@vertex","ray_query@raygen","ray_query@closest_hit"]),
   "timed":enum_list(["blas_build","tlas_build","compaction","update","trace","serialization","reference","copy"]),
   "reference_sample":{"type":"integer","minimum":1,"maximum":4294967295},"tolerances":ref("tolerances"),
   "any_hit_log_capacity":{"type":"integer","minimum":1,"maximum":1024,
     "description":"entries of each ray's any_hit_log (default 16); a ray with more invocations fails as a log overflow"},
   "isolated_timings":{"type":"boolean","description":"beside each steady-state timing, the figure of one operation after the device idled"},
   "regression_threshold":{"type":"number","exclusiveMinimum":0,"maximum":10,
     "description":"relative change of a timing that counts as a regression, replacing the device class's"},
   "query_readback":enum_list(["compacted_size","serialization_size","size","serialization_bottom_level_pointers"],
     "each query read through vkGetQueryPoolResults and vkCmdCopyQueryPoolResults in 32/64 bits, with and without WAIT and WITH_AVAILABILITY")}),
 "precision_ulps":obj({f:{"type":"number","exclusiveMinimum":0} for f in ("t","barycentrics","object_ray","matrices")},
   desc="the series' precision class: per field group a threshold in fp32 ulps (docs/oracle.md, R2.4)"),
 "stress":obj({"series":name,"x":{"type":"number"},
   "precision_ulps":ref("precision_ulps")},
   required=["series","x"],
   desc="a point of a stress series: metrics stress:<series>/<what>:<x> are plotted against x"),
 "tolerances":obj({"k_pos":{"type":"number","minimum":1,"maximum":1e6},"t_abs":{"type":"number","minimum":0,"maximum":1e30},
   "bary_abs":{"type":"number","minimum":0,"maximum":1},"strict":{"type":"boolean"}}),
}
defs.update(gen)

# The loader's rules beyond the shapes above, every one JSON Schema can express, applied by path
# into $defs ("def/properties/key") so that the definitions above stay one line a key and new keys
# merge without touching this table. Plain keywords are set on the target; conditions (oneOf,
# not, if/then) are appended to its allOf. The rules only the loader checks are listed in
# cases/README.md ("Rules only the loader checks"); tests/model/test_schema_mutants.py holds the
# schema and the loader to both lists.
from itertools import combinations
def contains(value): return {"contains":{"const":value}}
def at_most_one(values):
    return {"not":{"anyOf":[{"allOf":[contains(a),contains(b)]} for a,b in combinations(values,2)]}}
def exactly_one_key(keys):
    return {"oneOf":[{"required":[k]} for k in keys]}
def needs_flag(key, when, flag):
    return {"if":dict(when,required=[key]),"then":{"required":["build_flags"],"properties":{"build_flags":contains(flag)}}}
def forbid_pair(key1, value1, key2, value2):
    return {"not":{"required":[key1,key2],"properties":{key1:contains(value1),key2:contains(value2)}}}
non_negative={"minimum":0,"not":{"enum":["nan","-inf"]}}
defs=json.loads(json.dumps(defs))  # the definitions above share dicts (vec3s, ...): a rule changes one place
conditions={"oneOf","anyOf","not","if"}
# (name, bytes, component bytes) of each vertex format, as harness/model/load_tables.hpp; the first is the default.
vertex_formats=[("r32g32b32_sfloat",12,4),("r32g32_sfloat",8,4),("r16g16b16a16_sfloat",8,2),
                ("r16g16b16a16_snorm",8,2),("r16g16_sfloat",4,2),("r16g16_snorm",4,2),
                ("r32g32b32a32_sfloat",16,4),("r16g16b16_sfloat",6,2),("r16g16b16a16_unorm",8,2),("r16g16_unorm",4,2),
                ("r8g8b8a8_unorm",4,1),("r8g8b8a8_snorm",4,1),("r8g8_unorm",2,1),("r8g8_snorm",2,1),
                ("a2b10g10r10_unorm_pack32",4,4)]
def stride_fits(format_name, size, component, default):
    given={"required":["vertex_format"],"properties":{"vertex_format":{"const":format_name}}}
    when={"anyOf":[given,{"not":{"required":["vertex_format"]}}]} if default else given
    return {"if":when,"then":{"properties":{"vertex_stride":{"anyOf":[{"const":0},{"minimum":size,"multipleOf":component}]}}}}
widths={"cull_mask":255,"sbt_offset":15,"sbt_stride":15,"miss_index":65535}  # without raw_arguments
rules=[
 ("name",{"pattern":"^[A-Za-z0-9_.-]{1,128}$","minLength":1,"maxLength":128}),
 ("case/properties/tags",{"uniqueItems":True}),
 ("case/properties/include/items",{"minLength":1}),
 ("include_file/properties/include/items",{"minLength":1}),
 ("mesh/properties/path",{"minLength":1}),
 ("triangle_geometry",exactly_one_key(["positions","generator","mesh"])),
 ("binary_array",exactly_one_key(["sha256","xxh3_128"])),
]+[("triangle_geometry",stride_fits(n,b,c,i==0)) for i,(n,b,c) in enumerate(vertex_formats)]+[
 ("triangle_geometry/properties/positions/items",
  {"if":{"prefixItems":[{"not":{"const":"nan"}}]},"then":{"prefixItems":[{},{"not":{"const":"nan"}},{"not":{"const":"nan"}}]}}),
 ("triangle_range/properties/transform_offset",{"multipleOf":16}),
 ("aabb_geometry",exactly_one_key(["boxes","generator"])),
 ("aabb_geometry/properties/stride",{"multipleOf":8}),
 ("blas/properties/build_flags",at_most_one(["prefer_fast_trace","prefer_fast_build"])),
 ("tlas/properties/build_flags",at_most_one(["prefer_fast_trace","prefer_fast_build"])),
 ("blas",needs_flag("compact",{"properties":{"compact":{"const":True}}},"allow_compaction")),
 ("blas",needs_flag("updates",{"properties":{"updates":{"minItems":1}}},"allow_update")),
 ("tlas",needs_flag("compact",{"properties":{"compact":{"const":True}}},"allow_compaction")),
 ("tlas/properties/primitive_offset",{"multipleOf":16}),
 ("blas",{"if":{"required":["update_out_of_place"],"properties":{"update_out_of_place":{"const":True}}},
          "then":{"required":["updates"],"properties":{"updates":{"minItems":1}}}}),
 ("expectation",{"if":{"required":["outcome"],"properties":{"outcome":{"const":"miss"}}},
                 "then":{"not":{"anyOf":[{"required":[k]} for k in ("t","instance","custom_index","geometry","primitive",
                                                                   "hit_kind","barycentric_u","barycentric_v")]}}}),
 ("tlas",needs_flag("frames_as_update",{"properties":{"frames_as_update":{"const":True}}},"allow_update")),
 ("instance/properties/flags",at_most_one(["force_opaque","force_no_opaque"])),
 ("instance_generator/properties/flags",at_most_one(["force_opaque","force_no_opaque"])),
 ("geometry_update",{"not":{"required":["positions","deform"]}}),
 ("geometry_update",{"anyOf":[{"required":[k]} for k in ("positions","deform","transform")]}),
 ("ray_batch",exactly_one_key(["rays","generator"])),
 ("ray_batch/properties/flags",at_most_one(["opaque","no_opaque","cull_opaque","cull_no_opaque"])),
 ("ray_batch/properties/flags",at_most_one(["skip_triangles","skip_aabbs"])),
 ("ray_batch/properties/flags",at_most_one(["skip_triangles","cull_back_facing_triangles","cull_front_facing_triangles"])),
 ("ray_batch",forbid_pair("flags","skip_triangles","pipeline_flags","skip_aabbs")),
 ("ray_batch",forbid_pair("flags","skip_aabbs","pipeline_flags","skip_triangles")),
 ("ray_batch",{"if":{"not":{"required":["raw_arguments"],"properties":{"raw_arguments":{"const":True}}}},
   "then":{"properties":dict({k:{"maximum":m} for k,m in widths.items()},
                             per_ray={"properties":{k:{"items":{"maximum":m}} for k,m in widths.items()}})}}),
 ("ray_flags",at_most_one(["opaque","no_opaque","cull_opaque","cull_no_opaque"])),
 ("ray_flags",at_most_one(["skip_triangles","skip_aabbs"])),
 ("ray_flags",at_most_one(["skip_triangles","cull_back_facing_triangles","cull_front_facing_triangles"])),
 ("ray_batch/properties/tmin",non_negative),
 ("ray_batch/properties/tmax",non_negative),
 ("ray/properties/tmin",non_negative),
 ("ray/properties/tmax",non_negative),
 ("ray/properties/origin",{"not":{"contains":{"type":"string"}}}),
 ("ray/properties/direction",{"not":{"anyOf":[{"items":{"const":0}},{"contains":{"type":"string"}}]}}),
 ("hit_group",{"if":{"required":["any_hit_action"]},"then":{"required":["any_hit"],"properties":{"any_hit":{"const":True}}}}),
 ("check/properties/probes",{"minItems":1}),
 ("check/properties/apis",{"minItems":1}),
 ("check",{"if":{"required":["any_hit_log_capacity"]},
           "then":{"required":["probes"],"properties":{"probes":{"contains":{"const":"any_hit_log"}}}}}),
]
for path, extra in rules:
    target=defs
    for part in path.split('/'): target=target[part]
    for key, value in extra.items():
        if key in conditions or key in ("then","else"):
            continue
        assert key not in target, path+": "+key+" is set twice"
        target[key]=value
    condition={k:v for k,v in extra.items() if k in conditions or k in ("then","else")}
    if condition:
        target.setdefault("allOf",[]).append(condition)

# A geometry is AABBs when it says so ("type": "aabbs") or has "boxes", else triangles; an instance
# entry with "generator" is an instance generator, else an instance; a file with
# a key only cases have is a case, else it may be an included file. Deciding by a property first,
# instead of an anyOf of the alternatives, makes a validator report a mistake where it is.
defs["instance_entry"]={"if":{"required":["generator"]},"then":ref("instance_generator"),"else":ref("instance")}
defs["geometry"]={"if":{"anyOf":[{"required":["type"],"properties":{"type":{"const":"aabbs"}}},{"required":["boxes"]}]},
                  "then":ref("aabb_geometry"),"else":ref("triangle_geometry")}
include_keys=set(defs["include_file"]["properties"])
case_only=[k for k in defs["case"]["properties"] if k not in include_keys]
schema={"$schema":"https://json-schema.org/draft/2020-12/schema","$id":"https://asbench.invalid/cases/schema.json",
 "title":"asbench case","description":"An asbench case file (see cases/README.md). Files named by \"include\" follow $defs/include_file.",
 "if":{"anyOf":[{"required":[k]} for k in case_only]},"then":ref("case"),
 "else":{"anyOf":[ref("case"),ref("include_file")]},"$defs":defs}
open(os.path.join(root, 'cases/schema.json'),'w').write(json.dumps(schema,indent=2)+"\n")
