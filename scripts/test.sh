#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test with ctest.
#   scripts/test.sh              all tests
#   scripts/test.sh -L unit      only the fast unit tests (any ctest arguments pass through)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cd build
ctest --output-on-failure -j"$jobs" "$@"
