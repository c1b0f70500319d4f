"""Issue 25 in the realtime clock and on several hosts: a third two-mass stage
(tests/two_mass/rig_stage_paper_loop.toml: 14 kg motor, 8 kg load, 70 Hz anti-resonance, the
paper's loop) tuned with the rational basis B/A through `scripts/rig demo --realtime` (argument
"realtime") or `scripts/rig demo --hosts` (argument "hosts": every process in its own network
namespace, ttl=1) converges: rms(e) of the last task within 1.25 lambda, every parameter of the
final theta within its 95 % interval of theta0, and the rig's theta sequence is the in-process
engine's (ffrig-session's) on the session's own rig.toml, bit for bit. The realtime clock waits
for a late tick and only counts it, so the sequence does not depend on the machine's load."""
import json
import os
import sys

import lab
import rig

MODE = sys.argv[1]
STAGE = os.path.join(rig.SOURCE, "tests", "two_mass", "rig_stage_paper_loop.toml")
LAMBDA = 2.5e-8  # config/paper.toml's [noise] lambda, which the stage keeps
TASKS = 4
work = rig.Workdir(f"two-mass-rational-{MODE}")
env = lab.env()


def all_tasks_logged(session):
    with open(os.path.join(session, "index.json")) as f:
        return all(t["complete"] and t["missing"] == 0 for t in json.load(f)["tasks"])


for attempt in (1, 2):
    netns = lab.netns_name(f"ratclk-{MODE}-{attempt}")
    session = work.file(f"session-{attempt}")
    p = lab.run_rig(env, "demo", "--no-build", "--config", STAGE, "--tasks", TASKS, f"--{MODE}",
                    "--netns", netns, "--session", session, timeout=240)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, f"scripts/rig demo --{MODE} exited 0 ({p.returncode})")
    lab.check_clean(netns, session)
    if all_tasks_logged(session) or attempt == 2:
        break
    # UDP: on a loaded 2-core machine the logger can lose samples; the rig then refuses the task
    # (by design) and theta takes another path. Not what this test is about: once more.
    print(f"note: {MODE}: the bus lost samples of a task (see index.json); running it again")

with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)
with open(os.path.join(session, "rig.toml")) as f:
    rig_toml = f.read()
if MODE == "realtime":
    rig.check(report["clock"] == "realtime", f"the session ran in the realtime clock "
                                             f"({report['clock']})")
else:
    rig.check("ttl=1" in rig_toml, "the multi-host bus has ttl=1")
rig.check(report["ok"] and report["complete"] and len(report["tasks"]) == TASKS,
          f"session.json: ok, complete, {TASKS} tasks")
rig.check(report["theta_names"] == ["a", "j", "s", "d1", "d2"],
          f"session.json names the numerator, then the denominator ({report['theta_names']})")
rig.check_converged_to_theta0(report, LAMBDA)
rig.check_session_equals_inprocess(session, TASKS)
print("PASS")
