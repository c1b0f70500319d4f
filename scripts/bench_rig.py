"""The body of scripts/bench_rig.sh (runs inside its network namespace).

Lockstep throughput against the best plain liblcm ping-pong (the same message sizes and provider
URL as the rig; of a blocking lcm_handle loop and the rig's ppoll + lcm_handle, the faster); the
latency from a task's last sample to the new theta at the controller, taken apart into its steps
(from the session log's receive times), with the peak memory of the logger and the tuner, at each
N of --theta-n; per rate (2, 4, 8 kHz): bare LCM paced at the rate, both ends at the rig's
SCHED_FIFO priority, against the full rig in the realtime clock at the same rate. Medians over the
repeats, with ratios rig / bare, all from the same run. Then the multi-axis part (bench_mimo.py):
the 6-axis stage against the one-axis rig, interleaved in the same run.
  bench_rig.py [REPEATS] [--theta-n 6000,60000,600000] [--no-realtime]
               [--no-multi-axis | --multi-axis-only] [--no-lockstep]"""
import argparse
import json
import os
import secrets
import statistics
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
BIN = os.environ.get("FFRIG_BIN", os.path.join(ROOT, "build", "bin"))  # as the tests
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ffrig_rig import records  # noqa: E402  (the JSON files, checked against schemas/)
import bench_mimo  # noqa: E402  (the multi-axis part)
parser = argparse.ArgumentParser()
parser.add_argument("repeats", nargs="?", type=int, default=3)
parser.add_argument("--theta-n", default="6000", help="N (samples per task) of the latency runs")
parser.add_argument("--no-realtime", action="store_true", help="lockstep and latency only")
parser.add_argument("--no-lockstep", action="store_true",
                    help="the multi-axis part: its realtime sessions only")
which = parser.add_mutually_exclusive_group()
which.add_argument("--no-multi-axis", action="store_true", help="the one-axis rig only")
which.add_argument("--multi-axis-only", action="store_true",
                   help="the multi-axis part only (with the one-axis sessions it compares with)")
