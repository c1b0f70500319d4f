"""examples/stage_bridge run as its documented command runs it (examples/stage_bridge/run.sh):
the lab's own bridge in ffrig-plant's place, the logger and tuner of `scripts/rig up`, the
controller in the foreground. It tunes: the session completes with every update applied, theta
ends at the stand-in stage's theta0 (within 6 std of the last update), the last task's rms(e) is
close to the noise's lambda, and the theta sequence is the in-process engine's bit for bit (the
stand-in is the config's own true system and noise). Nothing of the rig is left."""
import json
import os
import subprocess

import lab
import rig

TASKS = 4
THETA0 = [22.0, 3e-5]   # config/paper.toml [plant] theta0
LAMBDA = 2.5e-8         # [noise] lambda [m]
RUN = os.path.join(rig.SOURCE, "examples", "stage_bridge", "run.sh")
work = rig.Workdir("stage-bridge")
env = lab.env()
netns = lab.netns_name("bridge")
session = work.file("session")
p = subprocess.run([RUN, "--no-build", "--netns", netns, "--session", session, "--tasks",
                    str(TASKS)], capture_output=True, text=True, timeout=150, env=env)
print(p.stdout + p.stderr)
last = p.stdout.strip().splitlines()[-1] if p.stdout.strip() else ""
rig.check(p.returncode == 0, f"run.sh exited 0 ({p.returncode})")
rig.check(last.startswith(f"stage-bridge example: complete: {TASKS} tasks, {TASKS} updates "
                          "applied, 0 refused"), f"its last line sums the session up ({last!r})")
rig.check("stage-bridge: answering FFRIG_PLANT_U" in p.stdout, "the bridge said where it answers")

with open(os.path.join(session, "controller.json")) as f:
    s = json.load(f)
rig.check(s["complete"] and s["updates_applied"] == TASKS and s["updates_refused"] == 0,
          f"the summary: complete, {s['updates_applied']} applied, {s['updates_refused']} refused")
with open(os.path.join(session, "tuner.jsonl")) as f:
    updates = [json.loads(line) for line in f if line.strip()]
rig.check(len(updates) == TASKS, f"the tuner sent {TASKS} updates ({len(updates)})")
final, std = s["final_theta"], updates[-1]["std"]
far = [i for i in range(2) if abs(final[i] - THETA0[i]) > 6 * std[i]]
rig.check(not far, f"final theta {final} is theta0 {THETA0} within 6 std {std} (off: {far})")
rms = s["tasks"][-1]["error_rms"]
rig.check(0.8 * LAMBDA < rms < 1.5 * LAMBDA,
          f"the last task's rms(e) {rms:.3e} m is close to lambda {LAMBDA:.1e} m")

# The bridge's stand-in is ffrig-plant's emulator: the in-process engine's thetas, bit for bit.
expected = rig.inprocess_thetas(os.path.join(session, "rig.toml"))
for e, g in zip(expected["tasks"], s["tasks"]):
    rig.check(g["theta_hex"] == e["theta_hex"],
              f"task {e['task']}: theta {g['theta_hex']} == in-process {e['theta_hex']}")
rig.check(s["final_theta_hex"] == expected["final_theta_hex"], "the final theta, bit for bit")
lab.check_clean(netns, session)
print("PASS")
