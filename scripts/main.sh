#!/usr/bin/env bash
# Installs what is needed, builds, and runs the main job (the README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
# The main job: the reference study on the built-in seated model with the search for the best
# channel set, then the model's verification against published data and the speed figures.
./build/trunkfes study studies/reference.toml --select --robustness -o results/reference
# verify exits 3 when an asserted check misses (it has still written everything): say so and go on.
status=0
./build/trunkfes verify -o results/verification || status=$?
if ((status == 3)); then echo "main.sh: verification: some checks miss (listed above as MISS)"; elif ((status != 0)); then exit "$status"; fi
./build/trunkfes bench --min-time 0.1 --repetitions 3
