#!/usr/bin/env bash
# clang-tidy (.clang-tidy's checks) over every library, CLI, tool, Python-module and runtime source and the project's
# headers they include, on build/compile_commands.json (configure build/ first). Any warning
# fails: the test command runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/compile_commands.json ] || { echo "tidy.sh: configure build/ first (no build/compile_commands.json)" >&2; exit 2; }
tidy=$(command -v clang-tidy-14 || command -v clang-tidy)
find src tools python runtime \( -name '*.cpp' -o -name '*.c' \) -print0 | sort -z |
  xargs -0 -P "$(nproc)" -n 1 "$tidy" -p build --quiet --warnings-as-errors='*' 2>/dev/null
echo "tidy.sh: clang-tidy found nothing in src/, tools/, python/ and runtime/"
