#!/usr/bin/env python3
"""Turns a probe's GLSL stand-in for position fetch into SPV_KHR_ray_tracing_position_fetch.

Debian 12's glslang 12 does not know GL_EXT_ray_tracing_position_fetch and its SPIRV-Tools 2023.1
does not know the SPIR-V extension, but spirv-as writes raw words (!<integer>) for enumerants and
instructions it does not know. So the probes are compiled with stand-ins that glslang knows and
this script rewrites them in the disassembly (spirv-dis --raw-id, assembled again with
spirv-as --preserve-numeric-ids, so every id keeps its number):

  hit shaders (record.glsl, PROBE_POSITIONS): the Private variable
      vec3 hitTriangleVertexPositionsStandIn[3]
  becomes an Input variable decorated BuiltIn HitTriangleVertexPositionsKHR (5335), with
  capability RayTracingPositionFetchKHR (5336);
  ray query (ray_query_loop.glsl): in the function fetchPositionsStandIn, every
      OpRayQueryGetIntersectionObjectToWorldKHR %mat4v3float %q %intersection
  (whose result is only indexed by constants 0..2) becomes
      OpRayQueryGetIntersectionTriangleVertexPositionsKHR (5340) %_arr_v3float_uint_3 %q %intersection
  with capability RayQueryPositionFetchKHR (5391). spirv-as reads a raw-word instruction after an
  instruction with optional operands as more of its operands, so the text keeps the getter with the
  new result type and the assembled binary gets the new opcode (same word count and operands).

Values from the SPIR-V registry (SPIRV-Headers spirv.core.grammar.json). Every rewrite is
counted and the script fails when a stand-in it was asked for is not found, so a change to the
shaders or to glslang's output cannot silently leave a stand-in in a module.

usage: position_fetch.py --spirv-dis DIS --spirv-as AS --target-env ENV IN.spv OUT.spv
"""

import argparse
import re
import struct
import subprocess
import sys

EXTENSION = "SPV_KHR_ray_tracing_position_fetch"
CAP_RAY_TRACING_POSITION_FETCH = 5336
CAP_RAY_QUERY_POSITION_FETCH = 5391
BUILTIN_HIT_TRIANGLE_VERTEX_POSITIONS = 5335
OP_RAY_QUERY_GET_TRIANGLE_VERTEX_POSITIONS = 5340
OP_RAY_QUERY_GET_OBJECT_TO_WORLD = 6031
HIT_STAND_IN = "hitTriangleVertexPositionsStandIn"
QUERY_STAND_IN = "fetchPositionsStandIn("

STORAGE_PRIVATE = "Private"
STORAGE_INPUT = "Input"


class PatchError(Exception):
    pass


def names(lines):
    out = {}
    for line in lines:
        m = re.match(r'\s*OpName %(\d+) "(.*)"$', line)
        if m:
            out.setdefault(m.group(2), []).append(m.group(1))
    return out


def definition(lines, ident):
    pattern = re.compile(r"\s*%" + ident + r" = (\S+)(.*)$")
    for i, line in enumerate(lines):
        m = pattern.match(line)
        if m:
            return i, m.group(1), m.group(2).split()
    raise PatchError("no definition of %" + ident)


def patch_hit_built_in(lines):
    """The stand-in Private array becomes the HitTriangleVertexPositionsKHR Input built-in."""
    ids = names(lines).get(HIT_STAND_IN, [])
    if len(ids) != 1:
        raise PatchError("expected one variable %s, found %d" % (HIT_STAND_IN, len(ids)))
    var = ids[0]
    i, op, operands = definition(lines, var)
    if op != "OpVariable" or operands[1] != STORAGE_PRIVATE:
        raise PatchError("%s is not a Private OpVariable" % HIT_STAND_IN)
    pointer_type = operands[0].lstrip("%")
    bound = max(int(x) for line in lines for x in re.findall(r"%(\d+)", line)) + 1
    new_types = {}  # pointee id -> new Input pointer id

    def input_pointer(pointee):
        nonlocal bound
        if pointee not in new_types:
            new_types[pointee] = str(bound)
            bound += 1
        return new_types[pointee]

    _, pop, poperands = definition(lines, pointer_type)
    if pop != "OpTypePointer" or poperands[0] != STORAGE_PRIVATE:
        raise PatchError("the type of %s is not a Private pointer" % HIT_STAND_IN)
    array_type = poperands[1].lstrip("%")
    lines[i] = "%%%s = OpVariable %%%s Input" % (var, input_pointer(array_type))
    # Every access chain into the variable: its result pointer becomes an Input pointer.
    pointer_pointee = {}
    for line in lines:
        m = re.match(r"\s*%(\d+) = OpTypePointer Private %(\d+)$", line)
        if m:
            pointer_pointee[m.group(1)] = m.group(2)
    chains = 0
    for k, line in enumerate(lines):
        m = re.match(r"(\s*%\d+) = Op(InBounds)?AccessChain %(\d+) %(\d+)(.*)$", line)
        if m and m.group(4) == var:
            if m.group(3) not in pointer_pointee:
                raise PatchError("an access chain into %s of a non-Private pointer type" % HIT_STAND_IN)
            new = input_pointer(pointer_pointee[m.group(3)])
            lines[k] = "%s = Op%sAccessChain %%%s %%%s%s" % (m.group(1), m.group(2) or "", new, var, m.group(5))
            chains += 1
        elif re.search(r"%" + var + r"\b", line) and not re.match(r"\s*(OpName|OpEntryPoint|%" + var + r" =)", line):
            if not re.match(r"\s*%\d+ = OpLoad %\d+ %" + var + r"$", line):
                raise PatchError("unexpected use of %s: %s" % (HIT_STAND_IN, line.strip()))
    if chains == 0 and not any(re.match(r"\s*%\d+ = OpLoad %\d+ %" + var + r"$", l) for l in lines):
        raise PatchError("%s is never read" % HIT_STAND_IN)
    # The new pointer types go before the variable (after the types they point to).
    declared = ["%%%s = OpTypePointer Input %%%s" % (ptr, pointee) for pointee, ptr in new_types.items()]
    lines[i:i] = declared
    decorate_at = max(k for k, l in enumerate(lines) if re.match(r"\s*Op(Member)?Decorate", l)) + 1
    lines.insert(decorate_at, "OpDecorate %%%s BuiltIn !%d" % (var, BUILTIN_HIT_TRIANGLE_VERTEX_POSITIONS))
    return CAP_RAY_TRACING_POSITION_FETCH


