"""The single-axis rig's tools on a multi-axis rig (issue 26), the gantry of two axes through
the real launcher and executables in network namespaces of their own:
- `scripts/rig status` on the rig that is up: a line per axis (its bus at port + 4 a, its
  controller finished with its summary's numbers, its logger, the late ticks, theta of its row
  by name: the controller's final theta) plus the plant's and the tuner's, heard on both buses;
  --json with "axes";
- `scripts/rig report`: theta.png, error.png, error_rms.png and each axis's loop.png, the
  figures' own data read back: a panel per axis, a panel per entry of Cff (axes + coupling
  entries), each line the session's numbers;
- `scripts/rig view` on the folder: a page per axis, each data endpoint (state.json) the axis's
  tasks: its row of theta per task, its rms(e), its row of theta0;
- `scripts/rig replay` of the folder into a rig of loggers and a tuner --watch: the tuner
  computes the session's theta sequence bit for bit from the replayed buses, the loggers
  re-record every sample; what cannot be replayed (one axis's task file, a task one axis lacks)
  is refused by name and plays nothing."""
import json
import os
import re
import shutil
import subprocess
import sys
import time
import urllib.request

import lab
import rig

env = lab.env()
os.environ["FFRIG_BUILD_DIR"] = env["FFRIG_BUILD_DIR"]  # the launcher's package reads it
sys.path.insert(0, os.path.join(rig.SOURCE, "scripts"))
from ffrig_rig import mimo_figures  # noqa: E402 - after the path to scripts/ and the build

tasks = 3
axes = ["x", "y"]
work = rig.Workdir("mimo-tools")
with open(os.path.join(rig.SOURCE, "examples", "gantry", "gantry.toml")) as f:
    text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {tasks}", f.read(), flags=re.M)
config = work.config(text, "gantry.toml")
netns = lab.netns_name("mimo-tools")
session = work.file("session")


def read_json(path):
    with open(path) as f:
        return json.load(f)


def tuner_thetas(folder):
    """theta_next per task as the tuner printed it (17 digits: every bit), in hex."""
    try:
        with open(os.path.join(folder, "tuner.out")) as f:
            rows = [json.loads(line) for line in f if line.startswith("{")]
    except FileNotFoundError:
        return []
    return [(r["task"], [v.hex() for v in r["theta_next"]]) for r in rows]


# 1. The rig up, its session run to the end; status a line per axis.
p = lab.run_rig(env, "up", "--no-build", "--config", config, "--netns", netns, "--session",
                session)
print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig up started the multi-axis rig")
try:
    summaries = {}
    deadline = time.monotonic() + 200
    while len(summaries) < len(axes) and time.monotonic() < deadline:
        for a in axes:
            try:
                s = read_json(os.path.join(session, f"controller_{a}.json"))
                if s.get("finished"):
                    summaries[a] = s
            except (OSError, ValueError):
                pass
        time.sleep(0.2)
    rig.check(len(summaries) == len(axes), "every axis's controller finished its session")
    state = read_json(os.path.join(env["FFRIG_STATE_DIR"], f"{netns}.json"))
    p = lab.run_rig(env, "status", "--netns", netns, "--wait", 1.2)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, "status exits 0: every process beats or finished")
    lines = p.stdout.splitlines()
    for name in ["plant", "tuner"]:
        line = next((x for x in lines if x.startswith(name + ":")), "")
        rig.check(f"pid {state['pids'][name]}" in line and "heard on 2/2 axes' buses" in line,
                  f"a line of the {name}, heard on both axes' buses: {line}")
    for i, a in enumerate(axes):
        got = [x for x in lines if x.startswith(f"axis {a}:")]
        rig.check(len(got) == 1, f"one line of axis {a}")
        rig.check(f":{7667 + 4 * i}?" in got[0], f"axis {a}'s line names its bus (port + 4 a)")
        rig.check(f"controller finished: complete, {tasks} tasks run, "
                  f"{summaries[a]['updates_applied']} updates applied" in got[0],
                  f"axis {a}: its controller finished, its summary's numbers")
    p = lab.run_rig(env, "status", "--netns", netns, "--wait", 1.2, "--json")
    rig.check(p.returncode == 0, "status --json exits 0")
    bus = json.loads(p.stdout)
    rig.check([r["name"] for r in bus["axes"]] == axes, "--json: \"axes\", in order")
    for name in ["plant", "tuner"]:
        rig.check(bus[name]["heard_on"] == axes and all(
            b["pid"] == state["pids"][name] for b in bus[name]["heartbeats"].values()),
            f"--json: the {name}'s heartbeat on every axis's bus, its pid")
    status_axes = {r["name"]: r for r in bus["axes"]}
