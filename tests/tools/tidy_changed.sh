#!/usr/bin/env bash
# clang-tidy, with the checks of .clang-tidy, over the C++ sources changed since BASE.
#
#   tests/tools/tidy_changed.sh BUILD_DIR [BASE]     BASE: a commit (default HEAD~1)
#
# BUILD_DIR must hold compile_commands.json (every preset writes it). A header that changed is
# checked through the sources that include it (clang-tidy's HeaderFilterRegex covers the
# project's headers). exit 0: no warning; 1: warnings (printed); 2: usage or missing tools.
# Over the whole tree this takes most of an hour on two cores, so CI runs it on what changed:
# `RIG_TIDY_BASE=<commit> ctest -L tidy` or this script directly.
set -euo pipefail
build=${1:?usage: tests/tools/tidy_changed.sh BUILD_DIR [BASE]}
base=${2:-HEAD~1}
repo=$(cd "$(dirname "$0")/../.." && pwd)
command -v clang-tidy >/dev/null || { echo "tidy_changed: clang-tidy is not installed" >&2; exit 2; }
[ -f "$build/compile_commands.json" ] || { echo "tidy_changed: no $build/compile_commands.json" >&2; exit 2; }
cd "$repo"
mapfile -t changed < <(git diff --name-only --diff-filter=d "$base" -- hikz protocols rig tests \
                        | grep -E '\.(cpp|h)$' | grep -v '^rig/firmware/' || true)
sources=()
for f in "${changed[@]}"; do
  case "$f" in
    *.cpp) sources+=("$f") ;;
    *.h)   while IFS= read -r s; do sources+=("$s"); done < <(git grep -l -F "#include \"$f\"" -- '*.cpp' | grep -v '^rig/firmware/' || true) ;;
  esac
done
mapfile -t sources < <(printf '%s\n' "${sources[@]}" | sort -u | while IFS= read -r s; do
  [ -n "$s" ] && grep -q "\"file\": \"[^\"]*/$s\"" "$build/compile_commands.json" && echo "$s"; done || true)
if [ ${#sources[@]} -eq 0 ]; then echo "tidy_changed: no compiled C++ source changed since $base"; exit 0; fi
echo "tidy_changed: ${#sources[@]} sources since $base"
# GCC's precompiled headers (-include .../cmake_pch.hxx with its .gch beside it) are not clang's:
# a copy of the compile commands without them.
db=$(mktemp -d); trap 'rm -rf "$db"' EXIT
python3 - "$build/compile_commands.json" "$db/compile_commands.json" <<'PY'
import json, re, sys
cmds = json.load(open(sys.argv[1]))
for c in cmds:
    c["command"] = re.sub(r"-include \S*cmake_pch\.hxx|-Winvalid-pch", "", c.get("command", ""))
json.dump(cmds, open(sys.argv[2], "w"))
PY
out=$(clang-tidy -p "$db" --quiet --header-filter="^$repo/(hikz|protocols|rig|tests)/" "${sources[@]}" 2>/dev/null || true)
warnings=$(printf '%s\n' "$out" | grep -cE ': (warning|error): ' || true)
if [ "$warnings" -gt 0 ]; then printf '%s\n' "$out"; echo "tidy_changed: $warnings warnings"; exit 1; fi
echo "tidy_changed: clean"
