"""A multi-axis stage on the real rig (issue 26): one ffrig-plant for the coupled stage, a
ffrig-controller and a ffrig-logger per axis (each on its axis's bus), one ffrig-tuner --watch;
in lockstep (or with `realtime`, every controller on the plant's schedule) its theta sequence
(the axes' rows put back in the stacked order) equals the in-process multi-axis loop's
(mimo_inprocess_thetas) bit for bit, every update applied on every axis, every task file
complete. Arguments: the config (examples/gantry/gantry.toml or the
three-axis tests/gantry/gantry3.toml), the task count, and `realtime` for the realtime clock
(lateness is counted per axis and only counted: the same bits)."""
import json
import os
import re
import sys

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
# Step floors that let a parameter leave its theta_init of 0 on the first update (the example's
# own floors hold v[x,x] at 0 -> 2 N s/m per update): the test is about the rig's bits.
text = re.sub(r"^min_step\s*=\s*\[(.*?)\]",
              lambda m: "min_step = [" + ", ".join(["1000.0"] * len(m.group(1).split(","))) + "]",
              text, flags=re.M)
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

expected = rig.run([os.path.join(rig.TEST_BIN, "mimo_inprocess_thetas"), config], timeout=120)
rig.check(expected.returncode == 0, f"in-process multi-axis loop ran ({expected.stderr.strip()})")
expected = json.loads(expected.stdout)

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

# Each axis's theta is its row of the stacked theta; the rows of every axis, in theta's order,
# are the in-process theta. The rows are the entries of each drive in the file's order.
entries = re.findall(r'^\[\[feedforward\]\]\s*\ndrive\s*=\s*"([A-Za-z0-9_]+)"', text, re.M)
sizes = [len(re.findall(r"\{\s*name", block)) for block in
         re.findall(r"^\[\[feedforward\]\][^\[]*?functions\s*=\s*\[(.*?)\]\s*$", text,
                    re.M | re.S)]
rig.check(len(entries) == len(sizes), f"{len(entries)} entries of Cff: drives {entries}")
order = []  # (axis, index in its row) of each stacked parameter
seen = {a: 0 for a in axes}
for drive, n in zip(entries, sizes):
    for _ in range(n):
        order.append((drive, seen[drive]))
        seen[drive] += 1


def stacked(key, j=None):
    rows = {a: (summaries[a]["tasks"][j][key] if j is not None else summaries[a][key]).split()
            for a in axes}
    return " ".join(rows[a][i] for a, i in order)


for j, e in enumerate(expected["tasks"]):
    rig.check(stacked("theta_hex", j) == e["theta_hex"],
              f"task {j}: the axes' theta {stacked('theta_hex', j)} == in-process {e['theta_hex']}")
rig.check(stacked("final_theta_hex") == expected["final_theta_hex"],
          f"final theta == in-process {expected['final_theta_hex']}")
updates = sum(1 for e in expected["tasks"] if e["update_due"] and e["accepted"])
for a in axes:
    applied = sum(1 for t in summaries[a]["tasks"] for d in t.get("decisions", [])
                  if d["accepted"])
    rig.check(applied == updates and updates >= 2, f"axis {a}: {applied} updates applied")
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
