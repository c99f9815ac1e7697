#!/usr/bin/env bash
# Set-up command 1: install what the command line needs, build only the rtmanip target
# (and the libraries it links), run the default scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh cli
cmake --workflow --preset cli
build/cli/apps/rtmanip run
