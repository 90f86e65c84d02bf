#!/usr/bin/env bash
# Checks of `asbench --version` and of the script that finds the git commit.
#   version.sh prints_fields ASBENCH SOURCE_DIR VERSION BUILD_TYPE VULKAN_HEADERS
#     asbench --version exits 0 and prints four lines: "asbench VERSION", "commit: C" where C is
#     the source tree's HEAD (short, maybe "-dirty") or "unknown" when SOURCE_DIR is no git
#     checkout, "build type: BUILD_TYPE", "Vulkan headers: VULKAN_HEADERS" (CMake's Vulkan_VERSION,
#     read from the header the compiler saw).
#   version.sh commit_script CMAKE SCRIPT
#     git_commit.cmake writes "unknown" for a folder outside git and for a plain folder inside
#     another repository, the short HEAD in a clean checkout, and HEAD-dirty after an edit.
set -uo pipefail
mode=$1
fail() { echo "FAIL: $*"; exit 1; }

case "$mode" in
  prints_fields)
    asbench=$2 src=$3 version=$4 build_type=$5 vulkan=$6
    out=$("$asbench" --version 2>&1)
    rc=$?
    [ "$rc" -eq 0 ] || fail "asbench --version exited $rc: $out"
    echo "$out"
    [ "$(wc -l <<<"$out")" -eq 4 ] || fail "expected four lines"
    [ "$(sed -n 1p <<<"$out")" = "asbench $version" ] || fail "line 1 is not 'asbench $version'"
    [[ "$(sed -n 2p <<<"$out")" =~ ^commit:\ ([0-9a-f]{7,40}(-dirty)?|unknown)$ ]] || fail "line 2 is not 'commit: HASH[-dirty]' or 'commit: unknown'"
    commit=$(sed -n 2p <<<"$out" | sed 's/^commit: //; s/-dirty$//')
    if [ "$(git -C "$src" rev-parse --show-toplevel 2>/dev/null)" = "$(cd "$src" && pwd -P)" ]; then
      [ "$commit" != unknown ] || fail "the source tree is a git checkout but the commit is unknown"
      [ "$(git -C "$src" rev-parse "$commit^{commit}" 2>/dev/null)" = "$(git -C "$src" rev-parse HEAD)" ] ||
        fail "commit $commit is not the source tree's HEAD $(git -C "$src" rev-parse --short HEAD) (rebuild after committing)"
    else
      [ "$commit" = unknown ] || fail "the source tree is no git checkout but the commit is $commit"
    fi
    [ "$(sed -n 3p <<<"$out")" = "build type: $build_type" ] || fail "line 3 is not 'build type: $build_type'"
    [ "$(sed -n 4p <<<"$out")" = "Vulkan headers: $vulkan" ] || fail "line 4 is not 'Vulkan headers: $vulkan'"
    ;;
  commit_script)
    cmake=$2 script=$3
    command -v git >/dev/null || { echo "skipped: git is not installed"; exit 77; }
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
    commit_of() {  # commit_of DIR -> the ASBENCH_GIT_COMMIT the script writes for DIR
      rm -f "$work/out.hpp"
      "$cmake" -DSOURCE_DIR="$1" -DOUTPUT="$work/out.hpp" -DGIT_EXECUTABLE="$(command -v git)" -P "$script" ||
        fail "the script failed on $1"
      sed -n 's/^#define ASBENCH_GIT_COMMIT "\(.*\)"$/\1/p' "$work/out.hpp"
    }
    export GIT_CEILING_DIRECTORIES=$work GIT_CONFIG_NOSYSTEM=1 HOME=$work
    mkdir -p "$work/plain" "$work/repo/sub"
    [ "$(commit_of "$work/plain")" = unknown ] || fail "a folder outside git: not unknown: $(cat "$work/out.hpp")"
    git -C "$work/repo" init -q || fail "git init"
    echo one >"$work/repo/file"
    git -C "$work/repo" add file && git -C "$work/repo" -c user.name=t -c user.email=t@t commit -qm one || fail "git commit"
    head=$(git -C "$work/repo" rev-parse --short HEAD)
    [ "$(commit_of "$work/repo/sub")" = unknown ] || fail "a plain folder inside a repository: not unknown: $(cat "$work/out.hpp")"
    [ "$(commit_of "$work/repo")" = "$head" ] || fail "a clean checkout: not $head: $(cat "$work/out.hpp")"
    echo two >"$work/repo/file"
    [ "$(commit_of "$work/repo")" = "$head-dirty" ] || fail "an edited checkout: not $head-dirty: $(cat "$work/out.hpp")"
    git -C "$work/repo" -c user.name=t -c user.email=t@t commit -qam two || fail "git commit"
    head2=$(git -C "$work/repo" rev-parse --short HEAD)
    [ "$(commit_of "$work/repo")" = "$head2" ] || fail "after a new commit: not $head2: $(cat "$work/out.hpp")"
    echo "unknown, $head, $head-dirty, $head2 as expected"
    ;;
  *) fail "unknown mode $mode" ;;
esac
