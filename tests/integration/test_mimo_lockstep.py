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

summaries = {}
for a in axes:
    with open(work.file(f"controller_{a}.json")) as f:
        summaries[a] = json.load(f)
    rig.check(summaries[a]["complete"] and len(summaries[a]["tasks"]) == tasks,
              f"axis {a}: complete, {tasks} tasks")


# Each axis's theta is its row of the stacked theta (its entries in the file's order).
def stacked(key, j=None):
    return mimo_session.stack(expected, {
        a: (summaries[a]["tasks"][j][key] if j is not None else summaries[a][key]).split()
        for a in axes})


for j, e in enumerate(expected["tasks"]):
    rig.check(stacked("theta_hex", j) == e["theta_hex"],
              f"task {j}: the axes' theta {stacked('theta_hex', j)} == ffrig-session's "
              f"{e['theta_hex']}")
rig.check(stacked("final_theta_hex") == expected["final_theta_hex"],
          f"final theta == ffrig-session's {expected['final_theta_hex']}")
updates = mimo_session.applied_per_axis(expected)
for a in axes:
    applied = sum(1 for t in summaries[a]["tasks"] for d in t.get("decisions", [])
                  if d["accepted"])
    rig.check(applied == updates[a] and applied >= 2,
              f"axis {a}: {applied} updates applied, ffrig-session's guard {updates[a]}")
    with open(os.path.join(work.file("log"), a, "index.json")) as f:
        index = json.load(f)
    rig.check(all(t["complete"] and t["missing"] == 0 for t in index["tasks"]) and
              len(index["tasks"]) == tasks, f"axis {a}: every task file complete")
    for t in summaries[a]["tasks"]:
        rig.check(t["loop_allocations"] == 0,
                  f"axis {a} task {t['task']}: no heap call in the loop")
    late = [t["overruns"] for t in summaries[a]["tasks"]]
    print(f"axis {a}: {clock}, late ticks per task {late}", flush=True)
print("PASS")