def patch_query(lines):
    """The stand-in getter calls of fetchPositionsStandIn become the position-fetch instruction."""
    functions = [ident for name, idents in names(lines).items() if name.startswith(QUERY_STAND_IN) for ident in idents]
    if len(functions) != 1:
        raise PatchError("expected one function %s...), found %d" % (QUERY_STAND_IN, len(functions)))
    start, _, _ = definition(lines, functions[0])
    end = next(k for k in range(start, len(lines)) if lines[k].strip() == "OpFunctionEnd")
    array_type = None
    for line in lines:
        m = re.match(r"\s*%(\d+) = OpTypeArray %(\d+) %(\d+)$", line)
        if not m:
            continue
        _, eop, eoperands = definition(lines, m.group(2))
        _, cop, coperands = definition(lines, m.group(3))
        if eop == "OpTypeVector" and eoperands[1] == "3" and cop == "OpConstant" and coperands[1] == "3":
            _, fop, foperands = definition(lines, eoperands[0].lstrip("%"))
            if fop == "OpTypeFloat" and foperands[0] == "32":
                array_type = m.group(1)
                break
    if array_type is None:
        raise PatchError("no vec3[3] type for the positions")
    results = set()
    for k in range(start, end):
        m = re.match(r"\s*%(\d+) = OpRayQueryGetIntersectionObjectToWorldKHR %\d+ %(\d+) %(\d+)$", lines[k])
        if m:
            result, query, intersection = m.groups()
            lines[k] = "%%%s = OpRayQueryGetIntersectionObjectToWorldKHR %%%s %%%s %%%s" % (
                result, array_type, query, intersection)
            results.add(int(result))
    if not results:
        raise PatchError("no stand-in getter in %s...)" % QUERY_STAND_IN)
    return results


def retarget_getters(binary, results):
    """The getters of `results` (ids) get the position-fetch opcode, in the assembled words."""
    words = list(struct.unpack("<%dI" % (len(binary) // 4), binary))
    i, changed = 5, 0
    while i < len(words):
        count, op = words[i] >> 16, words[i] & 0xFFFF
        if count == 0:
            raise PatchError("malformed module at word %d" % i)
        if op == OP_RAY_QUERY_GET_OBJECT_TO_WORLD and count == 5 and words[i + 2] in results:
            words[i] = (count << 16) | OP_RAY_QUERY_GET_TRIANGLE_VERTEX_POSITIONS
            changed += 1
        i += count
    if i != len(words) or changed != len(results):
        raise PatchError("retargeted %d of %d getters" % (changed, len(results)))
    return struct.pack("<%dI" % len(words), *words)


def patch(text):
    """The patched text, and the result ids of the getters whose opcode retarget_getters changes."""
    lines = text.split("\n")
    capabilities = []
    getters = set()
    table = names(lines)
    if HIT_STAND_IN in table:
        capabilities.append(patch_hit_built_in(lines))
    if any(name.startswith(QUERY_STAND_IN) for name in table):
        getters = patch_query(lines)
        capabilities.append(CAP_RAY_QUERY_POSITION_FETCH)
    if not capabilities:
        raise PatchError("no position-fetch stand-in in the module")
    last_capability = max(k for k, l in enumerate(lines) if re.match(r"\s*OpCapability ", l))
    added = ["OpCapability !%d" % c for c in capabilities] + ['OpExtension "%s"' % EXTENSION]
    lines[last_capability + 1:last_capability + 1] = added
    return "\n".join(lines), getters


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--spirv-dis", default="spirv-dis")
    p.add_argument("--spirv-as", default="spirv-as")
    p.add_argument("--target-env", default="vulkan1.2")
    p.add_argument("input")
    p.add_argument("output")
    a = p.parse_args()
    dis = subprocess.run([a.spirv_dis, "--raw-id", a.input], check=True, capture_output=True, text=True).stdout
    try:
        patched, getters = patch(dis)
        binary = subprocess.run([a.spirv_as, "--preserve-numeric-ids", "--target-env", a.target_env, "-", "-o", "-"],
                                input=patched.encode(), check=True, capture_output=True).stdout
        if getters:
            binary = retarget_getters(binary, getters)
    except PatchError as e:
        sys.exit("position_fetch.py: %s: %s" % (a.input, e))
    with open(a.output, "wb") as out:
        out.write(binary)


if __name__ == "__main__":
    main()
