#!/usr/bin/env bash
# Times the full default study (5 methods, m = 200, 10 updates, N = 6000) and prints ratios
# against baselines run in the same invocation (the machine is shared and noisy: medians of
# REPEAT runs, and ratios rather than absolute times):
#   - the straightforward NumPy/SciPy version of the same Monte Carlo (bench/numpy_study.py, one
#     core, no figures), the issue's yardstick, against the whole ffrig-study command WITH its
#     figures (Fig. 4-6) and without, and on one core without figures in turns with it (the
#     median of the pairs' ratios);
#   - ffrig-study --loop simulated (the controller and plant objects sample by sample).
# Then the figures alone: ffrig-study's own (C++, PLplot; its "... s plots") and the reference
# rendering scripts/study_plots.py on the study's folder (Python start included); how the study's
# cost grows (realizations, tasks, N, n_theta = 2, 4, 8), and the per-update Google Benchmark.
#   scripts/bench_study.sh            build, then time (REPEAT=3)
#   REPEAT=5 scripts/bench_study.sh   median of 5 runs
#   NUMPY=0 scripts/bench_study.sh    skip the NumPy yardstick (~5 s a run)
#   GROWTH=0 scripts/bench_study.sh   skip the cost-growth table
#   BUILD=0 scripts/bench_study.sh    time what build/ holds (ffrig-study at least), no set-up
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${BUILD:-1}" != 0 ]; then
  FFRIG_SKIP_INSTALL=${FFRIG_SKIP_INSTALL:-1} scripts/setup.sh >/dev/null
fi
repeat=${REPEAT:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
seconds() {  # command...: wall seconds of one run
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null || { echo "bench_study: failed: $*" >&2; return 1; }
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }'
}
cpu_seconds() {  # command...: CPU seconds (user + sys, its children included) of one run
  ( "$@" >/dev/null || exit 1; times ) | awk 'NR == 2 {
    split($1, u, /[ms]/); split($2, s, /[ms]/); printf "%.3f\n", u[1] * 60 + u[2] + s[1] * 60 + s[2] }'
}
time_study() {  # ffrig-study options...
  for _ in $(seq "$repeat"); do seconds build/bin/ffrig-study --out "$out" "$@" || exit 1; done |
    median
}
cores=$(nproc)
t_fig=$(time_study --threads 0)
# CPU time as well: on a loaded machine it grows far less than wall time.
c_fig=$(for _ in $(seq "$repeat"); do
  cpu_seconds build/bin/ffrig-study --out "$out" --threads 0 || exit 1; done | median)
t_all=$(time_study --threads 0 --no-plots)
t_one=$(time_study --threads 1 --no-plots)
t_sim=$(time_study --threads 0 --no-plots --loop simulated)
# The C++ figures' own time, as ffrig-study writes it (--timings: JSON), median of the runs.
# json_key FILE KEY...: the keys' values in a JSON file, space-separated.
json_key() {
  /usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1]))
print(" ".join(str(d[k]) for k in sys.argv[2:]))' "$@"
}
p_fig=$(for _ in $(seq "$repeat"); do
  build/bin/ffrig-study --out "$out" --threads 0 --timings "$out/timings.json" >/dev/null || exit 1
  json_key "$out/timings.json" plots_s
done | median)
t_plot=$(for _ in $(seq "$repeat"); do
  seconds /usr/bin/python3 build/share/ffrig/study_plots.py "$out" || exit 1; done | median)
echo "full default study, median of ${repeat} (wall, incl. start-up and writing the outputs; load average $(cut -d' ' -f1-3 /proc/loadavg)):"
echo "  ffrig-study with Fig. 4-6:    ${t_fig} s on ${cores} cores (${c_fig} s CPU)"
echo "  ffrig-study --no-plots:       ${t_all} s on ${cores} cores, ${t_one} s on 1 core"
echo "  ffrig-study --loop simulated: ${t_sim} s on ${cores} cores (no plots)"
echo "  the figures alone (C++, in ffrig-study): ${p_fig} s (target <= 0.5 s);" \
  "added to the study's wall time: $(awk -v f="$t_fig" -v a="$t_all" 'BEGIN { printf "%.3f", f - a }') s"
