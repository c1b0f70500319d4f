"""Issue 26: ffrig-session on the multi-axis configs. examples/gantry/gantry.toml (x, y) and
tests/gantry/gantry3.toml (x, y1, y2) converge: every axis's rms(e) of the last task within
1.25 lambda. With the coupling entries switched off (--set tuning.coupling=false) the cross-talk
leaves both axes far above lambda. --session-json writes session.json's schema with "axes"; a
one-axis [[axes]] file prints what its one-axis config prints; a bad file is refused naming its
line."""
import json
import os
import re

import jsonschema

import rig

SESSION = os.path.join(rig.BIN, "ffrig-session")
GANTRY = os.path.join(rig.SOURCE, "examples", "gantry", "gantry.toml")
GANTRY3 = os.path.join(rig.SOURCE, "tests", "gantry", "gantry3.toml")
ONE_AXIS = os.path.join(rig.SOURCE, "tests", "gantry", "one_axis.toml")
PAPER = os.path.join(rig.SOURCE, "config", "paper.toml")
work = rig.Workdir("gantry-session")


def session(*args):
    p = rig.run([SESSION, *args], timeout=120)
    print(p.stdout[-3000:] + p.stderr)
    return p


def last_ratios(stdout):
    """{axis: rms(e)/lambda} of the transcript's last line on them."""
    line = [ln for ln in stdout.splitlines() if ln.startswith("last task's rms(e): ")]
    rig.check(len(line) == 1, "the transcript ends with the last task's rms(e) per axis")
    ratio = r"(\w+) [0-9.e+-]+ m = ([0-9.]+) lambda"
    return {m[0]: float(m[1]) for m in re.findall(ratio, line[0])}


# The H-drive: converged on both axes, theta by name, a line per axis per task.
record = work.file("session.json")
p = session("--config", GANTRY, "--session-json", record)
rig.check(p.returncode == 0, "ffrig-session runs the gantry")
ratios = last_ratios(p.stdout)
rig.check(set(ratios) == {"x", "y"} and all(r <= 1.25 for r in ratios.values()),
          f"every axis's last rms(e) within 1.25 lambda: {ratios}")
rig.check("theta = [v[x,x] = 0, a[x,x] = 16, a[x,y] = 0, a[y,x] = 0, v[y,y] = 0, a[y,y] = 10]"
          in p.stdout, "theta is printed by name")
tasks = int(re.search(r"method prop, (\d+) tasks", p.stdout).group(1))
for axis in ("x", "y"):
    rig.check(len(re.findall(rf"^          {axis}: rms\(e\) = ", p.stdout, re.M)) == tasks,
              f"a line for axis {axis} in each of the {tasks} tasks")

# session.json: the schema, with the axes.
with open(os.path.join(rig.SOURCE, "schemas", "session.schema.json")) as f:
    schema = json.load(f)
with open(record) as f:
    report = json.load(f)
jsonschema.validate(report, schema)
rig.check([a["name"] for a in report["axes"]] == ["x", "y"], "session.json's axes: x, y")
x = report["axes"][0]
rig.check(x["theta_names"] == ["v[x,x]", "a[x,x]", "a[x,y]"] and len(x["final_theta"]) == 3 and
          len(x["rms_e"]) == tasks and x["lambda"] == 2.5e-8,
          f"axis x: its entries' theta, rms(e) per task, lambda ({x})")
rig.check(abs(x["final_theta"][1] - 22.0) < 1e-3 and x["rms_e"][-1] / x["lambda"] <= 1.25,
          "axis x's final a[x,x] is the stage's 22 kg and its last rms(e) is at lambda")
rig.check(report["final_theta"][:3] == x["final_theta"], "the axis's theta is the session's")

# The coupling entries off: the cross-talk each axis is left with.
p = session("--config", GANTRY, "--set", "tuning.coupling=false")
rig.check(p.returncode == 0 and "coupling = false" in p.stdout, "the same session, coupling off")
off = last_ratios(p.stdout)
rig.check(all(r > 100 for r in off.values()),
          f"without the coupling entries every axis stays far above lambda: {off}")
print(f"cross-talk: rms(e)/lambda with coupling entries {ratios}, without {off}")

# The three-axis gantry.
p = session("--config", GANTRY3)
rig.check(p.returncode == 0, "ffrig-session runs the three-axis gantry")
ratios3 = last_ratios(p.stdout)
rig.check(set(ratios3) == {"x", "y1", "y2"} and all(r <= 1.25 for r in ratios3.values()),
          f"every axis of x, y1, y2 within 1.25 lambda: {ratios3}")

# One axis of [[axes]] is its one-axis config, line for line (the header names the file).
a = session("--config", ONE_AXIS, "--tasks", "3")
b = session("--config", PAPER, "--tasks", "3")
rig.check(a.returncode == 0 and a.stdout.splitlines()[1:] == b.stdout.splitlines()[1:],
          "a one-axis [[axes]] file prints the paper's session")

# A refusal names file, line, table and key.
bad = work.config(open(GANTRY).read().replace('reference = "y"             # the y carriage',
                                              'reference = "z"             # the y carriage'),
                  "bad.toml")
p = session("--config", bad)
rig.check(p.returncode == 2 and re.search(r"bad\.toml:\d+:\d+: \[\[feedforward\]\] reference: "
                                          r"unknown axis 'z' \(the \[\[axes\]\]: x, y\)", p.stderr),
          "an unknown axis is refused at its line")
