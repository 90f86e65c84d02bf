#!/usr/bin/env python3
"""Every ctest test carries the labels the README promises (tests/labels/CMakeLists.txt).

    check_labels.py CTEST BUILD_DIR

Lists the tests with `ctest --show-only=json-v1` (gtest_discover_tests' tests included) and checks:
  - each has at least one of the kind labels unit, e2e, browser, integration;
  - unit tests are neither device, browser nor slow, so `ctest -L unit` needs no Vulkan device;
  - browser tests are also device tests (they run cases before opening the report).
ctest -N rewrites Testing/Temporary/LastTest.log in the folder it runs in, which would clobber
the log of the ctest running this test, so it runs over a copy of the CTestTestfile.cmake tree.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

KINDS = {"unit", "e2e", "browser", "integration"}
NOT_IN_UNIT = {"device", "browser", "slow"}


def list_tests(ctest, build_dir):
    with tempfile.TemporaryDirectory() as scratch:
        for folder, _, files in os.walk(build_dir):
            if "CTestTestfile.cmake" in files:
                target = os.path.join(scratch, os.path.relpath(folder, build_dir))
                os.makedirs(target, exist_ok=True)
                shutil.copy(os.path.join(folder, "CTestTestfile.cmake"), target)
        out = subprocess.run([ctest, "--show-only=json-v1"], cwd=scratch, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["tests"]


def labels_of(test):
    for prop in test.get("properties", []):
        if prop["name"] == "LABELS":
            return set(prop["value"])
    return set()


def main():
    ctest, build_dir = sys.argv[1], sys.argv[2]
    tests = list_tests(ctest, build_dir)
    problems = []
    counts = {}
    for test in tests:
        name, labels = test["name"], labels_of(test)
        for label in labels:
            counts[label] = counts.get(label, 0) + 1
        if not labels & KINDS:
            problems.append(f"{name}: none of the labels {sorted(KINDS)} (has {sorted(labels)})")
        if "unit" in labels and labels & NOT_IN_UNIT:
            problems.append(f"{name}: unit, and also {sorted(labels & NOT_IN_UNIT)}")
        if "browser" in labels and "device" not in labels:
            problems.append(f"{name}: browser but not device")
    if not tests:
        problems.append("ctest lists no tests")
    print(f"{len(tests)} tests; " + ", ".join(f"{label} {n}" for label, n in sorted(counts.items())))
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
