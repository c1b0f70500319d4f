"""The body of scripts/bench_rig.sh (runs inside its network namespace)."""
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

BIN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "bin")
repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
work = tempfile.mkdtemp(prefix="ffrig-bench-")


def exe(name):
    return os.path.join(BIN, name)


def bare(count, period_us):
    echo = subprocess.Popen([exe("ffrig-lcm-pingpong"), "echo"])
    time.sleep(0.5)  # let the echo subscribe before the first ping (a lost first ping aborts)
    try:
        out = subprocess.run([exe("ffrig-lcm-pingpong"), "ping", str(count), str(period_us)],
                             capture_output=True, text=True, timeout=120).stdout
    finally:
        echo.terminate()
        echo.wait()
    return json.loads(out)


def session(clock, tasks, with_tuner):
    cfg = os.path.join(work, f"{clock}.toml")
    summary = os.path.join(work, f"{clock}-summary.json")
    wait_for = '["plant", "logger", "tuner"]' if with_tuner else '["plant"]'
    with open(cfg, "w") as f:
        f.write(f"""
[rig]
tasks = {tasks}
[controller]
clock = "{clock}"
summary = "{summary}"
theta_timeout = {20.0 if with_tuner else 0.1}
wait_for = {wait_for}
[logger]
dir = "{os.path.join(work, clock + '-log')}"
""")
    procs = [subprocess.Popen([exe("ffrig-plant"), "--config", cfg], stdout=subprocess.DEVNULL)]
    if with_tuner:
        procs.append(subprocess.Popen([exe("ffrig-logger"), "--config", cfg], stdout=subprocess.DEVNULL))
        procs.append(subprocess.Popen([exe("ffrig-tuner"), "--config", cfg, "--watch"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    out = subprocess.run([exe("ffrig-controller"), "--config", cfg], capture_output=True,
                         text=True, timeout=300).stdout
    for p in procs:
        p.terminate()
        p.wait()
    with open(summary) as f:
        s = json.load(f)
    latencies = [float(m) for m in re.findall(r"theta decided: ([0-9.]+) ms", out)]
    return s, latencies


med = statistics.median
b2b = [bare(6000, 0) for _ in range(repeats)]
paced = [bare(6000, 500) for _ in range(repeats)]
lock, theta_ms = [], []
for _ in range(repeats):
    s, lat = session("lockstep", 3, True)
    lock += [t["samples_closed"] / t["duration_s"] for t in s["tasks"]]
    theta_ms += lat
rt = [session("realtime", 1, False)[0]["tasks"][0] for _ in range(repeats)]

bare_rate = med([r["round_trips_per_s"] for r in b2b])
print(f"repeats: {repeats} (medians over repeats)")
print(f"bare LCM round trip, back to back : {bare_rate:8.0f} round trips/s "
      f"({1e6 / bare_rate:.0f} us each)")
print(f"rig lockstep (plant+logger+tuner) : {med(lock):8.0f} samples/s "
      f"= {med(lock) / bare_rate:.2f} x bare")
print(f"bare LCM paced at 2 kHz           : p50 {med([r['p50_us'] for r in paced]):.0f} us, "
      f"p99 {med([r['p99_us'] for r in paced]):.0f} us, "
      f"over 450 us {100 * med([r['over_limit'] / r['count'] for r in paced]):.2f} %")
print(f"rig realtime Ts = 0.5 ms          : p50 {med([t['latency_p50_us'] for t in rt]):.0f} us, "
      f"p99 {med([t['latency_p99_us'] for t in rt]):.0f} us, "
      f"overruns {100 * med([t['overruns'] / 6000 for t in rt]):.2f} % of ticks "
      f"({[t['overruns'] for t in rt]})")
print(f"last sample -> new theta at the controller: median {med(theta_ms):.1f} ms "
      f"(min {min(theta_ms):.1f}, max {max(theta_ms):.1f}, n = {len(theta_ms)})")
