#!/usr/bin/env bash
# Measures the rig over LCM beside a bare LCM round trip in the same run, in a private network
# namespace (host-only bus): lockstep samples/s against the best plain liblcm ping-pong; the
# latency from a task's last sample to the new theta, its steps and the logger's and tuner's
# peak memory, at each N of --theta-n; realtime at 2, 4 and 8 kHz against bare LCM paced at the
# same rate with both ends at the rig's SCHED_FIFO priority (late ticks, u->y p50/p99/p99.9, the
# logger's lost samples, whether every task tuned). Then the multi-axis part (issue 26's scale
# figure, scripts/bench_mimo.py): the 6-axis stage tests/gantry/six_axis.toml, each of its sessions
# interleaved with one of the one-axis rig: lockstep samples/s against six one-axis rigs one after
# the other, late ticks per axis at 2 kHz against the one-axis rig's (criterion: at most 1.5 x).
# A few minutes (more with large N).
#   scripts/bench_rig.sh [REPEATS] [--theta-n 6000,60000,600000] [--no-realtime]
#                        [--no-multi-axis | --multi-axis-only] [--no-lockstep]
#   (REPEATS default 3; medians are printed)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -eq 0 ] && set -- 3
# A run that succeeded prints no error line (from the rig's processes, liblcm or the bare
# ping-pong): one is a fault of the bench or of the rig, and fails the run here (a line with the
# word "error", as liblcm's "Error: lcm_handle read: ...", or a process's ": cannot ...").
out=$(mktemp)
trap 'rm -f "$out"' EXIT
rc=0
tests/integration/in_netns.sh /usr/bin/python3 scripts/bench_rig.py "$@" 2>&1 | tee "$out" || rc=$?
[ "$rc" -ne 0 ] && exit "$rc"
if grep -niE '\berror\b|: cannot ' "$out" >&2; then
  echo "bench_rig: the run printed the error lines above (line numbers of its output)" >&2
  exit 1
fi
