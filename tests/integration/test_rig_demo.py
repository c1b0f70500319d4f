"""`scripts/rig demo` end to end: a short session in its own namespace prints a line per task,
writes the session folder (config, task logs, index, session.json, plots), theta converges to
theta0, the last line is the report's outcome, and nothing is left running. The report comes
from the folder alone: ffrig-report makes the same session.json again, also in a copy of the
folder. Then `tune` re-tunes a logged task to the session's update and `compare` puts every
instrument side by side (saying that m2 has no pair here). A bad --set is refused by name before
anything starts, and a session in which the tuner refuses every task says so and exits 1."""
import json
import os
import shutil
import subprocess
import sys

import lab
import rig

sys.path.insert(0, os.path.join(rig.SOURCE, "scripts"))
from ffrig_rig import records  # noqa: E402

tasks = 4
netns = lab.netns_name("demo")
work = rig.Workdir("rig-demo")
session = work.file("session")
env = lab.env()
p = lab.run_rig(env, "demo", "--no-build", "--tasks", tasks, "--netns", netns, "--session",
                session, timeout=150)
print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig demo exited 0")
lines = [l for l in p.stdout.splitlines() if l.startswith("task ")]
rig.check(len(lines) == tasks, f"one line per task ({len(lines)})")
rig.check(all("rms(e)" in l and "max|e|" in l and ("±" in l or "kept theta" in l) for l in lines),
          "each line has theta, rms and max |e|, and the update's 95% interval or why not")
rig.check("applied" in lines[0], "the controller applied the update of task 0")
lab.check_clean(netns, session)
outcome = p.stdout.strip().splitlines()[-1]

files = set(os.listdir(session))
for name in ["rig.toml", "index.json", "session.json", "controller.json", "theta.png",
             "error.png", "error_rms.png", "plant.err", "controller.out", "logger.out",
             "tuner.out"] + [f"task_{j:04d}.lcmlog" for j in range(tasks)]:
    rig.check(name in files, f"the session folder has {name}")

# The session's three JSON files hold what their schemas say (schemas/*.schema.json), as the
# launcher reads them (scripts/ffrig_rig/records.py), and a file that does not is named by path.
for kind in records.KINDS:
    with open(os.path.join(session, f"{kind}.json")) as f:
        data = json.load(f)
    found = records.problems(kind, data)
    rig.check(found == [], f"{kind}.json validates against schemas/{kind}.schema.json {found[:3]}")
    data["tasks"][0]["status"] = "done"
    found = records.problems(kind, data)
    rig.check(len(found) > 0 and found[0].startswith("tasks/0/status: "),
              f"{kind}.json with a task status \"done\" does not ({found[:1]})")

with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)
rig.check(report["complete"] and len(report["tasks"]) == tasks, "session.json: complete, 4 tasks")
rig.check(outcome == "rig: " + report["outcome"] and report["outcome"].startswith("complete: 4 tasks"),
          f"the last line is the report's outcome ({outcome!r})")
rig.check(report["tuned"] and report["updates_applied"] == tasks, "every update applied: tuned")

# The report from the folder alone: again in place (the same bytes), and in a moved copy.
report_bin = os.path.join(lab.BUILD, "bin", "ffrig-report")
with open(os.path.join(session, "session.json"), "rb") as f:
    first = f.read()
with open(os.path.join(session, "servo.csv"), "rb") as f:
    first_csv = f.read()
os.remove(os.path.join(session, "session.json"))
os.remove(os.path.join(session, "servo.csv"))
r = subprocess.run([report_bin, session], capture_output=True, text=True)
rig.check(r.returncode == 0 and r.stdout.strip() == report["outcome"],
          f"ffrig-report re-made the report ({r.stdout.strip()} {r.stderr.strip()})")
with open(os.path.join(session, "session.json"), "rb") as f:
    rig.check(f.read() == first, "the re-made session.json is byte for byte the first")
with open(os.path.join(session, "servo.csv"), "rb") as f:
    rig.check(f.read() == first_csv, "the re-made servo.csv is byte for byte the first")
copy = work.file("copy")
shutil.copytree(session, copy, ignore=shutil.ignore_patterns("session.json", "servo.csv", "*.png",
                                                             "controller.json", "*.out", "*.err",
                                                             "index.json"))
r = subprocess.run([report_bin, copy], capture_output=True, text=True)
rig.check(r.returncode == 0, f"ffrig-report on a copy without the side files ({r.stderr.strip()})")
with open(os.path.join(copy, "session.json")) as f:
    again = json.load(f)
for key in ("session", "config"):
    again.pop(key), report.pop(key)
for t_again, t_first in zip(again["tasks"], report["tasks"]):
    rig.check(t_again.pop("log") == os.path.join(copy, os.path.basename(t_first.pop("log"))),
              f"task {t_first['task']}: the copy's task file")
rig.check(again == report, "the copy's report equals the session's (but for its paths)")
with open(os.path.join(session, "index.json")) as f:
    lossless = all(t["complete"] and t["missing"] == 0 for t in json.load(f)["tasks"])
if lossless:  # (the seed fixes the path; a task refused after UDP loss would change it)
    rig.check(report["theta0_in_last_ci95"] and report["converged"],
              "theta0 lies in the last update's 95% interval")
rig.check(all(e < 1e-3 for e in report["relative_error"]),
          f"final theta within 1e-3 of theta0 ({report['relative_error']})")