finally:
    p = lab.run_rig(env, "down", "--netns", netns)
    print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig down exited 0")

# 2. The report and its figures; the session's numbers for status to match.
p = lab.run_rig(env, "report", session)
print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig report: the session tuned")
report = read_json(os.path.join(session, "session.json"))
by_axis = {a["name"]: a for a in report["axes"]}
for a in axes:
    r, s = status_axes[a], summaries[a]
    rig.check(r["theta_names"] == by_axis[a]["theta_names"],
              f"status names axis {a}'s row as session.json does: {r['theta_names']}")
    rig.check([v.hex() for v in r["theta"]] == [v.hex() for v in by_axis[a]["final_theta"]],
              f"status: axis {a}'s theta {r['theta']} == session.json's final theta")
    rig.check(r["late"]["late_ticks"] == s["tasks"][-1]["overruns"] and
              r["late"]["task"] == tasks - 1, f"status: axis {a}'s late ticks of task "
              f"{tasks - 1} == its summary's {s['tasks'][-1]['overruns']}")
    rig.check(r["last_logged_task"]["task"] == tasks - 1 and
              r["last_logged_task"]["theta"] == s["tasks"][-1]["theta"],
              f"status: axis {a}'s last logged task, its theta the controller's")

for f in mimo_figures.FIGURES + [os.path.join(a, "loop.png") for a in axes]:
    w, h, rows = lab.png_info(os.path.join(session, f))
    rig.check(w > 300 and h > 300 and rows > 50, f"{f}: a picture ({w} x {h}, {rows} rows)")
figures = mimo_figures.draw(session)


def panels(fig):
    return {ax.get_label(): ax for ax in fig.axes if ax.get_label().split()[0] in ("axis",
                                                                                   "entry")}


entries = mimo_figures.entries_of(os.path.join(session, "rig.toml"))
coupling = [e for e in entries if e[0] != e[1]]
rig.check(len(coupling) == 2, "the gantry has two coupling entries")
theta = panels(figures["theta.png"])
want = [f"entry {a},{a}" for a in axes] + [f"entry {d},{r}" for d, r, _ in coupling]
rig.check(list(theta) == want and len(theta) == len(axes) + len(coupling),
          f"theta.png: a panel per axis and per coupling entry: {list(theta)}")
names = report["theta_names"]
for (d, r, params) in mimo_figures.panel_order(entries, axes):
    lines = {ln.get_label(): ln for ln in theta[f"entry {d},{r}"].get_lines()}
    for p_name in params:
        i = names.index(p_name)
        t0 = report["theta0"][i]
        y = list(lines[f"|{p_name} − θ0| / |θ0|"].get_ydata())
        rig.check(y == [abs(t["theta"][i] - t0) / abs(t0) for t in report["tasks"]],
                  f"theta.png entry {d},{r}: {p_name}'s distance to theta0 per task")
    rig.check(p_name in theta[f"entry {d},{r}"].get_title(), f"entry {d},{r} titled by name")
for fig_name in ["error_rms.png", "error.png"]:
    got = panels(figures[fig_name])
    rig.check(list(got) == [f"axis {a}" for a in axes], f"{fig_name}: a panel per axis")
rms = panels(figures["error_rms.png"])
for a in axes:
    lines = {ln.get_label(): ln for ln in rms[f"axis {a}"].get_lines()}
    rig.check(list(lines["rms(e)"].get_ydata()) == by_axis[a]["rms_e"],
              f"error_rms.png axis {a}: rms(e) per task == session.json's")
    lam = by_axis[a]["lambda"]
    rig.check(list(lines[f"λ = {lam:.3g} m"].get_ydata()) == [lam, lam],
              f"error_rms.png axis {a}: its lambda {lam}")
    e = panels(figures["error.png"])[f"axis {a}"]
    rig.check(f"task {tasks - 1}" in e.get_title(), f"error.png axis {a}: the last task")
    rig.check(len(e.get_lines()[0].get_ydata()) == report["tasks"][-1]["samples"],
              f"error.png axis {a}: every sample of the last task")

