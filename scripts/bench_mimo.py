"""The multi-axis part of scripts/bench_rig.sh (issue 26's scale criterion), in the same run as the
one-axis part: the 6-axis stage tests/gantry/six_axis.toml on the full rig (one ffrig-plant, a
ffrig-controller --axis and a ffrig-logger --axis per axis, one ffrig-tuner --watch), each of its
sessions interleaved with a session of the one-axis rig, so that both see the same load of the
shared machine.
- Lockstep: samples/s of the 6-axis rig (samples of one axis per second: every axis closes one a
  step of the plant) and axis-samples/s (6 x that), against six one-axis lockstep round trips:
  six one-axis rigs run one after the other, i.e. the one-axis rig's samples/s is the yardstick
  of axis-samples/s. That is the fair one: it is what tuning the six axes one at a time with the
  one-axis rig gives (the practice issue 26 replaces), the same work per axis-sample (a
  controller, a logger and a plant step each). Six one-axis rigs at once would measure six
  plants and six tuners contending for the machine's two cores, which no stage runs.
- Realtime at 2 kHz: each axis's late ticks (its controller's count, `overruns` in its summary)
  as a fraction of its samples, against the one-axis rig's at 2 kHz; criterion: at most 1.5 x.
Medians over the repeats (a session's late fraction is its tasks' late ticks over their samples).
"""
import os
import re
import statistics
import subprocess
import time
from dataclasses import dataclass
from typing import Callable

from ffrig_rig import records

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
STAGE = "tests/gantry/six_axis.toml"
LOCKSTEP_N = 6000  # the one-axis lockstep sessions' N (bench_rig.py's session)
HZ, TS = 2000, 5e-4
CRITERION = 1.5  # late ticks per axis at most 1.5 x the one-axis rig's
med = statistics.median


@dataclass
class Bench:
    exe: Callable[[str], str]
    fifo: Callable[[list], list]
    key: str
    work: str
    repeats: int
    one_axis_session: Callable  # bench_rig.session(clock, tasks, Ts=..., samples=...)
    tuned: Callable  # bench_rig.tuned(summary)
    realtime: bool


def stage_text():
    with open(os.path.join(ROOT, STAGE)) as f:
        return f.read()


def axis_names(text):
    return re.findall(r'^\[\[axes\]\]\s*\nname\s*=\s*"([A-Za-z0-9_]+)"', text, re.M)


runs = 0


def mimo_session(bench, clock, tasks, samples, extra="", controller=""):
    """One session of the multi-axis rig on STAGE (`controller`: lines of its [controller] table,
    `extra`: tables appended): its config file and {axis: (its controller's summary, its logger's
    index)}."""
    global runs
    runs += 1
    tag = f"mimo-{clock}-{runs}"
    text = stage_text()
    axes = axis_names(text)
    text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {tasks}", text, flags=re.M)
    text = re.sub(r"^samples\s*=\s*\d+", f"samples = {samples}", text, flags=re.M)
    log = os.path.join(bench.work, tag + "-log")
    cfg = os.path.join(bench.work, tag + ".toml")
    # The process sections after the stage's tables (a TOML table may follow an array of tables).
    with open(cfg, "w") as f:
        f.write(text + f"""
[lcm]
key_file = "{bench.key}"
session_id = "be4c000000000002"
[controller]
clock = "{clock}"
theta_timeout = 20.0
{controller}
[logger]
dir = "{log}"
{extra}""")
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [subprocess.Popen([bench.exe("ffrig-plant"), "--config", cfg],
                              stdout=subprocess.DEVNULL),
             subprocess.Popen([bench.exe("ffrig-tuner"), "--config", cfg, "--watch"], **quiet)]
    procs += [subprocess.Popen([bench.exe("ffrig-logger"), "--config", cfg, "--axis", a],
                               stdout=subprocess.DEVNULL) for a in axes]
    summary = {a: os.path.join(bench.work, f"{tag}-summary-{a}.json") for a in axes}
    controllers = [subprocess.Popen([bench.exe("ffrig-controller"), "--config", cfg, "--axis", a,
                                     "--summary", summary[a]], **quiet) for a in axes]
    try:
        for c in controllers:
            c.wait(timeout=300 + samples * tasks / 1000)
    finally:
        time.sleep(0.3)  # the loggers' indexes of the last task
        for p in procs + controllers:
            if p.poll() is None:
                p.terminate()
            p.wait()
    return cfg, {a: (records.load("controller", summary[a]),
                     records.load_in(os.path.join(log, a), "index")) for a in axes}


