#!/bin/sh
# Peer comparison: times the same work in rtmanip and in numpy, python-control, scipy and
# Pinocchio (Python and C++) in one run, prints the ratios and writes
# <build-dir>/peers/results.{json,md}. Not part of ctest; exits non-zero on any failure.
#
# Usage: bench/peers/run.sh [build-dir]       (default build/release, a configured build)
# Environment: REPETITIONS (default 5), PYTHON (default python3), CXX (default c++).
#
# It builds the bench_peers_rtmanip target, creates a virtual environment in
# <build-dir>/peers-venv on first use (pip install numpy scipy control pin), compiles
# bench/peers/pinocchio_cpp.cpp against the headers of the pin package, and runs
# bench/peers/peers.py, then bench/peers/kdl_ik.cpp's and bench/peers/kdl_task_space.cpp's
# programs where KDL is installed and bench/peers/mujoco_closed_loop.py where the venv has
# the module and mujoco.
set -eu
here=$(CDPATH= cd -- "$(dirname -- "$0")" && pwd)
build=${1:-build/release}
[ -f "$build/CMakeCache.txt" ] || { echo "run.sh: $build is not a configured CMake build" >&2; exit 2; }
build=$(CDPATH= cd -- "$build" && pwd)
python=${PYTHON:-python3}
cxx=${CXX:-c++}
venv="$build/peers-venv"
out="$build/peers"
mkdir -p "$out"

cmake --build "$build" --target bench_peers_rtmanip

if ! "$venv/bin/python" -c "import numpy, scipy, control, pinocchio" 2>/dev/null; then
  echo "run.sh: creating $venv"
  "$python" -m venv "$venv"
  "$venv/bin/python" -m pip install --disable-pip-version-check -q numpy scipy control pin
fi

site=$("$venv/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
prefix="$site/cmeel.prefix"
[ -d "$prefix/include/pinocchio" ] || { echo "run.sh: no Pinocchio headers in $prefix" >&2; exit 1; }
eigen=$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)
exe="$out/pinocchio_cpp"
if [ ! -x "$exe" ] || [ "$here/pinocchio_cpp.cpp" -nt "$exe" ]; then
  echo "run.sh: compiling $exe (header-only Pinocchio, takes a minute or two)"
  # The definitions are those of Pinocchio's exported CMake target; -O3 -DNDEBUG as rtmanip's
  # Release build.
  # shellcheck disable=SC2086
  "$cxx" -std=c++17 -O3 -DNDEBUG -I"$prefix/include" $eigen \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    "$here/pinocchio_cpp.cpp" -o "$exe"
fi

"$venv/bin/python" "$here/peers.py" --rtmanip "$build/bench/bench_peers_rtmanip" \
  --pinocchio-cpp "$exe" --out "$out" --repetitions "${REPETITIONS:-5}"

# Inverse kinematics against KDL (bench/README.md): the kdl_ik target exists where CMake found
# Debian's liborocos-kdl-dev.
if cmake --build "$build" --target kdl_ik > /dev/null 2>&1; then
  "$build/bench/kdl_ik" --repetitions "${REPETITIONS:-5}" > "$out/kdl_ik.json"
  cat "$out/kdl_ik.json"
  # The task-space laws against the same laws on KDL's solvers, and the Panda's closed-loop
  # sample in contact (rtmanip only).
  cmake --build "$build" --target kdl_task_space > /dev/null
  "$build/bench/kdl_task_space" --repetitions "${REPETITIONS:-5}" > "$out/kdl_task_space.json"
  cat "$out/kdl_task_space.json"
else
  echo "run.sh: the KDL comparison needs liborocos-kdl-dev (apt-get install liborocos-kdl-dev, then reconfigure $build): not run" >&2
fi

# The closed loop against MuJoCo (section e of bench/README.md) needs the Release Python
# module and mujoco in the same venv: `$venv/bin/pip install ./python mujoco` once.
if "$venv/bin/python" -c "import rtmanip, mujoco" 2>/dev/null; then
  "$venv/bin/python" "$here/mujoco_closed_loop.py" --repetitions "${REPETITIONS:-5}" > "$out/mujoco.json"
  cat "$out/mujoco.json"
else
  echo "run.sh: the MuJoCo closed loop needs '$venv/bin/pip install ./python mujoco' (not run)" >&2
fi
