"""Issue 29: a user's own stage with its own basis and a parameter at 0 in theta_init converges
with no [limits] section at all. examples/own_stage/stage.toml (5 kg with viscous friction, a
v/a/j basis, theta0 = [20, 5, 0]) with theta_init = [10, 3, 0] and its [limits] (min_step) left
out: before, theta_j could never leave 0 ("theta_j would move by 9.5e-08 from 0 (limit 0 ...)")
and no update was applied; now the floor of the update's own 95 % interval lets it move. Through
the rig in lockstep (the same theta sequence as the in-process engine, bit for bit) and through
ffrig-session."""
import json
import os
import re
import subprocess

import lab
import rig

STAGE = os.path.join(rig.SOURCE, "examples", "own_stage", "stage.toml")
THETA0 = [20.0, 5.0, 0.0]
tasks = 3
work = rig.Workdir("own-stage-zero")
with open(STAGE) as f:
    text = f.read()
rig.check("[limits]" in text and "theta_init = [15.0, 4.0, 0.0]" in text,
          "the example has the [limits] section and theta_init this test changes")
text = text[:text.index("[limits]")]  # the last section: no [limits] at all
text = text.replace("theta_init = [15.0, 4.0, 0.0]", "theta_init = [10.0, 3.0, 0.0]")
config = work.config(text, "zero.toml")

# The rig, lockstep.
session = work.file("session")
netns = lab.netns_name("zero")
env = lab.env()
p = lab.run_rig(env, "demo", "--no-build", "--config", config, "--tasks", tasks, "--netns", netns,
                "--session", session, timeout=180)
print(p.stdout + p.stderr)
last = p.stdout.strip().splitlines()[-1]
rig.check(p.returncode == 0 and last.startswith(f"rig: complete: {tasks} tasks, {tasks} updates "
                                                "applied"),
          f"every update applied, with no [limits] ({last!r})")
with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)
final, std = report["final_theta"], report["tasks"][-1]["update"]["std"]
far = [i for i in range(3) if abs(final[i] - THETA0[i]) > 6 * std[i]]
rig.check(not far and final[2] != 0.0,
          f"theta {final} is theta0 within 6 std {std} (off: {far}); theta_j left 0")
lab.check_clean(netns, session)
with open(os.path.join(session, "controller.json")) as f:
    got = json.load(f)
expected = json.loads(subprocess.run(
    [os.path.join(rig.TEST_BIN, "inprocess_thetas"), os.path.join(session, "rig.toml")],
    capture_output=True, text=True, check=True, timeout=120).stdout)
rig.check_thetas_equal(got, expected)

# ffrig-session, in-process: every update applied, theta at theta0.
s = subprocess.run([os.path.join(rig.BIN, "ffrig-session"), "--config", config, "--tasks",
                    str(tasks)], capture_output=True, text=True, timeout=120)
print(s.stdout + s.stderr)
updates = [line for line in s.stdout.splitlines() if "update: theta_next" in line]
rig.check(s.returncode == 0 and len(updates) == tasks
          and all(line.endswith("applied") for line in updates),
          f"ffrig-session applied all {tasks} updates ({len(updates)})")
m = re.search(r"^final theta = \[([^\]]*)\]", s.stdout, re.M)
session_final = [float(v) for v in m.group(1).split(",")] if m else []
rig.check(len(session_final) == 3 and
          all(abs(session_final[i] - THETA0[i]) <= 6 * std[i] for i in range(3)),
          f"ffrig-session's final theta {session_final} is theta0 within 6 std")
print("PASS")
