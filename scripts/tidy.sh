#!/usr/bin/env bash
# Runs the clang-tidy 14 checks of .clang-tidy over the compiled parts in src/ (the
# libraries io and solvers, the real-time loop and the runner library; not the entries), or over
# the files given, against a configured build's compile_commands.json (default build/asan:
# README command 2 configures it).
#   scripts/tidy.sh [build-dir] [files...]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/asan}"
shift || true
if [ ! -f "$build/compile_commands.json" ]; then
  echo "scripts/tidy.sh: $build/compile_commands.json not found (configure a preset first)" >&2
  exit 2
fi
if [ "$#" -eq 0 ]; then
  set -- $(find src -name '*.cpp' -not -path 'src/entries/*' -not -path 'src/experiments/*' -not -path 'src/design/*' | sort)
fi
status=0
for f in "$@"; do
  echo "clang-tidy: $f"
  clang-tidy-14 --quiet -p "$build" "$f" || status=1
done
exit $status
