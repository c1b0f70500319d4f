#!/usr/bin/env bash
# Measures the rig over LCM beside a bare LCM round trip in the same run, in a private network
# namespace (host-only bus): lockstep samples/s; realtime at 2, 4 and 8 kHz against bare LCM
# paced at the same rate with both ends at the rig's SCHED_FIFO priority (late ticks, u->y
# p50/p99/p99.9, the logger's lost samples, whether every task tuned); the latency from a task's
# last sample to the new theta. About two minutes.
#   scripts/bench_rig.sh [REPEATS]     (default 3; medians are printed)
set -euo pipefail
cd "$(dirname "$0")/.."
exec tests/integration/in_netns.sh python3 scripts/bench_rig.py "${1:-3}"
