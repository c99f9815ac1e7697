#!/usr/bin/env bash
# Installs the Debian 12 packages rtmanip needs, but only those that are missing.
#   scripts/deps.sh cli   what building and running the command line needs (README command 1)
#   scripts/deps.sh       everything the test suite needs: also the tests, benchmarks,
#                         sanitizers, Arm cross toolchain, plotting and the layout check
#                         (clang-format 14) (README command 2),
#                         and the Python environment .venv (nanobind, scikit-build-core,
#                         numpy, pandas, pytest, dask[distributed], matplotlib with Pillow
#                         for drawing the arm) from the package index
#   scripts/deps.sh examples   the same, and python-control in .venv for examples/ and
#                         bench/peers
set -euo pipefail
CLI_PKGS=(cmake ninja-build g++ clang-14 libomp-14-dev libeigen3-dev libsundials-dev libnlopt-dev libnlopt-cxx-dev
          libyaml-cpp-dev libcli11-dev nlohmann-json3-dev liburdfdom-dev)
TEST_PKGS=(libgtest-dev libbenchmark-dev
           python3-matplotlib python3-dev python3-venv
           clang-14 libclang-rt-14-dev libomp-14-dev clang-format-14
           gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib)
PKGS=("${CLI_PKGS[@]}")
if [ "${1:-all}" != "cli" ]; then PKGS+=("${TEST_PKGS[@]}"); fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -ne 0 ]; then
  echo "rtmanip: installing missing Debian packages: ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if [ "${1:-all}" = "cli" ]; then exit 0; fi

# The Python side (python/, docs/python.md): a virtual environment in the repository with
# the build and test packages from the package index; Debian's packages stay for C++.
PY_PKGS=(nanobind scikit-build-core numpy pandas pytest "dask[distributed]" matplotlib)
PY_IMPORTS="nanobind, scikit_build_core, numpy, pandas, pytest, distributed, matplotlib, PIL"
if [ "${1:-all}" = "examples" ]; then
  PY_PKGS+=(control)
  PY_IMPORTS="$PY_IMPORTS, control"
fi
VENV="$(cd "$(dirname "$0")/.." && pwd)/.venv"
if [ ! -x "$VENV/bin/python" ]; then
  echo "rtmanip: creating the Python environment $VENV"
  python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import $PY_IMPORTS" 2>/dev/null; then
  echo "rtmanip: installing Python packages into $VENV: ${PY_PKGS[*]}"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check "${PY_PKGS[@]}"
fi
