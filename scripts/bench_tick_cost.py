"""What a realtime tick costs the rig, per process and thread: one realtime session at 2 kHz of
the one-axis rig (`one`) or of the 6-axis stage tests/gantry/six_axis.toml (`six`), and, over a
window inside its tasks, each thread's CPU time (/proc/PID/task/TID/schedstat, ns) and context
switches (voluntary and not, /proc/.../status) divided by the ticks of the window. The rig's
processes at their configured priorities, as scripts/bench_rig.sh runs them; run it in a network
namespace of its own:
  tests/integration/in_netns.sh /usr/bin/python3 scripts/bench_tick_cost.py one|six [BIN]
(BIN: the programs' folder, default build/bin; another build's to compare). Prints a line per
thread that costs anything, the totals and each axis's late ticks per task, and what a tick costs
while the loop catches up after a stall (the median time between consecutive late ticks of a run
of them, from the logged task files: build/tests/integration/servo_late_count): a run's length is
about the stall over (Ts - that time), so this is the rig's own share of its late ticks."""
import glob
import json
import os
import re
import secrets
import subprocess
import sys
import tempfile
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
TS, SAMPLES, TASKS = 5e-4, 6000, 2  # 3 s tasks: the window (from 3 s, 2 s long) is inside one
WAIT_S, WINDOW_S = 3.0, 2.0


def config(mode, work, key):
    if mode == "six":
        with open(os.path.join(ROOT, "tests/gantry/six_axis.toml")) as f:
            text = f.read()
        axes = re.findall(r'^\[\[axes\]\]\s*\nname\s*=\s*"([A-Za-z0-9_]+)"', text, re.M)
        text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {TASKS}", text, flags=re.M)
        text = re.sub(r"^samples\s*=\s*\d+", f"samples = {SAMPLES}", text, flags=re.M)
    else:
        axes = [None]
        text = f"[rig]\ntasks = {TASKS}\nTs = {TS!r}\nsamples = {SAMPLES}\n"
    # The process sections after the stage's tables (TOML values as JSON writes them).
    sections = {"lcm": {"key_file": key, "session_id": "be4c000000000003"},
                "controller": {"clock": "realtime", "theta_timeout": 20.0},
                "logger": {"dir": os.path.join(work, "log")}}
    for name, values in sections.items():
        text += f"\n[{name}]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in values.items())
    path = os.path.join(work, "rig.toml")
    with open(path, "w") as f:
        f.write(text)
    return path, axes


def snapshot(procs):
    """{(process, tid, thread name): (cpu ns, context switches)}."""
    out = {}
    for name, p in procs.items():
        for t in glob.glob(f"/proc/{p.pid}/task/*"):
            try:
                with open(t + "/schedstat") as f:
                    ns = int(f.read().split()[0])
                with open(t + "/status") as f:
                    status = f.read()
                with open(t + "/comm") as f:
                    comm = f.read().strip()
            except OSError:
                continue
            cs = sum(int(v) for v in re.findall(r"voluntary_ctxt_switches:\s+(\d+)", status))
            out[(name, t.rsplit("/", 1)[1], comm)] = (ns, cs)
    return out


def main():
    mode = sys.argv[1]
    bin_dir = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "build", "bin")
    work = tempfile.mkdtemp(prefix="ffrig-tick-cost-")
    key = os.path.join(work, "bus.key")
    with os.fdopen(os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "w") as f:
        f.write(secrets.token_hex(32) + "\n")
    cfg, axes = config(mode, work, key)
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}

    def start(program, *args):
        return subprocess.Popen([os.path.join(bin_dir, program), "--config", cfg, *args], **quiet)

    def axis(a):
        return ["--axis", a] if a else []
    rest = {"plant": start("ffrig-plant"), "tuner": start("ffrig-tuner", "--watch")}
    rest.update({f"logger {a or ''}": start("ffrig-logger", *axis(a)) for a in axes})
    summary = {a: os.path.join(work, f"summary-{a}.json") for a in axes}
    controllers = {f"controller {a or ''}": start("ffrig-controller", "--summary", summary[a],
                                                  *axis(a)) for a in axes}
    procs = dict(rest, **controllers)
    time.sleep(WAIT_S)
    t1, s1 = time.monotonic(), snapshot(procs)
    time.sleep(WINDOW_S)
    t2, s2 = time.monotonic(), snapshot(procs)
    for c in controllers.values():
        c.wait(300)
    for p in rest.values():
        p.terminate()
        p.wait()
    ticks = (t2 - t1) / TS
    cpu = cs = 0.0
    print(f"{mode}: {bin_dir}; window {t2 - t1:.2f} s = {ticks:.0f} ticks; load average "
          f"{os.getloadavg()[0]:.2f}")
    for k in sorted(s2):
        if k not in s1:
            continue
        d_cpu = (s2[k][0] - s1[k][0]) / 1e3 / ticks
        d_cs = (s2[k][1] - s1[k][1]) / ticks
        cpu += d_cpu
        cs += d_cs
        if d_cpu >= 0.5 or d_cs >= 0.05:
            print(f"  {k[0]:14s} {k[2]:16s}: {d_cpu:6.1f} us CPU, {d_cs:5.2f} context switches "
                  "a tick")
    print(f"  all            : {cpu:6.0f} us CPU, {cs:5.1f} context switches a tick")
    counter = os.path.join(ROOT, "build", "tests", "integration", "servo_late_count")
    for a in axes:
        with open(summary[a]) as f:
            late = [t["overruns"] for t in json.load(f)["tasks"]]
        files = sorted(glob.glob(os.path.join(work, "log", a or "", "task_*.lcmlog")))
        catch_up = [json.loads(subprocess.run([counter, p], capture_output=True, text=True,
                                              check=True).stdout)["catch_up_us"] for p in files]
        print(f"  late ticks per task{' of ' + a if a else ''}: {late}; catching up, a tick "
              f"every {catch_up} us (per task; -1: no run of 3)")


main()
