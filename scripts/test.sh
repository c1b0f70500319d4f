#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test with ctest.
#   scripts/test.sh              all tests
#   scripts/test.sh -L unit      only the fast unit tests (any ctest arguments pass through)
# Without arguments it also runs the fuzz targets for a bounded time (scripts/fuzz.sh, ~1 min
# after its first build; FFRIG_SKIP_FUZZ=1 skips them).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
fuzz=$([ $# -eq 0 ] && [ "${FFRIG_SKIP_FUZZ:-0}" != 1 ] && echo 1 || echo 0)
(cd build && ctest --output-on-failure -j"$jobs" "$@")
# pytest's summary of the Python tests (python.bindings): ctest prints a passing test's output
# only into its log.
sed -n 's/^\(=\+ .*\(passed\|failed\|error\).* in [0-9.]\+s.*=\+\)$/pytest: \1/p' \
  build/Testing/Temporary/LastTest.log 2>/dev/null || true
if [ "$fuzz" = 1 ]; then
  scripts/fuzz.sh
fi
