#!/usr/bin/env bash
# Installs the Debian 12 packages trunkfes builds with (idempotent, non-interactive).
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config
  clang-format         # scripts/format.sh (the test command checks the format)
  clang-tidy libomp-dev  # scripts/tidy.sh (the test command runs it; clang needs its own omp.h)
  libeigen3-dev        # linear algebra
  libpugixml-dev       # XML parser for .osim model files
  nlohmann-json3-dev   # JSON output
  libcli11-dev         # command line
  libgtest-dev libgmock-dev  # tests
  libglpk-dev          # tests: GLPK, the independent LP solver the QP verdicts and solve_lp are checked against
  libtomlplusplus-dev  # study files (TOML)
  libqhull-dev         # convex hulls (hand-force polytopes)
  libsimbody-dev       # forward dynamics of the seated model (simulate)
  coinor-libipopt-dev  # tests only: an independent solver for the QP
  libbenchmark-dev     # trunkfes bench
  libplplot-dev plplot-driver-cairo fonts-dejavu-core  # figures (PNG and SVG)
  pybind11-dev python3-dev python3-numpy  # the Python module (import trunkfes), for /usr/bin/python3
  python3-pytest python3-matplotlib       # its tests, and the example that draws with matplotlib
  python3-pandas                          # the results as pandas tables (to_pandas), and its tests
  python3-venv python3-pip python3-setuptools python3-wheel  # pip install . (pyproject.toml), tested in a venv
  chromium chromium-driver python3-selenium  # tests: the interactive report in a real (headless) browser
  openmpi-bin libopenmpi-dev                 # mpirun -np N trunkfes select (-DTRUNKFES_MPI=OFF builds without)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
