#!/usr/bin/env bash
# Times the full default study (5 methods, m = 200, 10 updates, N = 6000) and prints ratios
# against baselines run in the same invocation (the machine is shared and noisy: medians of
# REPEAT runs, and ratios rather than absolute times):
#   - the straightforward NumPy/SciPy version of the same study (bench/numpy_study.py, one core),
#     the issue's yardstick;
#   - ffrig-study --loop simulated (the controller and plant objects sample by sample).
# Then the per-update Google Benchmark.
#   scripts/bench_study.sh            build, then time (REPEAT=3)
#   REPEAT=5 scripts/bench_study.sh   median of 5 runs
#   NUMPY=0 scripts/bench_study.sh    skip the NumPy yardstick (~5 s a run)
set -euo pipefail
cd "$(dirname "$0")/.."
FFRIG_SKIP_INSTALL=${FFRIG_SKIP_INSTALL:-1} scripts/setup.sh >/dev/null
repeat=${REPEAT:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
seconds() {  # command...: wall seconds of one run
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }'
}
time_study() {  # ffrig-study options...
  for _ in $(seq "$repeat"); do seconds build/bin/ffrig-study --no-plots --out "$out" "$@"; done |
    median
}
cores=$(nproc)
t_all=$(time_study --threads 0)
t_one=$(time_study --threads 1)
t_sim=$(time_study --threads 0 --loop simulated)
echo "full default study, median of ${repeat} (wall, incl. start-up and writing the outputs):"
echo "  ffrig-study:                  ${t_all} s on ${cores} cores, ${t_one} s on 1 core"
echo "  ffrig-study --loop simulated: ${t_sim} s on ${cores} cores"
awk -v a="$t_all" -v o="$t_one" -v s="$t_sim" -v c="$cores" 'BEGIN {
  printf "  thread scaling %.2fx on %d cores; superposed vs simulated loop: %.1fx\n", o / a, c, s / a }'
if [ "${NUMPY:-1}" != 0 ]; then
  t_np=$(for _ in $(seq "$repeat"); do
    /usr/bin/python3 bench/numpy_study.py | sed -n 's/^numpy-study: \([0-9.]*\) s.*/\1/p'
  done | median)
  echo "  NumPy/SciPy yardstick (bench/numpy_study.py, 1 core, Monte Carlo only): ${t_np} s"
  awk -v a="$t_all" -v o="$t_one" -v n="$t_np" -v c="$cores" 'BEGIN {
    printf "  ffrig-study vs the yardstick: %.1fx (%d cores), %.1fx (1 core)\n", n / a, c, n / o }'
fi
build/bin/ffrig-bench-update --benchmark_repetitions="$repeat" \
  --benchmark_report_aggregates_only=true 2>/dev/null | grep -E "median|Benchmark" || true
