"""`scripts/rig demo` on the gantry (issue 26), on one host and with --hosts (each axis's
controller in a network namespace of its own, NAME-controller-x and -y): both end with a line
per axis, and both give the theta sequence of the real `ffrig-session` on the same config (its
--session-json) bit for bit, the example's own limits; session.json has "axes" (ffrig-report from
each axis's folder) in the schema, their final theta ffrig-session's; every namespace is removed
afterwards."""
import json
import os
import re
import subprocess
import time

import jsonschema

import lab
import mimo_session
import rig

tasks = 3
work = rig.Workdir("mimo-demo")
with open(os.path.join(rig.SOURCE, "examples", "gantry", "gantry.toml")) as f:
    text = f.read()
text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {tasks}", text, flags=re.M)
config = work.config(text, "gantry.toml")
expected = mimo_session.session_record(work, config)
with open(os.path.join(rig.SOURCE, "schemas", "session.schema.json")) as f:
    schema = json.load(f)
env = lab.env()
finals = {}
for mode in ["single", "hosts"]:
    netns = lab.netns_name(f"mimo-{mode}")
    session = work.file(mode)
    args = ["demo", "--no-build", "--config", config, "--netns", netns, "--session", session]
    if mode == "hosts":
        args.append("--hosts")
    p = subprocess.Popen(lab.rig_cmd(*args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, env=env)
    seen = set()
    while p.poll() is None:
        if mode == "hosts":
            for a in "xy":
                r = subprocess.run(["ip", "netns", "pids", f"{netns}-controller-{a}"],
                                   capture_output=True, text=True)
                if r.returncode == 0 and len(r.stdout.split()) == 1:
                    seen.add(a)
        time.sleep(0.2)
    out = p.stdout.read()
    print(out)
    rig.check(p.returncode == 0, f"{mode}: scripts/rig demo exited 0")
    lines = [line for line in out.splitlines() if line.startswith("axis ")]
    rig.check([line.split(":")[0] for line in lines[-2:]] == ["axis x", "axis y"],
              f"{mode}: it ends with a line per axis")
    if mode == "hosts":
        rig.check(seen == {"x", "y"}, "each axis's controller ran alone in its own namespace")
    # session.json (ffrig-report on the session folder): the schema, with "axes" filled from
    # each axis's folder: the final theta of ffrig-session's axes, rms(e) of every task.
    with open(os.path.join(session, "session.json")) as f:
        report = json.load(f)
    jsonschema.validate(report, schema)
    rig.check(report["final_theta_hex"] == expected["final_theta_hex"],
              f"{mode}: session.json's final theta == ffrig-session's")
    for got, want in zip(report.get("axes", []), expected["axes"]):
        rig.check(got["name"] == want["name"] and got["theta_names"] == want["theta_names"] and
                  [x.hex() for x in got["final_theta"]] == [x.hex() for x in want["final_theta"]]
                  and got["lambda"] == want["lambda"] and len(got["rms_e"]) == tasks,
                  f"{mode}: session.json's axis {got['name']}: {got} (ffrig-session: {want})")
        rig.check(all(abs(g - w) <= 1e-12 * w for g, w in zip(got["rms_e"], want["rms_e"])),
                  f"{mode}: axis {got['name']}'s rms(e) per task {got['rms_e']} == "
                  f"ffrig-session's {want['rms_e']}")
    rig.check(len(report.get("axes", [])) == 2, f"{mode}: session.json has both axes")
    figures = ["theta.png", "error.png", "error_rms.png", "x/loop.png", "y/loop.png"]
    rig.check(all(lab.png_info(os.path.join(session, f))[0] > 300 for f in figures),
              f"{mode}: the demo drew {', '.join(figures)}")
    finals[mode] = {}
    for a in "xy":
        with open(os.path.join(session, f"controller_{a}.json")) as f:
            finals[mode][a] = json.load(f)
    rig.check(not any(n.startswith(netns) for n in lab.namespaces()),
              f"{mode}: every namespace removed")
for mode, summaries in finals.items():
    for j, e in enumerate(expected["tasks"]):
        got = mimo_session.stack(expected, {a: s["tasks"][j]["theta_hex"].split()
                                            for a, s in summaries.items()})
        rig.check(got == e["theta_hex"], f"{mode}: task {j}'s theta {got} == ffrig-session's")
    got = mimo_session.stack(expected,
                             {a: s["final_theta_hex"].split() for a, s in summaries.items()})
    want = expected["final_theta_hex"]
    rig.check(got == want, f"{mode}: final theta {got} == ffrig-session's {want}")
print("PASS")
