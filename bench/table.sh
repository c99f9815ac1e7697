#!/bin/sh
# One table over every per-call benchmark (each step() and derivative()): CPU ns per call,
# allocations per call (must be 0: exits non-zero otherwise) and fraction of a 1 ms period.
# Usage: bench/table.sh [build-dir] [--repetitions N] [--min-time S] [--json FILE]
# (build-dir defaults to build/release; build the bench_* targets first.)
set -eu
here=$(CDPATH= cd -- "$(dirname -- "$0")" && pwd)
exec python3 "$here/table.py" "$@"
