"""Issue 17: the 3-parameter mass stage of examples/own_stage/stage.toml (5 kg with viscous
friction at Ts = 0.25 ms, its own PID + lead, a v/a/j basis, white noise, its own move, theta0 =
[20, 5, 0]) runs through `scripts/rig demo` and `ffrig-study` to complete reports and figures;
and a study or a session whose updates fail says so in its last line and exit code. Bounded: 3
tasks on the rig, 4 realizations of 2 updates in the study (about 25 s)."""
import json
import os
import subprocess

import lab
import rig

STAGE = os.path.join(rig.SOURCE, "examples", "own_stage", "stage.toml")
THETA0 = [20.0, 5.0, 0.0]
work = rig.Workdir("own-stage")
env = lab.env()
netns = f"ffr17c-own-{os.getpid()}"

# The rig: three tasks, every update applied, theta at theta0 within the last update's std.
session = work.file("session")
p = lab.run_rig(env, "demo", "--no-build", "--config", STAGE, "--tasks", 3, "--netns", netns,
                "--session", session, timeout=150)
print(p.stdout + p.stderr)
last = p.stdout.strip().splitlines()[-1]
with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)
rig.check(p.returncode == 0 and report["ok"], f"scripts/rig demo exited 0 ({p.returncode})")
rig.check(last == "rig: " + report["outcome"] and last.startswith("rig: complete: 3 tasks, 3 "
                                                                  "updates applied"),
          f"the last line is the complete report's outcome ({last!r})")
rig.check(report["theta_names"] == ["v", "a", "j"] and report["theta0"] == THETA0,
          f"session.json has the stage's basis and theta0 ({report['theta_names']})")
update = report["tasks"][-1]["update"]
final = report["final_theta"]
# 6 std: a false failure has probability ~2e-9 per parameter under a Gaussian update.
far = [i for i in range(3) if abs(final[i] - THETA0[i]) > 6 * update["std"][i]]
rig.check(len(final) == 3 and not far, f"final theta {final} is theta0 within 6 std "
          f"{update['std']} of the last update (off: {far})")
rig.check(report["warnings_count"] == len(report["warnings"]) and report["updates_failed"] == 0,
          f"session.json counts the updates' warnings ({report['warnings_count']}) and no "
          "failure")
for w in report["warnings"]:  # each warning is on the console too
    rig.check(w["warning"] in p.stdout, f"warning of task {w['task']} on the console")
for name in ["theta.png", "error.png", "error_rms.png"]:
    path = os.path.join(session, name)
    rig.check(os.path.exists(path) and lab.png_info(path)[2] > 10, f"the session drew {name}")
lab.check_clean(netns, session)

# The study: complete, exit 0, its last line says so; figures written.
study = rig.Workdir("own-study")
cmd = [os.path.join(rig.BIN, "ffrig-study"), "--config", STAGE, "--methods", "prop,m1",
       "--realizations", "4", "--tasks", "2", "--threads", "2", "--out", study.path]
s = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
print(s.stdout + s.stderr)
with open(os.path.join(study.path, "summary.json")) as f:
    summary = json.load(f)
rig.check(s.returncode == 0, f"ffrig-study exited 0 ({s.returncode})")
rig.check(s.stdout.strip().splitlines()[-1] == "ffrig-study: complete: every update applied",
          "its last line says every update applied")
for name in ["fig4_theta.png", "fig5_worst_case_error.png", "fig6_cumulative_spectrum.png",
             "report.md"]:
    rig.check(os.path.exists(os.path.join(study.path, name)), f"the study wrote {name}")
rig.check("theta_j" in s.stdout and "theta_v" in s.stdout, "the table has every parameter")

# A basis function that excites nothing (psi_w = 0): every update fails. The study says so in
# its last line and exits 4; the session says so and exits 1.
dead_basis = ('basis.functions=[{name="v", difference=1}, {name="a", difference=2}, '
              '{name="w", coefficients=[0.0]}]')
bad = rig.Workdir("own-study-bad")
s = subprocess.run(cmd[:-1] + [bad.path, "--no-plots", "--set", dead_basis],
                   capture_output=True, text=True, timeout=120)
print(s.stdout + s.stderr)
last = s.stdout.strip().splitlines()[-1]
rig.check(s.returncode == 4, f"a study whose updates all failed exits 4 ({s.returncode})")
rig.check(last.startswith("ffrig-study: updates failed: prop 8 failed (every one: nothing "
                          "tuned), m1 8 failed (every one: nothing tuned)"),
          f"its last line names the failures per method ({last!r})")

refused = work.file("refused")
p = lab.run_rig(env, "demo", "--no-build", "--config", STAGE, "--tasks", 2, "--netns", netns,
                "--session", refused, "--set", dead_basis, "--set",
                "controller.theta_timeout=2.0", timeout=150)
print(p.stdout + p.stderr)
with open(os.path.join(refused, "session.json")) as f:
    bad_report = json.load(f)
last = p.stdout.strip().splitlines()[-1]
rig.check(p.returncode == 1 and not bad_report["ok"] and bad_report["updates_failed"] == 2,
          f"a session whose updates all failed exits 1, 2 failures in session.json "
          f"({p.returncode}, {bad_report['updates_failed']})")
rig.check(last == "rig: " + bad_report["outcome"] and
          last.startswith("rig: 0 of 2 updates applied: every task refused (the tuner refused "
                          "task 0"),
          f"its last line says every update failed, and why ({last!r})")
rig.check("rig: 2 updates failed:" in p.stdout and "does not excite basis function 'w'" in
          p.stdout, "the failures are listed on the console, with the tuner's reason")
rig.check("session complete" not in p.stdout, "nothing on the console calls it complete")
lab.check_clean(netns, refused)
print("PASS")
