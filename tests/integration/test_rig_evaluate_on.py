"""`scripts/rig demo --tasks 2 --evaluate-on B.toml`: after tuning, a frozen session (its own
subfolder) runs one task on reference B with the session's final theta bit for bit, tunes
nothing, and its report says it was an evaluation with rms and max |e|. Its error agrees with the
in-process engine exactly (ffrig-session on the frozen session's config: the same task, noise and
theta), and with `ffrig-session --evaluate-on B.toml` within the sampling error of the noise (that
frozen task has noise of its own; see the bound below)."""
import json
import math
import os
import re
import tomllib

import lab
import rig

tasks = 2
reference_file = os.path.join(lab.SOURCE, "study", "references", "B_short_slow.toml")
netns = f"frz-eval-{os.getpid()}"
work = rig.Workdir("rig-evaluate-on")
session = work.file("session")
env = lab.env()
p = lab.run_rig(env, "demo", "--no-build", "--tasks", tasks, "--netns", netns, "--session",
                session, "--evaluate-on", reference_file, timeout=200)
print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig demo --evaluate-on exited 0")
lab.check_clean(netns, session)

with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)
rig.check(report["tuned"] and report["updates_applied"] == tasks, "the tuning session tuned")
rig.check(p.stdout.strip().splitlines()[-1] == "rig: " + report["outcome"],
          "the last line is still the tuning session's outcome")
rig.check(len(report.get("evaluations", [])) == 1, "session.json lists one evaluation")
row = report["evaluations"][0]
folder = row["session"]
rig.check(row["evaluated"] and os.path.dirname(folder) == session,
          f"the evaluation ran complete, in a subfolder of the session ({folder})")
rig.check(f"rig: frozen on B_short_slow.toml: rms(e) = {row['rms_e']:.3e} m  max|e| = "
          f"{row['max_abs_e']:.3e} m" in p.stdout, "the launcher printed its rms and max |e|")

with open(os.path.join(folder, "session.json")) as f:
    frozen = json.load(f)
rig.check(frozen["frozen"] and frozen["evaluated"] and not frozen["tuned"],
          "the frozen session's report: an evaluation, not a tuning")
rig.check(frozen["outcome"].startswith("frozen evaluation, nothing tuned: 1 tasks"),
          f"its outcome says so ({frozen['outcome']})")
rig.check(len(frozen["tasks"]) == 1
          and frozen["tasks"][0]["theta_hex"] == report["final_theta_hex"],
          "the frozen task ran with the session's final theta, bit for bit")
rig.check(frozen["updates_applied"] == 0 and frozen["updates_refused"] == 0,
          "no theta was applied or even offered (no tuner ran)")
rig.check(frozen["tasks"][0]["loop_allocations"] == 0, "no allocation in the frozen task's loop")
rig.check(row["rms_e"] == frozen["evaluation_rms_e"] == frozen["tasks"][0]["rms_e"],
          "session.json's row is the frozen report's rms")
with open(os.path.join(folder, "controller.json")) as f:
    summary = json.load(f)
rig.check(summary["frozen"] and summary["complete"] and summary["updates_applied"] == 0,
          "controller.json: frozen, complete, nothing applied")
rig.check(not any(n.startswith("tuner") for n in os.listdir(folder)), "no tuner ran in it")

config_bin = os.path.join(lab.BUILD, "bin", "ffrig-config")


def effective(path):
    return json.loads(rig.run([config_bin, "--config", path, "--json"]).stdout)


rig.check(effective(os.path.join(folder, "rig.toml"))["reference"] ==
          effective(reference_file)["reference"],
          "the frozen session's [reference] is B's, every key (as ffrig-session reads B)")

# Exact: the in-process engine's task 0 on the frozen session's config is the same task (theta,
# reference, noise of (seed, realization 0, task 0)); ffrig-session prints rms to 4 digits.
session_bin = os.path.join(lab.BUILD, "bin", "ffrig-session")
q = rig.run([session_bin, "--config", os.path.join(folder, "rig.toml"), "--tasks", "1"], 120)
rig.check(q.returncode == 0, f"ffrig-session on the frozen config ran ({q.stderr.strip()})")
m = re.search(r"^task +0 .*rms\(e\) = (\S+) m  max\|e\| = (\S+) m", q.stdout, re.M)
rig.check(m is not None, "ffrig-session printed task 0")
rms_rig, max_rig = frozen["tasks"][0]["rms_e"], frozen["tasks"][0]["max_abs_e"]
rig.check(m.group(1) == f"{rms_rig:.3e}" and m.group(2) == f"{max_rig:.3e}",
          f"in-process rms {m.group(1)}, max {m.group(2)} = the rig's {rms_rig:.3e}, {max_rig:.3e}")

# Within a bound: ffrig-session --evaluate-on tunes the same session in-process (the same final
# theta) and runs B with noise of a task id of its own. With [noise] model "inverse_sensitivity"
# (S H = 1) the noise part of e is -eps, white with std lambda, so over N samples
#   rms^2 = R^2 - (2/N) sum e_r eps + (1/N) sum eps^2,  var(rms^2) = (4 R^2 lambda^2 + 2 lambda^4)/N
# (R: the reference-induced rms, printed beside it). Two independent realizations differ by at
# most 5 standard deviations of their difference (sqrt 2 of one), plus the printed 4 digits.
with open(os.path.join(session, "rig.toml"), "rb") as f:
    noise = tomllib.load(f)["noise"]
rig.check(noise["model"] == "inverse_sensitivity", "the bound below is for S H = 1")
lam = noise["lambda"]
q = rig.run([session_bin, "--config", os.path.join(session, "rig.toml"), "--tasks", str(tasks),
             "--evaluate-on", reference_file], 180)
rig.check(q.returncode == 0, f"ffrig-session --evaluate-on ran ({q.stderr.strip()})")
theta = re.search(r"^final theta = \[([^\]]*)\]", q.stdout, re.M)
rig.check(theta is not None and
          all(abs(float(v) - t) <= 1e-8 * abs(t)
              for v, t in zip(theta.group(1).split(","), report["final_theta"])),
          f"ffrig-session ends with the rig's final theta ({theta and theta.group(1)}; printed "
          "to 9 digits)")
m = re.search(r"B_short_slow\.toml \(theta frozen\): rms\(e\) = (\S+) m  max\|e\| = \S+ m  "
              r"reference-induced: rms (\S+) m", q.stdout)
rig.check(m is not None, "ffrig-session printed B's frozen error")
rms_study, R = float(m.group(1)), float(m.group(2))
N = frozen["tasks"][0]["samples"]
bound = 5 * math.sqrt(2) * math.sqrt((4 * R * R * lam * lam + 2 * lam ** 4) / N) \
    + 2 * 5e-4 * rms_study ** 2
rig.check(abs(rms_rig ** 2 - rms_study ** 2) <= bound,
          f"rig rms {rms_rig:.4e} and ffrig-session's {rms_study:.4e} on B agree: |difference of "
          f"squares| {abs(rms_rig ** 2 - rms_study ** 2):.3e} <= {bound:.3e} (R = {R:.3e}, "
          f"lambda = {lam:g}, N = {N})")
print("OK")
