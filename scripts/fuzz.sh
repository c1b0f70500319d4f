#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang under ASan and UBSan in build-fuzz/, writes
# their seed corpus (a task file like the logger's, one genuine message per type, configs) and runs each
# target for a bounded time. Fails on any crash, sanitizer report, leak, timeout or allocation
# over the limit. Run by scripts/test.sh (FFRIG_SKIP_FUZZ=1 skips it).
#   scripts/fuzz.sh                  each target FFRIG_FUZZ_SECONDS (default 30) seconds
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FFRIG_FUZZ_SECONDS:-30}
build=${FFRIG_FUZZ_BUILD_DIR:-build-fuzz}
cxx=${FFRIG_FUZZ_CXX:-clang++-14}
command -v "$cxx" >/dev/null || { echo "fuzz.sh: $cxx not found (scripts/setup.sh installs clang-14)" >&2; exit 2; }

cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFFRIG_FUZZ=ON -DFFRIG_BUILD_TESTS=OFF -DFFRIG_BUILD_BENCHMARKS=OFF -DFFRIG_JAVA=OFF >/dev/null
cmake --build "$build" -j"${FFRIG_FUZZ_JOBS:-2}" --target fuzz_task_log fuzz_messages fuzz_config make_seed_corpus

corpus="$build/fuzz/corpus"
rm -rf "$corpus"
"$build/fuzz/make_seed_corpus" "$corpus/seed"
cp config/paper.toml "$corpus/seed/config/"
status=0
for target in task_log messages config; do
  mkdir -p "$corpus/$target"
  # -malloc_limit_mb: one allocation over 512 MB is a failure (the issue's inflated lengths).
  # -max_len 65536: the full seed task file is cut to a prefix; the short one fits whole.
  echo "fuzz.sh: fuzz_$target for $seconds s"
  if ! "$build/fuzz/fuzz_$target" "$corpus/$target" "$corpus/seed/$target" \
      -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -malloc_limit_mb=512 \
      -timeout=10 -print_final_stats=1 -artifact_prefix="$build/fuzz/crash-$target-" \
      2>"$build/fuzz/$target.log"; then
    tail -n 60 "$build/fuzz/$target.log" >&2
    echo "fuzz.sh: fuzz_$target FAILED (inputs: $build/fuzz/crash-$target-*)" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^Done" "$build/fuzz/$target.log" || true
  fi
done
exit $status