args = parser.parse_args()
repeats = args.repeats
work = tempfile.mkdtemp(prefix="ffrig-bench-")
KEY = os.path.join(work, "bus.key")
with os.fdopen(os.open(KEY, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "w") as f:
    f.write(secrets.token_hex(32) + "\n")  # the rig signs every message, as in a real session
PRIORITY = 80  # the rig's default [controller] / [plant_sim] realtime_priority
TASK_S = 1.5   # [s] of a realtime task (the paper's moves fit: 0.1 + 2 x 0.3 + moves)
RATES = [(2000, 5e-4), (4000, 2.5e-4), (8000, 1.25e-4)]
med = statistics.median
runs = 0


def exe(name):
    return os.path.join(BIN, name)


def fifo(cmd):
    return ["chrt", "-f", str(PRIORITY)] + cmd


URL = "udpm://239.255.76.67:7667?ttl=0"  # the rig's default [lcm] url


def bare(count, period_us, realtime, wait="poll", ports="own"):
    """One bare ping-pong run; `wait` "block" (lcm_handle) or "poll" (ppoll + lcm_handle);
    `ports` "one" (both ways on the URL) or "own" (ping and pong on ports of their own)."""
    wrap = fifo if realtime else (lambda c: c)
    echo = subprocess.Popen(wrap([exe("ffrig-lcm-pingpong"), "echo", URL, wait, ports]))
    # No wait for the echo here: the ping asks every 100 ms until the echo answers (up to 10 s).
    try:
        out = subprocess.run(wrap([exe("ffrig-lcm-pingpong"), "ping", str(count), str(period_us),
                                   URL, wait, ports]),
                             capture_output=True, text=True, timeout=120).stdout
    finally:
        # The ping's last messages stop the echo (exit 0); a signal only if they were lost (or
        # the ping failed): SIGTERM, which a blocking echo takes by its default action.
        try:
            echo.wait(2)
        except subprocess.TimeoutExpired:
            echo.terminate()
            echo.wait()
    return json.loads(out)


def vm_hwm_kib(pid):
    """Peak resident memory (VmHWM) of a running process [KiB]."""
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return -1


def session_log_times(path):
    """recv_utime of each control message in a session.lcmlog: {(channel, task): [utime, ...]}."""
    times = {}
    with open(path, "rb") as f:
        data = f.read()
    i = 0
    while i + 28 <= len(data):
        sync, _, utime, clen, dlen = struct.unpack(">IqqII", data[i:i + 28])
        if sync != 0xEDA1DA01:
            break
        channel = data[i + 28:i + 28 + clen].decode()
        payload = data[i + 28 + clen:i + 28 + clen + dlen]
        i += 28 + clen + dlen
        if channel in ("FFRIG_TASK_END", "FFRIG_TASK_FILE", "FFRIG_THETA",
                       "FFRIG_THETA_DECISION") and len(payload) >= 24:
            # Every one of these types starts with its hash, utime and task (int64, big-endian).
            task = struct.unpack(">q", payload[16:24])[0]
            times.setdefault((channel, task), []).append(utime)
    return times


def session(clock, tasks, Ts=5e-4, samples=None):
    """One session of the full rig; returns the controller's summary, the logger's index, the
    last-sample -> theta latencies [ms], the steps of each (task end -> task file -> theta ->
    decision, [ms], from the logger's receive times) and the peak memory of the logger and the
    tuner [KiB]."""
    global runs
    runs += 1
    tag = f"{clock}-{runs}"
    cfg = os.path.join(work, f"{tag}.toml")
    summary = os.path.join(work, f"{tag}-summary.json")
    log = os.path.join(work, tag + "-log")
    if samples is None:
        samples = round(TASK_S / Ts) if clock == "realtime" else 6000
    with open(cfg, "w") as f:
        f.write(f"""
[lcm]
key_file = "{KEY}"
session_id = "be4c000000000001"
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
    subprocess.run([exe("ffrig-controller"), "--config", cfg], stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, timeout=300 + samples * tasks / 1000)
    time.sleep(0.3)  # the logger's index of the last task
    memory = {"logger": vm_hwm_kib(procs[1].pid), "tuner": vm_hwm_kib(procs[2].pid)}
    for p in procs:
        p.terminate()
        p.wait()
    s = records.load("controller", summary)
    index = records.load_in(log, "index")
    # Each applied theta's last sample -> decided, as the controller measured it.
    latencies = [d["latency_ms"] for t in s["tasks"] for d in t.get("decisions", [])
                 if d["accepted"]]
    times = session_log_times(os.path.join(log, "session.lcmlog"))
    steps = []
    for t in range(tasks):
        try:
            end, announced = times[("FFRIG_TASK_END", t)][0], times[("FFRIG_TASK_FILE", t)][0]
            theta, decided = times[("FFRIG_THETA", t)][0], times[("FFRIG_THETA_DECISION", t)][0]
        except KeyError:
            continue
        steps.append(((announced - end) / 1e3, (theta - announced) / 1e3, (decided - theta) / 1e3))
    return s, index, latencies, steps, memory


def tuned(s):
    """Every task complete and usable, and every update the tuner sent was applied."""
    decisions = [d for t in s["tasks"] for d in t.get("decisions", [])]
    return (s["complete"] and all(t["usable"] for t in s["tasks"]) and len(decisions) > 0
            and all(d["accepted"] for d in decisions))


print(f"repeats: {repeats} (medians over repeats); bare LCM and the rig's plant and controller "
      f"at SCHED_FIFO {PRIORITY}; realtime tasks of {TASK_S} s (the multi-axis part: "
      f"{bench_mimo.REALTIME_TASK_S:g} s on both rigs)", flush=True)


def print_latency(n, theta_ms, steps, memory):
    cut = [med([x[i] for x in steps]) if steps else float("nan") for i in range(3)]
    print(f"N = {n:7d}: last sample -> new theta at the controller median {med(theta_ms):6.1f} ms "
          f"(min {min(theta_ms):.1f}, max {max(theta_ms):.1f}, n = {len(theta_ms)}); "
          f"task end -> file announced {cut[0]:.1f}, -> theta sent {cut[1]:.1f}, -> decided "
          f"{cut[2]:.1f} ms; peak memory logger {max(m['logger'] for m in memory) / 1024:.0f} MiB, "
          f"tuner {max(m['tuner'] for m in memory) / 1024:.0f} MiB", flush=True)


def one_axis():
    """The one-axis rig against bare LCM: lockstep, latency, realtime per rate."""
    # Lockstep: throughput against the best back-to-back bare round trip, interleaved run by run.
    b2b = {(w, p): [] for w in ("block", "poll") for p in ("one", "own")}
    lock, theta_ms, steps = [], [], []
    for _ in range(repeats):
        for wait, ports in b2b:
            b2b[(wait, ports)].append(bare(6000, 0, False, wait, ports)["round_trips_per_s"])
        s, _, lat, st, _ = session("lockstep", 2)
        lock += [t["samples_closed"] / t["duration_s"] for t in s["tasks"]]
        theta_ms += lat
        steps += st
    best = max(b2b, key=lambda w: med(b2b[w]))
    bare_rate = med(b2b[best])
    for wait, ports in b2b:
        r = med(b2b[(wait, ports)])
        print(f"bare LCM round trip, back to back "
              f"({wait:5s}, {ports} port{'s' if ports == 'own' else ''})"
              f": {r:8.0f} round trips/s ({1e6 / r:.0f} us each)")
    print(f"rig lockstep (plant+logger+tuner)              : {med(lock):8.0f} samples/s "
          f"= {med(lock) / bare_rate:.2f} x the best bare ({best[0]}, {best[1]} port"
          f"{'s' if best[1] == 'own' else ''})", flush=True)

    print("\nlatency from a task's last sample to the new theta (lockstep, medians; steps from the "
          "logger's receive times)")
    for n in [int(x) for x in args.theta_n.split(",")]:
        if n == 6000:
            _, _, _, _, mem = session("lockstep", 2)
            print_latency(n, theta_ms, steps, [mem])
            continue
        lat, st, mem = [], [], []
        # Large N: one session of one task (its update is awaited as any other's).
        for _ in range(repeats if n <= 60000 else 1):
            _, _, l, s_, m = session("lockstep", 2 if n <= 60000 else 1, samples=n)
            lat += l
            st += s_
            mem.append(m)
        print_latency(n, lat, st, mem)
    if args.no_realtime:
        return

    # Realtime, per rate.
    print("\nrealtime     | late ticks [%]       | u->y p50 [us]  | u->y p99 [us]   "
          "| u->y p99.9 [us] | logger lost | tuned")
    print("             | bare   rig    ratio  | bare rig       | bare rig  ratio "
          "| bare rig        |             |")
    fastest = None
    for hz, Ts in RATES:
        n = round(TASK_S / Ts)
        period_us = round(Ts * 1e6)
        b = [bare(n, period_us, True, "poll", "own") for _ in range(repeats)]
        r = [session("realtime", 2, Ts) for _ in range(repeats)]
        tasks = [t for s, *_ in r for t in s["tasks"]]
        b_late = med([x["late"] / x["count"] for x in b])
        r_late = med([t["overruns"] / t["samples_closed"] for t in tasks if t["samples_closed"]])
        b99, r99 = med([x["p99_us"] for x in b]), med([t["latency_p99_us"] for t in tasks])
        lost = sum(t["missing"] for _, index, *_ in r for t in index["tasks"])
        ok = all(tuned(s) for s, *_ in r)
        if ok and lost == 0:
            fastest = hz
        ratio = f"{r_late / b_late:5.2f}" if b_late > 0 else "  inf" if r_late > 0 else "  -  "
        print(f"{hz / 1000:.0f} kHz {period_us:3d} us | {100 * b_late:5.2f} {100 * r_late:5.2f}  "
              f"{ratio}  | {med([x['p50_us'] for x in b]):4.0f} "
              f"{med([t['latency_p50_us'] for t in tasks]):4.0f}      | {b99:4.0f} {r99:4.0f}  "
              f"{r99 / b99:4.2f}  | {med([x['p999_us'] for x in b]):4.0f} "
              f"{med([t['latency_p999_us'] for t in tasks]):5.0f}      | {lost:11d} | "
              f"{'yes' if ok else 'NO'} ({sum(tuned(s) for s, *_ in r)}/{len(r)})", flush=True)
    print(f"\nfastest rate at which every session tuned with no sample lost: "
          f"{fastest / 1000:.0f} kHz" if fastest else "\nno rate tuned every session")


if not args.multi_axis_only:
    one_axis()
if not args.no_multi_axis:
    bench_mimo.run(bench_mimo.Bench(exe=exe, fifo=fifo, key=KEY, work=work, repeats=repeats,
                                    one_axis_session=session, tuned=tuned,
                                    realtime=not args.no_realtime,
                                    lockstep=not args.no_lockstep))
