#!/usr/bin/env bash
# Builds trunkfes and runs every test (the README's test command; .ci/run calls it): once as
# released, once with AddressSanitizer and UndefinedBehaviorSanitizer (any report fails).
# The long QP test (ctest label `long`) is left out: `ctest --test-dir build -L long -j 2`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
bash scripts/format.sh --check  # the tree is formatted (.clang-format)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
ctest --test-dir build --output-on-failure -j "$(nproc)" -LE long
bash scripts/tidy.sh  # clang-tidy (.clang-tidy) over src/, tools/, python/, runtime/: any warning fails
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Release -DTRUNKFES_SANITIZE=ON
cmake --build build-sanitize
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$PWD/tests/lsan_suppressions.txt" \
  ctest --test-dir build-sanitize --output-on-failure -j "$(nproc)" -LE long