echo "  the reference rendering (study_plots.py on the same folder, Python start included): ${t_plot} s"
awk -v a="$t_all" -v o="$t_one" -v s="$t_sim" -v c="$cores" 'BEGIN {
  printf "  thread scaling %.2fx on %d cores; superposed vs simulated loop: %.1fx\n", o / a, c, s / a }'
if [ "${NUMPY:-1}" != 0 ]; then
  # The yardstick and ffrig-study on one core, run in turns: the machine's speed drifts over
  # the minute the runs take (by a third on a shared 2-core guest), and a pair run back to back
  # sees the same machine, so the 1-core ratio is the median of the pairs' ratios.
  np_runs=$(for _ in $(seq "$repeat"); do
    /usr/bin/python3 bench/numpy_study.py --json "$out/numpy_study.json" >/dev/null || exit 1
    echo "$(json_key "$out/numpy_study.json" seconds cpu_seconds)" \
      "$(seconds build/bin/ffrig-study --out "$out" --threads 1 --no-plots)"
  done)
  t_np=$(awk '{print $1}' <<<"$np_runs" | median)
  c_np=$(awk '{print $2}' <<<"$np_runs" | median)
  t_one_paired=$(awk '{print $3}' <<<"$np_runs" | median)
  r_pairs=$(awk '{printf "%.3f\n", $1 / $3}' <<<"$np_runs" | sort -g)
  echo "  NumPy/SciPy yardstick (bench/numpy_study.py, 1 core, Monte Carlo only): ${t_np} s (${c_np} s CPU)"
  awk -v f="$t_fig" -v a="$t_all" -v n="$t_np" -v c="$cores" 'BEGIN {
    printf "  ffrig-study vs the yardstick: %.1fx with its figures (target >= 5), %.1fx without (%d cores)\n",
      n / f, n / a, c }'
  awk -v r="$(median <<<"$r_pairs")" -v lo="$(head -n 1 <<<"$r_pairs")" \
    -v hi="$(tail -n 1 <<<"$r_pairs")" -v o="$t_one_paired" -v n="$repeat" 'BEGIN {
    printf "  on 1 core, without figures (%d runs of each in turns, ffrig-study %s s): %.1fx, the median of the pairs'"'"' ratios (%.1f-%.1fx; target >= 7)\n",
      n, o, r, lo, hi }'
  awk -v f="$c_fig" -v n="$c_np" 'BEGIN {
    printf "  in CPU time: %.1fx with its figures (the yardstick on 1 core, ffrig-study on all)\n", n / f }'
fi
if [ "${GROWTH:-1}" != 0 ]; then
  # How the cost grows, from a base of prop alone, m = 50, 5 updates, N = 6000, 2 basis
  # functions (the paper's), no figures, all cores; one thing changed a row. n_theta = 4 and 8
  # add velocity, jerk and the 5th to 8th differences with theta0 = 0 (the plant stays the
  # paper's), so that every update estimates them.
  row() {  # label, realizations, updates, N, config
    local t
    t=$(time_study --methods prop --realizations "$2" --tasks "$3" --samples "$4" --config "$5" \
      --no-plots --threads 0)
    printf "  | %-40s | %6s |\n" "$1" "$t"
  }
  paper=config/paper.toml
  echo "how the study's cost grows (wall s, median of ${repeat}; base: prop, m = 50, 5 updates, N = 6000, n_theta = 2):"
  echo "  | changed                                  | wall s |"
  echo "  |---|---|"
  row "base" 50 5 6000 $paper
  row "realizations 100" 100 5 6000 $paper
  row "realizations 200" 200 5 6000 $paper
  row "updates 10" 50 10 6000 $paper
  row "updates 20" 50 20 6000 $paper
  row "N 12000" 50 5 12000 $paper
  row "N 24000" 50 5 24000 $paper
  row "n_theta 4 (v, a, j, s)" 50 5 6000 bench/study_ntheta4.toml
  row "n_theta 8 (v, a, j, s, d5-d8; lambda/100)" 50 5 6000 bench/study_ntheta8.toml
fi
build/bin/ffrig-bench-update --benchmark_repetitions="$repeat" \
  --benchmark_report_aggregates_only=true 2>/dev/null | grep -E "median|Benchmark" || true
