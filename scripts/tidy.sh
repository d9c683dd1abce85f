#!/usr/bin/env bash
# clang-tidy (.clang-tidy's checks) over every library, CLI, tool, Python-module and runtime source and the project's
# headers they include. Its compile commands come from build-tidy/, configured (not built) like
# build/. The command line is checked as it is compiled, one translation unit (CMake's unity
# source of src/cli/*.cpp), with src/cli/.clang-tidy's limits and its files and headers reported:
# CLI11 is most of what each command's file would parse on its own. Any warning fails: the test
# command runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-tidy -G Ninja -DCMAKE_BUILD_TYPE=Release -DTRUNKFES_UNITY_CLI=ON >/dev/null
tidy=$(command -v clang-tidy-14 || command -v clang-tidy)
unity=(build-tidy/CMakeFiles/trunkfes.dir/Unity/unity_*_cxx.cxx)
[[ -f ${unity[0]} ]] || { echo "tidy.sh: no unity source of the command line in build-tidy/" >&2; exit 1; }
find src tools python runtime \( -name '*.cpp' -o -name '*.c' \) -not -path 'src/cli/*' -print0 | sort -z |
  xargs -0 -P "$(nproc)" -n 1 "$tidy" -p build-tidy --quiet --warnings-as-errors='*' 2>/dev/null &
files=$!
# (A unity source includes .cpp files: bugprone-suspicious-include is off for it alone.)
"$tidy" -p build-tidy --quiet --warnings-as-errors='*' --config-file=src/cli/.clang-tidy --checks=-bugprone-suspicious-include \
  --header-filter="$PWD/(include/trunkfes|src/cli)/.*" "${unity[@]}" 2>/dev/null
wait "$files"
echo "tidy.sh: clang-tidy found nothing in src/, tools/, python/ and runtime/"
