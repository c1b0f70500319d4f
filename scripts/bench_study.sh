#!/usr/bin/env bash
# Times the full default study (5 methods, m = 200, 10 updates, N = 6000) on all cores and on
# one, and runs the per-update benchmark. Yardstick: a straightforward NumPy/SciPy version of
# the same study takes ~5 s on one core of the reference machine.
#   scripts/bench_study.sh            build, then time
#   REPEAT=5 scripts/bench_study.sh   median of 5 runs
set -euo pipefail
cd "$(dirname "$0")/.."
FFRIG_SKIP_INSTALL=${FFRIG_SKIP_INSTALL:-1} scripts/setup.sh >/dev/null
repeat=${REPEAT:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
time_study() {  # threads
  for _ in $(seq "$repeat"); do
    t0=$(date +%s.%N)
    build/bin/ffrig-study --threads "$1" --no-plots --out "$out" >/dev/null
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }'
  done | median
}
build/bin/ffrig-bench-update --benchmark_repetitions="$repeat" \
  --benchmark_report_aggregates_only=true 2>/dev/null | grep -E "median|Benchmark" || true
cores=$(nproc)
t_all=$(time_study 0)
t_one=$(time_study 1)
echo "full default study: ${t_all} s wall on ${cores} cores, ${t_one} s on 1 core (median of ${repeat})"
awk -v a="$t_all" -v o="$t_one" -v c="$cores" 'BEGIN {
  printf "vs the 5 s NumPy/SciPy yardstick: %.1fx (all cores), %.1fx (1 core); thread scaling %.2fx on %d cores\n", 5 / a, 5 / o, o / a, c }'
