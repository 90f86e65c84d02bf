#!/usr/bin/env bash
# The installed asbench runs on its own, with nothing from the source or build tree.
#   install.sh CMAKE SOURCE_DIR BUILD_DIR CONFIG
#   1. `cmake --install BUILD_DIR --prefix P` into a scratch folder; the binaries, the SPIR-V, the
#      cases (with schema.json and README.md), the baselines and the README are where
#      GNUInstallDirs puts them.
#   2. P is moved to another name, so nothing can rely on the prefix it was installed to.
#   3. From a scratch working folder, with every ASBENCH_* variable unset, under
#      `strace -f -e trace=%file` (every system call that takes a file name, in every process and
#      thread): `asbench validate` and `asbench run` on the default cases folder (the quick tier),
#      and `asbench_benchmark --benchmark_list_tests` on the default cases folder.
#   4. The run passes and compares with the installed baseline; the trace shows the installed
#      spirv, cases and baselines folders read, and no name under SOURCE_DIR or BUILD_DIR: the build
#      tree might as well be deleted (it cannot be while ctest runs from it).
#   5. The environment overrides still win over the installed folders.
# strace comes from Debian's strace package (scripts/setup installs it).
set -uo pipefail
cmake=$1
src=$(cd "$2" && pwd -P)
build=$(cd "$3" && pwd -P)
config=$4
fail() { echo "FAIL: $*"; exit 1; }

command -v strace >/dev/null || fail "strace is not installed (scripts/setup installs it)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
work=$(cd "$work" && pwd -P)
case "$work/" in
  "$src"/*|"$build"/*) fail "the scratch folder $work lies in the source or build tree; set TMPDIR elsewhere" ;;
esac

# 1. Install.
config_args=()
[ -n "$config" ] && config_args=(--config "$config")
"$cmake" --install "$build" --prefix "$work/installed" "${config_args[@]}" >"$work/install.log" 2>&1 ||
  fail "cmake --install failed: $(cat "$work/install.log")"
for f in bin/asbench bin/asbench_benchmark share/asbench/spirv/probe.rgen.spv share/asbench/spirv/probe.comp.log.spv \
         share/asbench/cases/schema.json share/asbench/cases/README.md share/asbench/cases/quick/smoke.json \
         share/doc/asbench/README.md share/doc/asbench/LICENSE; do
  [ -f "$work/installed/$f" ] || fail "not installed: $f (installed: $(cd "$work/installed" && find . -type f | head -40))"
done
for exe in asbench asbench_benchmark; do
  [ -x "$work/installed/bin/$exe" ] || fail "bin/$exe is not executable"
done
built_spv=$(grep -c '/spirv/.*\.spv$' "$build/install_manifest.txt")
[ "$built_spv" -gt 0 ] || fail "no SPIR-V in the install manifest"
installed_spv=$(find "$work/installed/share/asbench/spirv" -name '*.spv' | wc -l)
[ "$installed_spv" -eq "$built_spv" ] || fail "$installed_spv SPIR-V files installed, the manifest lists $built_spv"
ls "$work/installed/share/asbench/baselines/"*.json >/dev/null 2>&1 || fail "no baselines installed"

# 2. Move the prefix.
mv "$work/installed" "$work/moved"
prefix=$work/moved
mkdir "$work/cwd"
cd "$work/cwd" || fail "cd $work/cwd"

# 3. Run from the install, traced.
clean_env=(env -u ASBENCH_SPIRV_DIR -u ASBENCH_CASES_DIR -u ASBENCH_BASELINES_DIR -u ASBENCH_CACHE_DIR)
traced() {  # traced NAME COMMAND... -> rc, out; the trace in $work/NAME.trace
  out=$("${clean_env[@]}" strace -f -qq --seccomp-bpf -e trace=%file -o "$work/$1.trace" "${@:2}" 2>&1)
  rc=$?
}
traced validate "$prefix/bin/asbench" validate
[ "$rc" -eq 0 ] || fail "installed asbench validate exited $rc: $out"
traced run "$prefix/bin/asbench" run --tier quick
[ "$rc" -eq 0 ] || fail "installed asbench run --tier quick exited $rc: $out"
echo "$out" | tail -5
[ -f reports/latest/results.json ] || fail "no reports/latest/results.json in the working folder"
grep -q '"verdict": "passed"' reports/latest/results.json || fail "no case passed: $(head -c 2000 reports/latest/results.json)"
traced benchmark "$prefix/bin/asbench_benchmark" --benchmark_list_tests=true
[ "$rc" -eq 0 ] || fail "installed asbench_benchmark --benchmark_list_tests exited $rc: $out"
[ -n "$out" ] || fail "installed asbench_benchmark listed no benchmarks from the installed perf cases"

# 4. What the traces show.
for t in validate run benchmark; do
  [ -s "$work/$t.trace" ] || fail "strace wrote no $t trace (is ptrace allowed here?)"
  leaks=$(grep -F -e "\"$src/" -e "\"$src\"" -e "\"$build/" -e "\"$build\"" "$work/$t.trace" | head -5)
  [ -z "$leaks" ] || fail "the installed binary ($t) touched the source or build tree:
$leaks"
done
grep -q "\"$prefix/share/asbench/cases/quick/" "$work/validate.trace" || fail "validate did not read the installed cases"
grep -q "\"$prefix/share/asbench/spirv/" "$work/run.trace" || fail "run did not read the installed SPIR-V"
grep -q "\"$prefix/share/asbench/baselines/" "$work/run.trace" || fail "run did not look in the installed baselines"
grep -q "\"$prefix/share/asbench/cases/perf/" "$work/benchmark.trace" || fail "asbench_benchmark did not read the installed perf cases"

# 5. Overrides: a cases folder named by ASBENCH_CASES_DIR is the one validated, and a SPIR-V
#    folder named by ASBENCH_SPIRV_DIR the one looked for.
mkdir -p "$work/other/quick"
cp "$prefix/share/asbench/cases/quick/smoke.json" "$work/other/quick/only.json"
out=$(ASBENCH_CASES_DIR="$work/other" "$prefix/bin/asbench" validate 2>&1)
rc=$?
[ "$rc" -eq 0 ] && grep -q 'only.json' <<<"$out" && ! grep -q 'smoke.json' <<<"$out" ||
  fail "ASBENCH_CASES_DIR was not the folder validated (exit $rc): $out"
out=$(ASBENCH_SPIRV_DIR="$work/nowhere" "$prefix/bin/asbench" run --tier quick --no-baseline 2>&1)
rc=$?
[ "$rc" -ne 0 ] && grep -q "$work/nowhere" <<<"$out" || fail "ASBENCH_SPIRV_DIR was not used (exit $rc): $out"
echo "installed to a temporary prefix, moved, ran the quick tier: nothing under $src or $build touched"
