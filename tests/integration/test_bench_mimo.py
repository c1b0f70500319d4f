"""The 6-axis stage of scripts/bench_rig.sh (issue 26's scale figure) cannot rot: the bench's own
lockstep session (scripts/bench_mimo.py: its config from tests/gantry/six_axis.toml, N and tasks
as the bench runs them, its processes: one plant, a controller and a logger per axis, one tuner)
completes, and its theta sequence (every axis's row, stacked) equals the real `ffrig-session` on
the same config bit for bit, each axis's guard applying what the engine's applies. Nothing here
is timed: the bench measures, this holds the bits."""
import os
import sys

import mimo_session
import rig

sys.path.insert(0, os.path.join(rig.SOURCE, "scripts"))
import bench_mimo  # noqa: E402

TASKS = 2
work = rig.Workdir("bench-mimo")
bench = bench_mimo.Bench(exe=lambda name: os.path.join(rig.BIN, name), fifo=None,
                         key=work.key(), work=work.path, repeats=1, one_axis_session=None,
                         tuned=None, realtime=False)
config, result = bench_mimo.mimo_session(bench, "lockstep", TASKS, bench_mimo.LOCKSTEP_N)
rig.check(len(result) == 6, f"six axes: {list(result)}")
expected = mimo_session.session_record(work, config)
rig.check(len(expected["tasks"]) == TASKS, f"ffrig-session ran {TASKS} tasks")
mimo_session.check_rig_equals_session(expected, {a: s for a, (s, _) in result.items()},
                                      {a: i for a, (_, i) in result.items()}, TASKS)
print("PASS")