# 3. A page per axis from the folder: each data endpoint the axis's own.
viewer = subprocess.Popen(lab.rig_cmd("view", session, "--view", 0), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, env=env)
try:
    urls = {}
    deadline = time.monotonic() + 60
    while len(urls) < len(axes) and time.monotonic() < deadline:
        line = viewer.stdout.readline()
        print(line, end="")
        m = re.match(r"rig: axis (\w+): (http://127\.0\.0\.1:\d+/)\?token=(\w+)", line)
        if m:
            urls[m.group(1)] = (m.group(2), m.group(3))
        if not line and viewer.poll() is not None:
            break
    rig.check(sorted(urls) == axes, f"scripts/rig view: a page per axis ({urls})")
    for a in axes:
        base, token = urls[a]
        with urllib.request.urlopen(f"{base}state.json?token={token}", timeout=10) as r:
            page = json.load(r)
        mine = read_json(os.path.join(session, a, "session.json"))
        rig.check([t["task"] for t in page["tasks"]] == list(range(tasks)),
                  f"axis {a}'s page: its {tasks} tasks")
        rig.check([t["theta"] for t in page["tasks"]] == [t["theta"] for t in mine["tasks"]],
                  f"axis {a}'s page: its row of theta per task")
        rig.check(all(abs(t["rms_e"] - w) <= 1e-12 * w
                      for t, w in zip(page["tasks"], by_axis[a]["rms_e"])),
                  f"axis {a}'s page: its rms(e) per task")
        row0 = [report["theta0"][names.index(n)] for n in by_axis[a]["theta_names"]]
        rig.check(page["theta0"] == row0, f"axis {a}'s page: its row of theta0 {row0}")
finally:
    viewer.send_signal(2)
    viewer.wait(10)

# 4. Replay into loggers and a tuner --watch: the session's theta sequence, bit for bit.
replayed = work.file("replayed")
p = lab.run_rig(env, "up", "--no-build", "--config", config, "--netns", netns, "--session",
                replayed, "--without", "controller", "--without", "plant")
print(p.stdout + p.stderr)
rig.check(p.returncode == 0, "scripts/rig up: a logger per axis and the tuner")
try:
    one_axis = os.path.join(session, "x", "task_0000.lcmlog")
    p = lab.run_rig(env, "replay", one_axis, "--netns", netns)
    rig.check(p.returncode == 1 and "a one-axis log" in p.stderr and "2 axes (x, y)" in p.stderr,
              f"one axis's task file refused: {p.stderr.strip()}")
    short = work.file("short")
    shutil.copytree(session, short)
    os.unlink(os.path.join(short, "y", "task_0002.lcmlog"))
    p = lab.run_rig(env, "replay", short, "--netns", netns)
    rig.check(p.returncode == 1 and "task 2 has no file of axis y" in p.stderr,
              f"a task one axis lacks refused: {p.stderr.strip()}")
    rig.check(tuner_thetas(replayed) == [], "nothing was played")
    p = lab.run_rig(env, "replay", session, "--speed", 8, "--netns", netns, timeout=180)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, "scripts/rig replay of the session folder exited 0")
    deadline = time.monotonic() + 30
    while len(tuner_thetas(replayed)) < tasks and time.monotonic() < deadline:
        time.sleep(0.2)
finally:
    p = lab.run_rig(env, "down", "--netns", netns)
    print(p.stdout + p.stderr)
expected = tuner_thetas(session)
rig.check(len(expected) == tasks, f"the session's tuner updated {tasks} times")
rig.check(tuner_thetas(replayed) == expected,
          "the tuner on the replayed buses: the session's theta sequence bit for bit")
for t, theta_next in expected:
    rig.check(theta_next == [v.hex() for v in report["tasks"][t]["theta_after"]],
              f"task {t}: that sequence is session.json's")
for a in axes:
    was = read_json(os.path.join(session, a, "index.json"))["tasks"]
    now = read_json(os.path.join(replayed, a, "index.json"))["tasks"]
    rig.check([(t["task"], t["servo_samples"], t["missing"]) for t in now] ==
              [(t["task"], t["servo_samples"], t["missing"]) for t in was],
              f"axis {a}'s logger re-recorded every servo sample of every task")
lab.check_clean(netns, replayed)
print("PASS")
