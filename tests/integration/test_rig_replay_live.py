"""`scripts/rig replay` of a logged task into a live tuner (`scripts/rig up --tuner live`)
reproduces the offline `scripts/rig tune` update exactly; `status` sees the processes that are
up with their heartbeats; `down` removes everything."""
import json
import os
import time

import lab
import rig

netns = lab.netns_name("replay")
work = rig.Workdir("rig-replay")
env = lab.env()
logged = work.file("logged")
p = lab.run_rig(env, "demo", "--no-build", "--tasks", 1, "--netns", netns, "--session", logged)
rig.check(p.returncode == 0, f"a one-task session ran ({p.stdout[-300:]} {p.stderr})")
task = os.path.join(logged, "task_0000.lcmlog")
p = lab.run_rig(env, "tune", task, "--method", "m1", "--json")
rig.check(p.returncode == 0, "offline m1 update of the logged task")
offline = json.loads(p.stdout.strip().splitlines()[-1])

live = work.file("live")
p = lab.run_rig(env, "up", "--no-build", "--without", "controller", "--without", "plant",
                "--tuner", "live", "--method", "m1", "--netns", netns, "--session", live)
print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig up: logger and a live m1 tuner")
try:
    p = lab.run_rig(env, "status", "--netns", netns, "--json")
    print(p.stdout + p.stderr)
    bus = json.loads(p.stdout.strip().splitlines()[-1])
    rig.check({"logger", "tuner"} <= set(bus["processes"]),
              "status hears the logger's and the tuner's heartbeats")
    rig.check(bus["processes"]["tuner"]["beats"] >= 2, "several tuner heartbeats in the window")
    rig.check(p.returncode == 1, "status exits 1: plant and controller are not up")
    p = lab.run_rig(env, "status", "--netns", netns)
    rig.check("no heartbeat" in p.stdout and "logger" in p.stdout, "status as a table")

    p = lab.run_rig(env, "replay", task, "--speed", 4, "--netns", netns)
    rig.check(p.returncode == 0, f"replayed the task ({p.stderr.strip()})")
    deadline = time.monotonic() + 15
    updates = []
    while not updates and time.monotonic() < deadline:
        try:  # the tuner's --json-out (the launcher gives it tuner.jsonl): one update a line
            with open(os.path.join(live, "tuner.jsonl")) as f:
                updates = [json.loads(line) for line in f if line.endswith("\n")]
        except FileNotFoundError:
            pass
        time.sleep(0.1)
    rig.check(len(updates) == 1, "the live tuner computed one update from the replay")
    for key in ["theta_prev", "theta_next", "delta", "std", "ci95", "cond", "samples"]:
        rig.check(updates[0][key] == offline[key], f"live {key} == offline {key}")
finally:
    p = lab.run_rig(env, "down", "--netns", netns)
    print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig down exited 0")
lab.check_clean(netns, live)
rig.check(not os.listdir(env["FFRIG_STATE_DIR"]), "no rig state is left")
print("PASS")
