"""A session with every process on its own host (network namespaces on a bridge, ttl=1) gives
bit for bit the theta sequence of the same session on one host; the hosts are really apart (one
rig process per namespace) and every namespace is removed afterwards."""
import json
import os
import subprocess
import time

import lab
import rig

tasks = 3
work = rig.Workdir("rig-multihost")
env = lab.env()
runs = {}


def all_tasks_logged(session):
    with open(os.path.join(session, "index.json")) as f:
        return all(t["complete"] and t["missing"] == 0 for t in json.load(f)["tasks"])


attempts = [("single", 1), ("hosts", 1)]
while attempts:
    mode, attempt = attempts.pop(0)
    netns = lab.netns_name(f"mh-{mode}-{attempt}")
    session = work.file(f"{mode}-{attempt}")
    args = ["demo", "--no-build", "--tasks", tasks, "--netns", netns, "--session", session]
    if mode == "hosts":
        args.append("--hosts")
    p = subprocess.Popen(lab.rig_cmd(*args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, env=env)
    seen = {}
    while p.poll() is None and mode == "hosts":
        for h in ["plant", "controller", "logger", "tuner"]:
            r = subprocess.run(["ip", "netns", "pids", f"{netns}-{h}"], capture_output=True,
                               text=True)
            if r.returncode == 0 and r.stdout.split():
                seen[h] = max(seen.get(h, 0), len(r.stdout.split()))
        time.sleep(0.2)
    out = p.communicate(timeout=150)[0]
    print(out)
    rig.check(p.returncode == 0, f"{mode}: the demo exited 0")
    lab.check_clean(netns, session)
    if mode == "hosts":
        rig.check(set(seen) == {"plant", "controller", "logger", "tuner"} and
                  all(n == 1 for n in seen.values()),
                  f"each process ran alone in its own host namespace ({seen})")
        with open(os.path.join(session, "rig.toml")) as f:
            rig.check("ttl=1" in f.read(), "the multi-host bus has ttl=1")
    if not all_tasks_logged(session) and attempt == 1:
        # UDP: on a loaded 2-core machine the logger can lose samples; the rig then refuses the
        # task (by design) and theta takes another path. Not what this test is about: once more.
        print(f"note: {mode}: the bus lost samples of a task (see index.json); running it again")
        attempts.insert(0, (mode, 2))
        continue
    with open(os.path.join(session, "session.json")) as f:
        runs[mode] = json.load(f)

single, hosts = runs["single"], runs["hosts"]
rig.check(len(hosts["tasks"]) == tasks and hosts["complete"], "multi-host: 3 complete tasks")
for a, b in zip(single["tasks"], hosts["tasks"]):
    rig.check(a["theta_hex"] == b["theta_hex"],
              f"task {a['task']}: theta {b['theta_hex']} == single host")
rig.check(single["final_theta_hex"] == hosts["final_theta_hex"], "final theta bit for bit equal")
print("PASS")
