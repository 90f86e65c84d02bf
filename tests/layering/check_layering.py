#!/usr/bin/env python3
"""check_layering.py check|self-check LAYERING_JSON SOURCE_DIR

The layering of harness/ as the build declares it (harness/layering.cmake writes LAYERING_JSON
from every stage target's target_link_libraries), checked against every #include:

- a file of a target may include a header of another stage only where the target sees that
  header's target: through what it links, and what those pass on PUBLIC (a PRIVATE link is
  linked, not seen); a header belongs to the target that compiles its .cpp, else asb_<folder>;
- an outside header (Vulkan, volk, nlohmann/json, CLI11, Boost, GLM, tinyobjloader, xxHash,
  Google Benchmark) needs its library among what the target sees;
- the includes of the harness headers a file includes count as the file's own (what the
  compiler sees), and every header is also checked as part of the target it belongs to;
- no target sees a target of a later stage (harness/CMakeLists.txt lists them in order), and
  none sees what its ASB_MUST_NOT_SEE names (reference and compare: Vulkan; vulkan: JSON).

check: prints each violation as FILE:LINE: message; exit 1 if any, 0 otherwise.
self-check: the check must pass on the tree, and must fail, naming the place, on each of a set of
bad includes and bad links applied in memory (nothing on disk changes).
"""
import copy
import json
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')

# Outside headers by prefix, and the link items (any one) that make them visible. A None entry
# means a header found through the target's own include directories (tinygltf).
OUTSIDE = (
    ("vulkan/", ("Vulkan::Headers", "Vulkan::Vulkan")),
    ("vk_video/", ("Vulkan::Headers", "Vulkan::Vulkan")),
    ("volk.h", ("Vulkan::Headers", "Vulkan::Vulkan")),
    ("nlohmann/", ("nlohmann_json::nlohmann_json",)),
    ("CLI/", ("CLI11::CLI11",)),
    ("boost/", ("Boost::headers",)),
    ("glm/", ("glm::glm",)),
    ("tiny_obj_loader.h", ("tinyobjloader::tinyobjloader",)),
    ("tiny_gltf.h", None),
    ("xxhash.h", ("xxhash",)),
    ("openssl/", ("OpenSSL::Crypto", "OpenSSL::SSL")),
    ("benchmark/", ("benchmark::benchmark",)),
    ("gtest/", ("GTest::gtest", "GTest::GTest", "GTest::gtest_main")),
)


FILES = {}  # (root, path) -> text, read once for every check of a self-check


def strip_genex(item):
    """(name, seen): $<LINK_ONLY:x> is linked but passes on no usage requirement."""
    m = re.fullmatch(r"\$<LINK_ONLY:(.*)>", item)
    return (m.group(1), False) if m else (item, True)


