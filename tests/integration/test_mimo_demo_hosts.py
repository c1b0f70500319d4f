"""`scripts/rig demo` on the gantry (issue 26), on one host and with --hosts (each axis's
controller in a network namespace of its own, NAME-controller-x and -y): both end with a line
per axis, and both give the in-process multi-axis loop's theta sequence (mimo_inprocess_thetas)
bit for bit; every namespace is removed afterwards."""
import json
import os
import re
import subprocess
import time

import lab
import rig

tasks = 3
work = rig.Workdir("mimo-demo")
with open(os.path.join(rig.SOURCE, "examples", "gantry", "gantry.toml")) as f:
    text = f.read()
# Step floors that let a parameter leave its theta_init of 0 on the first update.
text = re.sub(r"^min_step\s*=\s*\[(.*?)\]",
              lambda m: "min_step = [" + ", ".join(["1000.0"] * len(m.group(1).split(","))) + "]",
              text, flags=re.M)
text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {tasks}", text, flags=re.M)
config = work.config(text, "gantry.toml")
expected = rig.run([os.path.join(rig.TEST_BIN, "mimo_inprocess_thetas"), config], timeout=120)
rig.check(expected.returncode == 0, f"in-process multi-axis loop ran ({expected.stderr.strip()})")
expected = json.loads(expected.stdout)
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
    finals[mode] = {}
    for a in "xy":
        with open(os.path.join(session, f"controller_{a}.json")) as f:
            finals[mode][a] = json.load(f)["final_theta_hex"].split()
    rig.check(not any(n.startswith(netns) for n in lab.namespaces()),
              f"{mode}: every namespace removed")
# theta = [v[x,x], a[x,x], a[x,y], a[y,x], v[y,y], a[y,y]]: x's row is the first three.
want = expected["final_theta_hex"].split()
for mode in finals:
    got = finals[mode]["x"] + finals[mode]["y"]
    rig.check(got == want, f"{mode}: final theta {' '.join(got)} == in-process {' '.join(want)}")
print("PASS")
