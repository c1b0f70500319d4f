#!/usr/bin/env bash
# Measures the rig over LCM beside a bare LCM round trip in the same run, in a private network
# namespace (host-only bus): lockstep samples/s, realtime overruns and u->y latency at
# Ts = 0.5 ms, and the latency from a task's last sample to the new theta at the controller.
#   scripts/bench_rig.sh [REPEATS]     (default 3; medians are printed)
set -euo pipefail
cd "$(dirname "$0")/.."
exec tests/integration/in_netns.sh python3 scripts/bench_rig.py "${1:-3}"
