#!/usr/bin/env bash
# CI's checking builds: the unit tests and the integration tests labelled `sanitize` under
# ASan + UBSan (build-asan/) and under TSan (build-tsan/), with clang, -O1 -g, only the targets
# those tests run. Fails on any test failure and on any sanitizer report, whichever process
# wrote it (each report also goes to a file: a report from a process whose exit code a test does
# not look at still fails the run). Run by scripts/test.sh (FFRIG_SKIP_SANITIZE=1 skips it).
#   scripts/sanitize.sh              both builds
#   scripts/sanitize.sh asan|tsan    one of them
set -euo pipefail
cd "$(dirname "$0")/.."
cxx=${FFRIG_SANITIZE_CXX:-clang++-14}
jobs=${FFRIG_SANITIZE_JOBS:-$(nproc 2>/dev/null || echo 2)}
command -v "$cxx" >/dev/null || { echo "sanitize.sh: $cxx not found (scripts/setup.sh installs clang-14)" >&2; exit 2; }

# What the unit tests and the `sanitize` integration tests run (tests/integration/CMakeLists.txt).
# Every unit-test binary: gtest_discover_tests lists only the tests of binaries that were built,
# so one left out here would silently not run.
targets=(ffrig_unit_tests ffrig_rig_unit_tests ffrig_node_unit_tests ffrig_lab_unit_tests ffrig_figure_unit_tests
         ffrig_import_tests ffrig-export ffrig-plant ffrig-controller ffrig-logger ffrig-tuner ffrig-status
         inprocess_thetas rig_probe rig_attacker servo_late_count announce_task_file)
suppressions=$PWD/tests/sanitizers

run() {
  local name=$1 sanitizers=$2 dir=build-$1
  mkdir -p "$dir"
  if ! cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DFFRIG_SANITIZE="$sanitizers" -DFFRIG_JAVA=OFF \
      -DFFRIG_BUILD_BENCHMARKS=OFF >"$dir/configure.log" 2>&1; then
    cat "$dir/configure.log" >&2
    echo "sanitize.sh: configuring $dir failed" >&2
    return 1
  fi
  echo "sanitize.sh: building $dir ($sanitizers)"
  cmake --build "$dir" -j"$jobs" --target "${targets[@]}"
  local reports=$PWD/$dir/sanitizer-reports
  rm -rf "$reports" && mkdir -p "$reports"
  # halt_on_error: the first finding ends the process with a failing exit code (UBSan: also
  # -fno-sanitize-recover=all). Each build gets only its own sanitizers' options: the TSan
  # runtime also reads UBSAN_OPTIONS, whose log_path would rename its reports.
  local common="halt_on_error=1"
  local -a options
  # print_suppressions=0: LeakSanitizer would otherwise write its list of matched suppressions
  # (fontconfig's caches behind PLplot, lsan.supp) to the report folder at every clean exit, and
  # any file there fails the run; a leak that is not suppressed is still reported.
  case "$name" in
    asan) options=("ASAN_OPTIONS=$common:detect_leaks=1:log_path=$reports/asan"
                   "LSAN_OPTIONS=suppressions=$suppressions/lsan.supp:print_suppressions=0"
                   "UBSAN_OPTIONS=$common:print_stacktrace=1:log_path=$reports/ubsan") ;;
    tsan) options=("TSAN_OPTIONS=$common:exitcode=66:second_deadlock_stack=1:log_path=$reports/tsan:suppressions=$suppressions/tsan.supp") ;;
  esac
  local rc=0
  echo "sanitize.sh: $dir: unit tests and the integration tests labelled sanitize"
  # No retries: a failure here is a finding. (A logger test that failed 1 run in ~6 under ASan
  # was an uninitialised task_end_t.status in the test's stand-in task; LCM's generated structs
  # are not initialised, so every message built for sending is value-initialised with {}.)
  (cd "$dir" && env "${options[@]}" ctest --output-on-failure -j"$jobs" \
    -L '^(unit|sanitize)$') || rc=$?
  if compgen -G "$reports/*" >/dev/null; then
    for f in "$reports"/*; do
      echo "=== $f" >&2
      head -n 80 "$f" >&2
    done
    echo "sanitize.sh: $dir: sanitizer reports (above; all in $reports)" >&2
    rc=1
  fi
  [ $rc -eq 0 ] && echo "sanitize.sh: $dir: clean"
  return $rc
}

status=0
case "${1:-both}" in
  asan) run asan address,undefined || status=1 ;;
  tsan) run tsan thread || status=1 ;;
  both)
    run asan address,undefined || status=1
    run tsan thread || status=1
    ;;
  *) echo "usage: scripts/sanitize.sh [asan|tsan]" >&2; exit 2 ;;
esac
exit $status
