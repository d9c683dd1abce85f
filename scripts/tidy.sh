#!/usr/bin/env bash
# clang-tidy (.clang-tidy's checks) over every library, CLI, tool, Python-module and runtime source and the project's
# headers they include. Its compile commands come from build-tidy/, configured (not built) like
# build/ but with each command-line file compiled on its own (-DTRUNKFES_UNITY_CLI=OFF). Any
# warning fails: the test command runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-tidy -G Ninja -DCMAKE_BUILD_TYPE=Release -DTRUNKFES_UNITY_CLI=OFF >/dev/null
tidy=$(command -v clang-tidy-14 || command -v clang-tidy)
find src tools python runtime \( -name '*.cpp' -o -name '*.c' \) -print0 | sort -z |
  xargs -0 -P "$(nproc)" -n 1 "$tidy" -p build-tidy --quiet --warnings-as-errors='*' 2>/dev/null
echo "tidy.sh: clang-tidy found nothing in src/, tools/, python/ and runtime/"
