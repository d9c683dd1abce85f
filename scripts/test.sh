#!/usr/bin/env bash
# Builds trunkfes and runs every test (the README's test command; .ci/run calls it): once as
# released, once with AddressSanitizer and UndefinedBehaviorSanitizer (any report fails) over the
# `unit` tests and the `integration` tests that exercise memory (CMakeLists.txt says which).
# The long QP test (ctest label `long`) is left out: `ctest --test-dir build -L long -j 2`.
# Each step prints its wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
step() {
  local t0=$SECONDS
  "$@"
  echo "test.sh: $((SECONDS - t0)) s: $*"
}
step bash scripts/install_dependencies.sh
step bash scripts/format.sh --check  # the tree is formatted (.clang-format)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
step cmake --build build
step ctest --test-dir build --output-on-failure -j "$(nproc)" -LE long
step bash scripts/tidy.sh  # clang-tidy (.clang-tidy; scope: docs/development.md): any warning fails
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Release -DTRUNKFES_SANITIZE=ON
step cmake --build build-sanitize
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$PWD/tests/lsan_suppressions.txt" \
  step ctest --test-dir build-sanitize --output-on-failure -j "$(nproc)" -LE long
echo "test.sh: every step passed in $SECONDS s"