t = report["tasks"]
rig.check(t[0]["rms_e"] > 100 * t[-1]["rms_e"],
          f"rms(e) fell from {t[0]['rms_e']:.2e} to {t[-1]['rms_e']:.2e} m")
rig.check(all(r["max_abs_e"] >= r["rms_e"] > 0 for r in t), "max |e| >= rms(e) > 0 in every task")
for name, min_rows in [("theta.png", 100), ("error.png", 100), ("error_rms.png", 80)]:
    w, h, rows = lab.png_info(os.path.join(session, name))
    rig.check(w >= 400 and h >= 250 and rows >= min_rows,
              f"{name} is a real picture ({w}x{h}, {rows} distinct rows)")

# Feedback checks at start (the console and session.json) and loop.png; servo.csv's u, u_ff and
# u_fb (the controller computes u = u_ff + u_fb, so the sum is exact); the final theta exported.
fb = report["feedback"]
rig.check(fb["closed_loop_stable"] and fb["warnings"] == [] and 1.9 < fb["max_sensitivity"] < 2,
          f"session.json: the paper's loop is stable, max|S| {fb['max_sensitivity']:.3g} < 2")
rig.check(any(l.startswith("rig: feedback checks: gain margin") for l in p.stdout.splitlines()),
          "the margins are printed at start")
w, h, rows = lab.png_info(os.path.join(session, "loop.png"))
rig.check(w >= 400 and h >= 250 and rows >= 100, f"loop.png is a real picture ({w}x{h}, {rows} rows)")
with open(os.path.join(session, "servo.csv")) as f:
    header = f.readline().strip()
    sample = [f.readline().strip().split(",") for _ in range(251)][-1]  # task 0, k = 250: accelerating
rig.check(header == "task,k,t,r,y,e,u,u_ff,u_fb", f"servo.csv's columns ({header})")
u, u_ff, u_fb = (float(v) for v in sample[6:9])
rig.check(u == u_ff + u_fb and u_ff != 0 and u_fb != 0, f"u = u_ff + u_fb ({u}, {u_ff}, {u_fb})")
x = subprocess.run([os.path.join(lab.BUILD, "bin", "ffrig-export"), session], capture_output=True,
                   text=True)
with open(os.path.join(session, "theta.json")) as f:
    exported = json.load(f)
rig.check(x.returncode == 0 and exported["theta"] == report["final_theta"],
          f"ffrig-export: the final theta ({x.stdout.strip()} {x.stderr.strip()})")
os.remove(os.path.join(session, "theta.json"))

# Offline: the logged task 0 re-tuned with the session's method gives the session's update.
task0 = os.path.join(session, "task_0000.lcmlog")
p = lab.run_rig(env, "tune", task0, "--method", "prop", "--json")
rig.check(p.returncode == 0, f"scripts/rig tune exited 0 ({p.stderr.strip()})")
tuned = json.loads(p.stdout.strip().splitlines()[-1])
rig.check(tuned["theta_next"] == t[0]["update"]["theta_next"] == t[1]["theta"],
          "tune on task 0 == the update the session applied to task 1")
p = lab.run_rig(env, "compare", task0)
print(p.stdout + p.stderr)
rows = {l.split()[0]: l for l in p.stdout.splitlines()[2:] if l.strip()}
rig.check(p.returncode == 0 and set(rows) == {"ls", "m1", "m2", "prop", "opt"},
          "compare prints a row per instrument")
rig.check("same theta" in rows["m2"], "compare says m2 needs a second task with the same theta")
rig.check(all("±" in rows[m] for m in ["ls", "m1", "prop", "opt"]), "the others show an update")
# --set: a bad override is refused by name, before any process starts.
p = lab.run_rig(env, "demo", "--no-build", "--tasks", 2, "--netns", netns, "--session",
                work.file("bad-set"), "--set", 'rig.tasks="two"')
rig.check(p.returncode == 1 and '--set rig.tasks="two": [rig] tasks: expected an integer' in
          p.stdout + p.stderr, f"a bad --set is named ({(p.stdout + p.stderr).strip()[-300:]})")
rig.check(not os.path.exists(os.path.join(work.file("bad-set"), "session.lcmlog")),
          "nothing ran")

# A session that tuned nothing says so: the tuner refuses every task (no update is well enough
# conditioned), the controller keeps theta, the outcome says 0 applied and the exit is 1.
refused = work.file("refused")
p = lab.run_rig(env, "demo", "--no-build", "--tasks", 2, "--netns", netns, "--session", refused,
                "--set", "tuning.max_condition_number=1.0", "--set", "controller.theta_timeout=2.0",
                timeout=150)
print(p.stdout + p.stderr)
with open(os.path.join(refused, "session.json")) as f:
    bad = json.load(f)
last = p.stdout.strip().splitlines()[-1]
rig.check(p.returncode == 1 and not bad["tuned"] and bad["updates_applied"] == 0,
          f"nothing tuned: exit 1, tuned false ({p.returncode}, {bad['outcome']})")
rig.check(last == "rig: " + bad["outcome"] and last.startswith("rig: 0 of "),
          f"the last line says no update was applied ({last!r})")
rig.check(all(t.get("refusal") for t in bad["tasks"]), "each task's refusal is in the report")
lab.check_clean(netns, refused)
print("PASS")
