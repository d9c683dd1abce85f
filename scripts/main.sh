#!/usr/bin/env bash
# Installs what is needed, builds, and runs the main job (the README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
# Until the reference study lands (issue 4), the main job analyses the test
# model and prints the speed figures.
./build/trunkfes inspect tests/data/toy_leg.osim
./build/trunkfes muscle-analysis tests/data/toy_leg.osim --sweep knee_angle:-110:0:5 -o results/toy_leg_muscle_analysis
./build/trunkfes bench --min-time 0.1 --repetitions 3