class Layering:
    def __init__(self, graph, source_dir, overrides=None):
        self.graph = graph
        self.root = source_dir
        self.overrides = overrides or {}
        self.stages = graph["stages"]
        self.targets = graph["targets"]
        self.imported = graph.get("imported", {})
        self.owner_of_source = {}
        for name, t in self.targets.items():
            for src in t["sources"]:
                path = os.path.normpath(os.path.join(t["source_dir"], src)) if not os.path.isabs(src) else src
                self.owner_of_source[path] = name
        self._seen = {}

    # --- the link graph -------------------------------------------------------------------------
    def interface(self, name):
        if name in self.targets:
            return self.targets[name]["interface_link_libraries"]
        return self.imported.get(name, {}).get("interface_link_libraries", [])

    def seen_by(self, name):
        """Every target and link item whose usage requirements reach name's compilation."""
        if name in self._seen:
            return self._seen[name]
        seen = {name}
        stack = [(item, True) for item in self.targets[name]["link_libraries"]]
        while stack:
            entry, direct = stack.pop()
            item, visible = strip_genex(entry)
            # A library file (libxxhash.so) carries no headers onward: seen only where linked.
            known = item in self.targets or item in self.imported or "::" in item
            if not visible or item in seen or (not direct and not known):
                continue
            seen.add(item)
            stack.extend((i, False) for i in self.interface(item))
        self._seen[name] = seen
        return seen

    def stage_index(self, name):
        return self.stages.index(self.targets[name]["stage"])

    # --- files ----------------------------------------------------------------------------------
    def read(self, rel):
        if rel in self.overrides:
            return self.overrides[rel]
        key = (self.root, rel)
        if key not in FILES:
            with open(os.path.join(self.root, rel), encoding="utf-8", errors="replace") as f:
                FILES[key] = f.read()
        return FILES[key]

    def exists(self, rel):
        return rel in self.overrides or os.path.isfile(os.path.join(self.root, rel))

    def includes(self, rel):
        for number, line in enumerate(self.read(rel).splitlines(), 1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(1), m.group(2)

    def harness_header(self, spelled):
        rel = os.path.normpath(os.path.join("harness", spelled))
        return rel if self.exists(rel) else None

    def owner(self, rel):
        """The target a harness file belongs to: the one compiling it or its .cpp, else asb_<folder>."""
        if rel in self.owner_of_source:
            return self.owner_of_source[rel]
        stem, _ = os.path.splitext(rel)
        for ext in (".cpp", ".cc", ".c"):
            if stem + ext in self.owner_of_source:
                return self.owner_of_source[stem + ext]
        folder = os.path.dirname(rel)
        named = "asb_" + os.path.basename(folder)
        if named in self.targets:
            return named
        in_folder = [n for n, t in self.targets.items() if t["source_dir"] == folder]
        return in_folder[0] if in_folder else None

    def outside_ok(self, target, spelled):
        for prefix, items in OUTSIDE:
            if spelled == prefix or (prefix.endswith("/") and spelled.startswith(prefix)):
                if items is None:
                    return any(os.path.isfile(os.path.join(d, spelled))
                               for d in self.targets[target]["include_directories"] if os.path.isabs(d))
                seen = self.seen_by(target)
                return any(any(item == s or item in os.path.basename(s) for s in seen) for item in items)
        return True  # the C++ and POSIX headers

    def check_file(self, target, rel, problems, visited=None):
        visited = set() if visited is None else visited
        if rel in visited:
            return
        visited.add(rel)
        folder = os.path.dirname(rel)
        stage_dir = self.targets[target]["source_dir"]
        for number, kind, spelled in self.includes(rel):
            where = f"{rel}:{number}"
            header = self.harness_header(spelled)
            if kind == '"' and header is None:
                local = os.path.normpath(os.path.join(folder, spelled))
                if self.exists(local):
                    header = local
            if header is None:
                if kind == '"' and not any(os.path.isfile(os.path.join(d, spelled))
                                           for d in self.targets[target]["include_directories"]
                                           if os.path.isabs(d)):
                    problems.append(f'{where}: "{spelled}" is neither in harness/ nor in an include '
                                    f"directory of {target}")
                elif not self.outside_ok(target, spelled):
                    problems.append(f"{where}: {target} includes <{spelled}> but does not link its library "
                                    f"(what it links: {', '.join(sorted(self.seen_by(target) - {target}))})")
                continue
            header_folder = os.path.dirname(header)
            if header_folder != stage_dir:
                owner = self.owner(header)
                if owner is None:
                    problems.append(f"{where}: {header} belongs to no target")
                elif owner not in self.seen_by(target):
                    higher = self.stage_index(owner) > self.stage_index(target)
                    problems.append(f"{where}: {target} ({self.targets[target]['stage']}) includes {header} of "
                                    f"{owner}, which it does not link"
                                    + (f" (a higher stage: {self.targets[owner]['stage']})" if higher else ""))
            self.check_file(target, header, problems, visited)

    def check(self):
        problems = []
        for name, t in sorted(self.targets.items()):
            for item in sorted(self.seen_by(name)):
                if item in self.targets and self.stage_index(item) > self.stage_index(name):
                    problems.append(f"harness/{t['stage']}/CMakeLists.txt: {name} ({t['stage']}) sees {item} of the "
                                    f"higher stage {self.targets[item]['stage']}")
            for item in t["must_not_see"]:
                if item in self.seen_by(name):
                    problems.append(f"harness/{t['stage']}/CMakeLists.txt: {name} sees {item}, which its "
                                    "ASB_MUST_NOT_SEE forbids (harness/CMakeLists.txt)")
        files = {}
        for rel, owner in self.owner_of_source.items():
            if rel.startswith("harness/"):
                files.setdefault(rel, owner)
        for dirpath, _, names in os.walk(os.path.join(self.root, "harness")):
            for n in names:
                rel = os.path.relpath(os.path.join(dirpath, n), self.root)
                if n.endswith((".hpp", ".h")) and rel not in files:
                    owner = self.owner(rel)
                    if owner is None:
                        problems.append(f"{rel}: belongs to no target")
                    else:
                        files[rel] = owner
        for rel in self.overrides:
            if rel not in files and self.owner(rel):
                files[rel] = self.owner(rel)
        for rel, owner in sorted(files.items()):
            self.check_file(owner, rel, problems)
        return sorted(set(problems))


def with_include(layering, rel, line):
    text = layering.read(rel)
    return Layering(layering.graph, layering.root, {rel: line + "\n" + text})


def with_link(layering, target, item):
    graph = copy.deepcopy(layering.graph)
    graph["targets"][target]["link_libraries"].append(item)
    graph["targets"][target]["interface_link_libraries"].append(item)
    return Layering(graph, layering.root)


def self_check(layering):
    failures = []
    clean = layering.check()
    if clean:
        failures.append("the tree itself does not pass:\n  " + "\n  ".join(clean))
    cases = (
        ("reference includes Vulkan", "harness/reference/reference.hpp", "#include <vulkan/vulkan.h>"),
        ("reference includes volk", "harness/reference/bvh.cpp", "#include <volk.h>"),
        ("compare includes the Vulkan layer", "harness/compare/compare.cpp", '#include "vulkan/vk.hpp"'),
        ("vulkan includes JSON", "harness/vulkan/context.cpp", "#include <nlohmann/json.hpp>"),
        ("vulkan includes the JSON layer", "harness/vulkan/as_builder.hpp", '#include "io/json_reader.hpp"'),
        ("model includes the runner", "harness/model/case_model.hpp", '#include "runner/case_runner.hpp"'),
        ("report includes the runner", "harness/report/summary.cpp", '#include "runner/coverage.hpp"'),
    )
    for what, rel, line in cases:
        problems = with_include(layering, rel, line).check()
        if not any(p.startswith(rel + ":1") for p in problems):
            failures.append(f"{what} ({line} in {rel}) is not reported; got: {problems}")
    links = (
        ("reference links Vulkan", "asb_reference", "Vulkan::Headers", "ASB_MUST_NOT_SEE"),
        ("compare links the Vulkan layer", "asb_compare", "asb_vulkan", "ASB_MUST_NOT_SEE"),
        ("vulkan links nlohmann_json", "asb_vulkan", "nlohmann_json::nlohmann_json", "ASB_MUST_NOT_SEE"),
        ("model links the runner", "asb_model", "asb_runner", "higher stage"),
    )
    for what, target, item, message in links:
        problems = with_link(layering, target, item).check()
        if not any(target in p and message in p for p in problems):
            failures.append(f"{what} is not reported; got: {problems}")
    for f in failures:
        print(f"self-check: {f}")
    print(f"self-check: {len(cases) + len(links)} bad includes and links, {len(failures)} not caught")
    return 1 if failures else 0


def main(argv):
    if len(argv) != 4 or argv[1] not in ("check", "self-check"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        with open(argv[2], encoding="utf-8") as f:
            graph = json.load(f)
    except (OSError, ValueError) as e:
        print(f"check_layering: {argv[2]}: {e}", file=sys.stderr)
        return 2
    layering = Layering(graph, argv[3])
    if argv[1] == "self-check":
        return self_check(layering)
    problems = layering.check()
    for p in problems:
        print(p)
    print(f"check_layering: {len(layering.targets)} targets, {len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
