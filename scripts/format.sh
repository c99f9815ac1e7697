#!/usr/bin/env bash
# Lays out every C++ file of the tree as .clang-format says (clang-format 14, the version the
# ctest test `format` checks with; scripts/deps.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
find include src apps tests bench python/src -name '*.cpp' -o -name '*.hpp' -o -name '*.h' |
  xargs clang-format-14 -i