def late_fraction(summary):
    """A session's late ticks over its closed samples (its controller's own count)."""
    closed = sum(t["samples_closed"] for t in summary["tasks"])
    return sum(t["overruns"] for t in summary["tasks"]) / closed if closed else float("nan")


def late_count(summary):
    return sum(t["overruns"] for t in summary["tasks"])


def lockstep(bench, axes):
    one, six = [], []
    for _ in range(bench.repeats):
        s, *_ = bench.one_axis_session("lockstep", 2)
        one += [t["samples_closed"] / t["duration_s"] for t in s["tasks"]]
        _, r = mimo_session(bench, "lockstep", 2, LOCKSTEP_N)
        # A task of the stage is as fast as its slowest axis (the plant steps when every u is in).
        for j in range(len(r[axes[0]][0]["tasks"])):
            six.append(min(r[a][0]["tasks"][j]["samples_closed"] / r[a][0]["tasks"][j]["duration_s"]
                           for a in axes))
    r1, r6 = med(one), med(six)
    print(f"lockstep, N = {LOCKSTEP_N}, 2 tasks a session, medians of {bench.repeats} sessions' "
          f"tasks:")
    print(f"  one-axis rig                  : {r1:8.0f} samples/s; six one-axis rigs one after "
          f"the other (the yardstick): {r1 / len(axes):6.0f} samples of all six axes/s = "
          f"{r1:6.0f} axis-samples/s")
    print(f"  {len(axes)}-axis rig                    : {r6:8.0f} samples/s (of each axis) = "
          f"{len(axes) * r6:6.0f} axis-samples/s = {len(axes) * r6 / r1:.2f} x six one-axis "
          f"round trips", flush=True)


def realtime(bench, axes):
    one, six = [], []
    n = round(1.5 / TS)
    for _ in range(bench.repeats):
        one.append(bench.one_axis_session("realtime", 2, TS))
        six.append(mimo_session(bench, "realtime", 2, n)[1])
    base = med([late_fraction(s) for s, *_ in one])
    base_count = med([late_count(s) for s, *_ in one])
    print(f"realtime {HZ // 1000} kHz, 2 tasks of {n} samples a session, medians of "
          f"{bench.repeats} sessions; late ticks: each controller's own count "
          f"(`overruns`), criterion: each axis at most {CRITERION} x the one-axis rig's")
    ok_one = sum(bench.tuned(s) for s, *_ in one)
    print(f"  one-axis rig : late ticks {100 * base:6.3f} % (median {base_count:.0f} a session); "
          f"u->y p99 {med([t['latency_p99_us'] for s, *_ in one for t in s['tasks']]):4.0f} us; "
          f"tuned {ok_one}/{len(one)}")
    met = 0
    for a in axes:
        frac = med([late_fraction(r[a][0]) for r in six])
        count = med([late_count(r[a][0]) for r in six])
        lost = sum(t["missing"] for r in six for t in r[a][1]["tasks"])
        ok = sum(bench.tuned(r[a][0]) for r in six)
        p99 = med([t["latency_p99_us"] for r in six for t in r[a][0]["tasks"]])
        if base > 0:
            ratio = frac / base
            holds = ratio <= CRITERION
            shown = f"{ratio:5.2f} x"
        else:
            holds = frac == 0
            shown = "    0 = 0" if holds else "  inf x"
        met += holds
        print(f"  axis {a:4s}    : late ticks {100 * frac:6.3f} % (median {count:.0f} a session) "
              f"= {shown} the one-axis rig's: {'met' if holds else 'NOT met'}; u->y p99 "
              f"{p99:4.0f} us; logger lost {lost}; tuned {ok}/{len(six)}")
    print(f"  criterion (late ticks per axis <= {CRITERION} x the one-axis rig's at "
          f"{HZ // 1000} kHz): {'met' if met == len(axes) else 'NOT met'} (held on {met} of "
          f"{len(axes)} axes)", flush=True)


def run(bench):
    axes = axis_names(stage_text())
    print(f"\nmulti-axis: {STAGE}, {len(axes)} axes ({', '.join(axes)}): one plant, a controller "
          f"and a logger per axis, one tuner; each session interleaved with one of the one-axis "
          f"rig", flush=True)
    lockstep(bench, axes)
    if bench.realtime:
        realtime(bench, axes)
