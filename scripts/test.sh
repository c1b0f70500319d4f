#!/usr/bin/env bash
# The test command (README.md, docs/testing.md): installs what is missing, builds, checks format
# and lint (scripts/lint.sh), runs every test with ctest.
#   scripts/test.sh              all tests
#   scripts/test.sh -L unit      only the fast unit tests (any ctest arguments pass through)
# The build is warnings-as-errors (FFRIG_WERROR: -Wall -Wextra -Wpedantic -Werror on ffrig's own
# targets). Without arguments it then runs the checking builds: the unit tests and the
# integration tests labelled `sanitize` under ASan+UBSan and under TSan (scripts/sanitize.sh,
# ~15 min on 2 cores from a clean clone; FFRIG_SKIP_SANITIZE=1 skips them), and the fuzz
# targets for a bounded time (scripts/fuzz.sh, ~1 min after its first build; FFRIG_SKIP_FUZZ=1
# skips them).
set -euo pipefail
cd "$(dirname "$0")/.."
FFRIG_CMAKE_ARGS="-DFFRIG_WERROR=ON ${FFRIG_CMAKE_ARGS:-}" scripts/setup.sh
# Format and lint (scripts/lint.sh: clang-format on the C++, flake8 on the Python; seconds). A
# finding fails the run at its end; the tests still run, so one pass shows everything.
start=$SECONDS
lint_rc=0
scripts/lint.sh || lint_rc=$?
echo "test.sh: format and lint: $((SECONDS - start)) s"
jobs=$(nproc 2>/dev/null || echo 2)
all=$([ $# -eq 0 ] && echo 1 || echo 0)
(cd build && ctest --output-on-failure -j"$jobs" "$@")
# pytest's summary of the Python tests (python.bindings): ctest prints a passing test's output
# only into its log.
sed -n 's/^\(=\+ .*\(passed\|failed\|error\).* in [0-9.]\+s.*=\+\)$/pytest: \1/p' \
  build/Testing/Temporary/LastTest.log 2>/dev/null || true
# Each stage's wall time, for CI's 45-minute budget (docs/testing.md).
echo "test.sh: build and ctest: $SECONDS s"
# The documentation site (mkdocs.yml, docs/), as a user builds it; a warning fails it.
start=$SECONDS
mkdocs build --strict --quiet -d build/site
echo "test.sh: docs site (build/site): $((SECONDS - start)) s"
if [ "$all" = 1 ] && [ "${FFRIG_SKIP_SANITIZE:-0}" != 1 ]; then
  start=$SECONDS
  scripts/sanitize.sh
  echo "test.sh: sanitizer runs: $((SECONDS - start)) s"
fi
if [ "$all" = 1 ] && [ "${FFRIG_SKIP_FUZZ:-0}" != 1 ]; then
  start=$SECONDS
  scripts/fuzz.sh
  echo "test.sh: fuzzing: $((SECONDS - start)) s"
fi
if [ "$lint_rc" != 0 ]; then
  echo "test.sh: FAILED: scripts/lint.sh found format or lint errors (listed above, 'lint: ...')" >&2
  exit 1
fi
echo "test.sh: passed in $SECONDS s"
