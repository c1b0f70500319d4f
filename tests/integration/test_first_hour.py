"""Issue 29, a newcomer's first hour, on one session of `scripts/rig up` (5 tasks, prop, its own
namespace; HOME a fresh folder, so the launcher makes the key at ~/.config/ffrig/bus.key as on a
new machine):
- the controller finishes its session: `scripts/rig status` says "finished" and exits 0, the
  plant is idle (not "running task");
- `scripts/rig spy` without a display says so in one line and offers the headless forms;
- ffrig-tuner --log on a task file with no key option finds the key: in ~/.config/ffrig, and
  with only the rig.toml beside the file; with neither, the error lists every place looked in;
- ffrig-tuner --method m2 on two tasks of the prop session names the real reason (their
  theta differ)."""
import json
import os
import re
import shutil
import subprocess
import tempfile
import time

import lab
import rig

BIN = os.path.join(lab.BUILD, "bin")
tasks = 5
netns = lab.netns_name("first")
work = rig.Workdir("first-hour")
session = work.file("session")
home = tempfile.mkdtemp(prefix="ffrig-home-")
env = lab.env()
env.pop("FFRIG_KEY_FILE")  # the launcher's default: ~/.config/ffrig/bus.key
env.pop("DISPLAY", None)
env["HOME"] = home
key = os.path.join(home, ".config", "ffrig", "bus.key")

p = lab.run_rig(env, "up", "--no-build", "--tasks", tasks, "--netns", netns, "--session", session,
                timeout=120)
print(p.stdout + p.stderr)
try:
    rig.check(p.returncode == 0, f"scripts/rig up exited 0 ({p.returncode})")
    rig.check(f"created the bus key {key}" in p.stdout + p.stderr and os.path.exists(key),
              "the launcher made the key in ~/.config/ffrig")
    # The controller runs its session and exits; its summary says when it is finished.
    summary_path = os.path.join(session, "controller.json")
    deadline = time.monotonic() + 150
    summary = {}
    while time.monotonic() < deadline:
        try:
            with open(summary_path) as f:
                summary = json.load(f)
        except (OSError, ValueError):
            summary = {}
        if summary.get("finished"):
            break
        time.sleep(0.2)
    rig.check(summary.get("finished") and summary.get("complete"),
              f"the controller finished its session ({summary.get('tasks_run')} tasks)")
    with open(os.path.join(env["FFRIG_STATE_DIR"], f"{netns}.json")) as f:
        controller_pid = json.load(f)["pids"]["controller"]

    def controller_alive():
        try:
            with open(f"/proc/{controller_pid}/stat") as f:
                return f.read().split()[2] != "Z"
        except OSError:
            return False
    while controller_alive() and time.monotonic() < deadline:
        time.sleep(0.1)  # its summary is written just before it exits
    rig.check(not controller_alive(), "the controller exited after its session")

    s = lab.run_rig(env, "status", "--netns", netns, timeout=60)
    print(s.stdout + s.stderr)
    rig.check(s.returncode == 0, f"status of a finished session exits 0 ({s.returncode})")
    rig.check(f"session finished: complete, {tasks} tasks run, {tasks} updates applied" in
              s.stdout, "status says the session finished")
    rig.check(re.search(r"^controller\s+-\s+finished: complete", s.stdout, re.M) is not None,
              "the controller's row says finished, not 'no heartbeat'")
    rig.check(re.search(r"^plant\s+\d+\s+idle\b", s.stdout, re.M) is not None,
              "the plant is idle after the session's last task, not running a task")

    sp = lab.run_rig(env, "spy", "--netns", netns, timeout=60)
    print(sp.stdout + sp.stderr)
    err = sp.stderr.strip()
    rig.check(sp.returncode == 1 and len(err.splitlines()) == 1 and
              err.startswith("rig: lcm-spy needs a display: $DISPLAY is not set") and
              "scripts/rig spy --check" in err and "ffrig-status --follow" in err and
              "Exception" not in sp.stdout + err,
              "spy without a display: one line, with the headless forms")
    if shutil.which("xdpyinfo"):
        bad = dict(env, DISPLAY=":97")  # no X server there
        if not os.path.exists("/tmp/.X11-unix/X97"):
            sp = lab.run_rig(bad, "spy", "--netns", netns, timeout=60)
            err = sp.stderr.strip()
            rig.check(sp.returncode == 1 and len(err.splitlines()) == 1 and
                      "cannot open display :97" in err, f"a display that does not open ({err})")
finally:
    d = lab.run_rig(env, "down", "--netns", netns, timeout=60)
    print(d.stdout + d.stderr)
lab.check_clean(netns, session)

# The key where the launcher made it: no key option, no config.
tuner = os.path.join(BIN, "ffrig-tuner")
task3 = os.path.join(session, "task_0003.lcmlog")
t = subprocess.run([tuner, "--log", task3], capture_output=True, text=True, env=env, timeout=60)
rig.check(t.returncode == 0 and '"theta_next"' in t.stdout,
          f"ffrig-tuner --log with the key in ~/.config/ffrig ({t.stderr.strip()})")
# Only the rig.toml beside the file (a home without a key).
empty_home = dict(env, HOME=tempfile.mkdtemp(prefix="ffrig-home-empty-"))
beside = work.file("beside")
os.makedirs(beside)
for f in ("rig.toml", "task_0003.lcmlog"):
    shutil.copy(os.path.join(session, f), beside)
t = subprocess.run([tuner, "--log", os.path.join(beside, "task_0003.lcmlog")], capture_output=True,
                   text=True, env=empty_home, timeout=60)
rig.check(t.returncode == 0 and '"theta_next"' in t.stdout,
          f"ffrig-tuner --log with only the rig.toml beside the file ({t.stderr.strip()})")
# Neither: every place named, with why it had no key.
alone = work.file("alone")
os.makedirs(alone)
shutil.copy(task3, alone)
t = subprocess.run([tuner, "--log", os.path.join(alone, "task_0003.lcmlog")], capture_output=True,
                   text=True, env=empty_home, timeout=60)
print(t.stderr)
lines = t.stderr.strip().splitlines()
rig.check(t.returncode == 2 and lines[0] == "ffrig-tuner: no key for the bus; looked in, in this "
          "order:", f"no key: the error says so ({lines[:1]})")
for i, part in enumerate(["1. --key-file: not given", "2. [lcm] key_file of ",
                          f"3. [lcm] key_file of {alone}/rig.toml beside ",
                          "4. $FFRIG_KEY_FILE: not set",
                          f"5. {empty_home['HOME']}/.config/ffrig/bus.key: no such file"]):
    rig.check(len(lines) > i + 1 and lines[i + 1].strip().startswith(part),
              f"place {i + 1} named ({lines[i + 1] if len(lines) > i + 1 else None!r})")
rig.check("--insecure" in lines[-1], "and how to give a key")

# m2 on two consecutive tasks of the prop session: their theta differ, and the tuner says so.
task4 = os.path.join(session, "task_0004.lcmlog")
t = subprocess.run([tuner, "--method", "m2", "--log", task3, "--log", task4], capture_output=True,
                   text=True, env=env, timeout=60)
print(t.stderr)
rig.check(t.returncode == 1 and re.search(r"task 3 \(.*task_0003\.lcmlog\) ran theta = \[.*\] and "
                                          r"task 4 \(.*task_0004\.lcmlog\) ran theta = \[.*\]: m2 "
                                          r"needs two tasks run with the same theta", t.stderr),
          "m2 on two tasks of different theta names the reason")
print("PASS")
