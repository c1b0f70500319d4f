"""A multi-axis stage on the real rig (issue 26): one ffrig-plant for the coupled stage, a
ffrig-controller and a ffrig-logger per axis (each on its axis's bus), one ffrig-tuner --watch;
in lockstep (or with `realtime`, every controller on the plant's schedule) its theta sequence
(the axes' rows put back in the stacked order) equals the real `ffrig-session` on the same
config (its --session-json) bit for bit, each axis's guard applying what the engine's applies,
every task file complete; `ffrig-tuner --log` on its task files gives ffrig-session's updates;
and the stop rule's verdict is ffrig-session's, in every axis's
controller and in session.json (ffrig-report). The config's own limits, min_step floors
included. Arguments: the config (examples/gantry/gantry.toml or the three-axis
tests/gantry/gantry3.toml), the task count, `lockstep` or `realtime` (lateness is counted per
axis and only counted: the same bits), then `uncoupled` for [tuning] coupling = false (the
diagonal entries converge away from theta0: session.json's verdict is still the stop rule's)
and/or `live` for ffrig-tuner --live (each axis's task assembled from its bus's servo samples)."""
import os
import sys

import mimo_session
import rig

tasks = int(sys.argv[2]) if len(sys.argv) > 2 else 4
clock = sys.argv[3] if len(sys.argv) > 3 else "lockstep"
uncoupled = "uncoupled" in sys.argv[4:]
tuner = "live" if "live" in sys.argv[4:] else "watch"
work = rig.Workdir("mimo-lockstep")
config, axes = mimo_session.stage_config(work, sys.argv[1], tasks, clock,
                                         tuning="coupling = false" if uncoupled else "")

expected = mimo_session.session_record(work, config)
rig.check(len(expected["tasks"]) == tasks, f"ffrig-session ran {tasks} tasks")

procs = mimo_session.start_stage(work, config, axes, tuner)
controllers = {a: mimo_session.start_controller(work, config, a) for a in axes}
summaries = mimo_session.finish(work, procs, controllers, tasks)
indexes = mimo_session.axis_indexes(work, axes)
mimo_session.check_rig_equals_session(expected, summaries, indexes, tasks)
for a in axes:
    late = [t["overruns"] for t in summaries[a]["tasks"]]
    print(f"axis {a}: {clock}, tuner --{tuner}, late ticks per task {late}", flush=True)
# ffrig-tuner --log on the session's task files: any one axis's file names the task (the others
# are read beside it); the stacked update is ffrig-session's, bit for bit, with a row per axis.
for j, e in enumerate(expected["tasks"][:2]):
    if "update" not in e:
        continue
    name = f"task_{j:04d}.lcmlog"
    files = [os.path.join(work.file("log"), a, name) for a in axes]
    for given in (files[-1:], files):
        p = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config] +
                    [w for f in given for w in ("--log", f)])
        rig.check(p.returncode == 0, f"ffrig-tuner --log {given} ({p.stderr.strip()})")
        got = rig.json_lines(p.stdout)[-1]
        rig.check(got["theta_next"] == e["update"]["theta_next"],
                  f"task {j}: ffrig-tuner --log's theta_next {got['theta_next']} == "
                  f"ffrig-session's {e['update']['theta_next']}")
        rig.check([x["name"] for x in got["axes"]] == axes and
                  [x["file"] for x in got["axes"]] == files,
                  f"task {j}: --log names each axis's row and file ({got['axes']})")
report = mimo_session.check_verdict(work, config, expected, summaries)
print(f"ffrig-session: converged after {expected.get('converged_after')}; "
      f"session.json: {report['outcome']}", flush=True)
print("PASS")
