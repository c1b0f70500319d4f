"""A multi-axis stage on the real rig (issue 26): one ffrig-plant for the coupled stage, a
ffrig-controller and a ffrig-logger per axis (each on its axis's bus), one ffrig-tuner --watch;
in lockstep (or with `realtime`, every controller on the plant's schedule) its theta sequence
(the axes' rows put back in the stacked order) equals the real `ffrig-session` on the same
config (its --session-json) bit for bit, each axis's guard applying what the engine's applies,
every task file complete. The config's own limits, min_step floors included. Arguments: the
config (examples/gantry/gantry.toml or the three-axis tests/gantry/gantry3.toml), the task
count, and `realtime` for the realtime clock (lateness is counted per axis and only counted:
the same bits)."""
import json
import os
import re
import sys

import mimo_session
import rig

source = os.path.join(rig.SOURCE, sys.argv[1])
tasks = int(sys.argv[2]) if len(sys.argv) > 2 else 4
clock = sys.argv[3] if len(sys.argv) > 3 else "lockstep"
work = rig.Workdir("mimo-lockstep")
with open(source) as f:
    text = f.read()
axes = re.findall(r'^\[\[axes\]\]\s*\nname\s*=\s*"([A-Za-z0-9_]+)"', text, re.M)
rig.check(len(axes) >= 2, f"{sys.argv[1]} has {len(axes)} axes: {axes}")
text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {tasks}", text, flags=re.M)
# The process sections after the stage's tables (a TOML table may follow an array of tables).
config = work.config(text + f"""
[lcm]
key_file = "{work.key()}"
session_id = "{rig.SESSION_ID}"

[controller]
theta_timeout = 30.0
clock = "{clock}"

[logger]
dir = "{work.file('log')}"
""")

expected = mimo_session.session_record(work, config)
rig.check(len(expected["tasks"]) == tasks, f"ffrig-session ran {tasks} tasks")

procs = {"plant": rig.start(work, "ffrig-plant", "--config", config),
         "tuner": rig.start(work, "ffrig-tuner", "--config", config, "--watch")}
for a in axes:
    procs["logger_" + a] = rig.Process(work, "logger_" + a, [
        os.path.join(rig.BIN, "ffrig-logger"), "--config", config, "--axis", a])
controllers = {a: rig.Process(work, "controller_" + a, [
    os.path.join(rig.BIN, "ffrig-controller"), "--config", config, "--axis", a,
    "--summary", work.file(f"controller_{a}.json")]) for a in axes}
for a, c in controllers.items():
    code = c.wait(240)
    if code != 0:
        c.dump()
    rig.check(code == 0, f"controller of axis {a} finished the session and exited 0")
codes = rig.stop_all(procs)

summaries, indexes = {}, {}
for a in axes:
    with open(work.file(f"controller_{a}.json")) as f:
        summaries[a] = json.load(f)
    with open(os.path.join(work.file("log"), a, "index.json")) as f:
        indexes[a] = json.load(f)
mimo_session.check_rig_equals_session(expected, summaries, indexes, tasks)
for a in axes:
    late = [t["overruns"] for t in summaries[a]["tasks"]]
    print(f"axis {a}: {clock}, late ticks per task {late}", flush=True)
print("PASS")
