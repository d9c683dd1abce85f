#!/usr/bin/env bash
# Installs what is needed, builds, and runs the main job (the README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
# Until the reference study lands (issue 4), the main job verifies the seated
# model, analyses it along a pelvic-pitch sweep and prints the speed figures.
./build/trunkfes inspect models/seated_trunk_hip.osim
./build/trunkfes verify -o results/verification
./build/trunkfes muscle-analysis models/seated_trunk_hip.osim --sweep pelvic_pitch:-10:20:1 -o results/seated_muscle_analysis
./build/trunkfes bench --min-time 0.1 --repetitions 3
