#!/usr/bin/env bash
# Formats every C and C++ file of the repository with .clang-format (clang-format 14, Debian 12's);
# with --check, changes nothing and fails listing the files that are not formatted.
set -euo pipefail
cd "$(dirname "$0")/.."
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.c' '*.h')
else  # a copy without .git
  mapfile -t files < <(find include src tests tools fuzz runtime -name '*.cpp' -o -name '*.hpp' -o -name '*.c' -o -name '*.h' | sort)
fi
if [[ ${1:-} == --check ]]; then
  clang-format --dry-run --Werror "${files[@]}"
else
  clang-format -i "${files[@]}"
fi
