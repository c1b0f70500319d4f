"""The body of scripts/bench_rig.sh (runs inside its network namespace).

Per rate (2, 4, 8 kHz): bare LCM paced at the rate, both ends at the rig's SCHED_FIFO priority,
against the full rig (plant, controller, logger, tuner --watch) in the realtime clock at the same
rate, in the same run; medians over the repeats, with ratios rig / bare. Also lockstep
throughput against a back-to-back bare round trip, and the latency from a task's last sample to
the new theta at the controller."""
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
BIN = os.path.join(ROOT, "build", "bin")
repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
work = tempfile.mkdtemp(prefix="ffrig-bench-")
PRIORITY = 80  # the rig's default [controller] / [plant_sim] realtime_priority
TASK_S = 1.5   # [s] of a realtime task (the paper's moves fit: 0.1 + 2 x 0.3 + moves)
RATES = [(2000, 5e-4), (4000, 2.5e-4), (8000, 1.25e-4)]
med = statistics.median
runs = 0


def exe(name):
    return os.path.join(BIN, name)


def fifo(cmd):
    return ["chrt", "-f", str(PRIORITY)] + cmd


def bare(count, period_us, realtime):
    wrap = fifo if realtime else (lambda c: c)
    echo = subprocess.Popen(wrap([exe("ffrig-lcm-pingpong"), "echo"]))
    time.sleep(0.5)  # let the echo subscribe before the first ping (a lost first ping aborts)
    try:
        out = subprocess.run(wrap([exe("ffrig-lcm-pingpong"), "ping", str(count), str(period_us)]),
                             capture_output=True, text=True, timeout=120).stdout
    finally:
        echo.terminate()
        echo.wait()
    return json.loads(out)


def session(clock, tasks, Ts=5e-4):
    """One session of the full rig; returns the controller's summary, the logger's index and
    the last-sample -> theta latencies [ms]."""
    global runs
    runs += 1
    tag = f"{clock}-{runs}"
    cfg = os.path.join(work, f"{tag}.toml")
    summary = os.path.join(work, f"{tag}-summary.json")
    log = os.path.join(work, tag + "-log")
    samples = round(TASK_S / Ts) if clock == "realtime" else 6000
    with open(cfg, "w") as f:
        f.write(f"""
[rig]
tasks = {tasks}
Ts = {Ts!r}
samples = {samples}
[controller]
clock = "{clock}"
summary = "{summary}"
theta_timeout = 20.0
[logger]
dir = "{log}"
""")
    procs = [subprocess.Popen([exe("ffrig-plant"), "--config", cfg], stdout=subprocess.DEVNULL),
             subprocess.Popen([exe("ffrig-logger"), "--config", cfg], stdout=subprocess.DEVNULL),
             subprocess.Popen([exe("ffrig-tuner"), "--config", cfg, "--watch"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    out = subprocess.run([exe("ffrig-controller"), "--config", cfg], capture_output=True,
                         text=True, timeout=300).stdout
    time.sleep(0.3)  # the logger's index of the last task
    for p in procs:
        p.terminate()
        p.wait()
    with open(summary) as f:
        s = json.load(f)
    with open(os.path.join(log, "index.json")) as f:
        index = json.load(f)
    latencies = [float(m) for m in re.findall(r"theta decided: ([0-9.]+) ms", out)]
    return s, index, latencies


def tuned(s):
    """Every task complete and usable, and every update the tuner sent was applied."""
    decisions = [d for t in s["tasks"] for d in t.get("decisions", [])]
    return (s["complete"] and all(t["usable"] for t in s["tasks"]) and len(decisions) > 0
            and all(d["accepted"] for d in decisions))


print(f"repeats: {repeats} (medians over repeats); bare LCM and the rig's plant and controller "
      f"at SCHED_FIFO {PRIORITY}; realtime tasks of {TASK_S} s", flush=True)

# Lockstep: throughput against a back-to-back bare round trip.
b2b = [bare(6000, 0, False) for _ in range(repeats)]
lock, theta_ms = [], []
for _ in range(repeats):
    s, _, lat = session("lockstep", 2)
    lock += [t["samples_closed"] / t["duration_s"] for t in s["tasks"]]
    theta_ms += lat
bare_rate = med([r["round_trips_per_s"] for r in b2b])
print(f"bare LCM round trip, back to back : {bare_rate:8.0f} round trips/s "
      f"({1e6 / bare_rate:.0f} us each)")
print(f"rig lockstep (plant+logger+tuner) : {med(lock):8.0f} samples/s "
      f"= {med(lock) / bare_rate:.2f} x bare")
print(f"last sample -> new theta at the controller: median {med(theta_ms):.1f} ms "
      f"(min {min(theta_ms):.1f}, max {max(theta_ms):.1f}, n = {len(theta_ms)})", flush=True)

# Realtime, per rate.
print("\nrealtime     | late ticks [%]       | u->y p50 [us]  | u->y p99 [us]   | u->y p99.9 [us] "
      "| logger lost | tuned")
print("             | bare   rig    ratio  | bare rig       | bare rig  ratio | bare rig        |"
      "             |")
fastest = None
for hz, Ts in RATES:
    n = round(TASK_S / Ts)
    period_us = round(Ts * 1e6)
    b = [bare(n, period_us, True) for _ in range(repeats)]
    r = [session("realtime", 2, Ts) for _ in range(repeats)]
    tasks = [t for s, _, _ in r for t in s["tasks"]]
    b_late = med([x["late"] / x["count"] for x in b])
    r_late = med([t["overruns"] / t["samples_closed"] for t in tasks if t["samples_closed"]])
    b99, r99 = med([x["p99_us"] for x in b]), med([t["latency_p99_us"] for t in tasks])
    lost = sum(t["missing"] for _, index, _ in r for t in index["tasks"])
    ok = all(tuned(s) for s, _, _ in r)
    if ok and lost == 0:
        fastest = hz
    ratio = f"{r_late / b_late:5.2f}" if b_late > 0 else "  inf" if r_late > 0 else "  -  "
    print(f"{hz / 1000:.0f} kHz {period_us:3d} us | {100 * b_late:5.2f} {100 * r_late:5.2f}  "
          f"{ratio}  | {med([x['p50_us'] for x in b]):4.0f} "
          f"{med([t['latency_p50_us'] for t in tasks]):4.0f}      | {b99:4.0f} {r99:4.0f}  "
          f"{r99 / b99:4.2f}  | {med([x['p999_us'] for x in b]):4.0f} "
          f"{med([t['latency_p999_us'] for t in tasks]):5.0f}      | {lost:11d} | "
          f"{'yes' if ok else 'NO'} ({sum(tuned(s) for s, _, _ in r)}/{len(r)})", flush=True)
print(f"\nfastest rate at which every session tuned with no sample lost: "
      f"{fastest / 1000:.0f} kHz" if fastest else "\nno rate tuned every session")
