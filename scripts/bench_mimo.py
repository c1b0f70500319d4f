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
- Realtime at 2 kHz (2 tasks of REALTIME_TASK_S a session, both rigs): each axis's late ticks
  (its controller's count, `overruns` in its summary) as a fraction of its samples, against the
  one-axis rig's at 2 kHz; criterion: at most 1.5 x.
  The sessions alternate one, six, one, ..., six, one (after a warm-up pair not counted): each
  6-axis session is paired with the mean of its two one-axis neighbours, which saw the same load;
  the ratio per axis is the median of the pairs' ratios, with a 95 % bootstrap interval over the
  pairs (its sampling error), the pairs' range and the pooled ratio (summed late fractions over
  summed baselines, which one loaded pair can dominate).
A session's late fraction is its tasks' late ticks over their samples.
"""
import math
import os
import random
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
# Each realtime task of the comparison lasts this long on both rigs. The late ticks come in runs,
# one a stall of the machine, a few stalls a second: tasks of 1.5 s saw about 8 runs a session on
# the one-axis rig, whose spread (Poisson, about 35 %) made one pair's ratio swing from 0.4 to 2 on
# a quiet machine (5-pair runs of one build: medians 0.43-1.95). Tasks of 6 s see four times as
# many, halving a pair's spread.
REALTIME_TASK_S = 6.0
# 6-axis realtime sessions a run: this many per repeat of bench_rig.sh (6 at its default of 3).
# Each pair's ratio divides by a one-axis baseline of a few dozen late runs whose lengths vary
# with the stalls: on a quiet machine, 3-5 pairs gave 95 % intervals as wide as 0.7-4.2, and the
# median of a run moved from 0.6 to 2.3 between runs. Twice the pairs narrow the median's spread
# by about 1.4 for 3 more minutes of bench.
PAIRS_PER_REPEAT = 2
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
    lockstep: bool = True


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


def paired_ratios(six, one):
    """Session i of the 6-axis rig against the mean of the one-axis sessions on either side of it
    (i and i + 1: the same load, before and after): [(six_i, base_i)] of late fractions."""
    return [(x, (one[i] + one[i + 1]) / 2) for i, x in enumerate(six)]


def pair_ratio(six, base):
    """One pair's ratio; a pair with no late tick on either side says nothing (None)."""
    if base > 0:
        return six / base
    return None if six == 0 else math.inf


def median_ratio(pairs):
    got = [r for r in (pair_ratio(x, b) for x, b in pairs) if r is not None]
    return med(got) if got else math.nan


def bootstrap_interval(pairs, level=0.95, resamples=4000, seed=26):
    """A percentile bootstrap interval of median_ratio(pairs), resampling whole pairs (a pair
    shares its load), with a fixed seed so that a run's report is reproducible from its numbers."""
    rng = random.Random(seed)
    got = sorted(median_ratio([pairs[rng.randrange(len(pairs))] for _ in pairs])
                 for _ in range(resamples))
    got = [g for g in got if not math.isnan(g)]
    if not got:
        return math.nan, math.nan
    lo = got[int((1 - level) / 2 * len(got))]
    hi = got[min(len(got) - 1, int((1 + level) / 2 * len(got)))]
    return lo, hi


def realtime(bench, axes):
    """Sessions in the order one, six, one, six, ..., six, one after a warm-up pair that is not
    counted (the first sessions of a run are the slowest: page cache, first mlockall): each
    6-axis session paired with its two one-axis neighbours."""
    n = round(REALTIME_TASK_S / TS)
    bench.one_axis_session("realtime", 2, TS, samples=n)  # warm-up, not counted
    mimo_session(bench, "realtime", 2, n)
    load_before = os.getloadavg()
    one, six = [bench.one_axis_session("realtime", 2, TS, samples=n)], []
    pairs = PAIRS_PER_REPEAT * bench.repeats
    for _ in range(pairs):
        six.append(mimo_session(bench, "realtime", 2, n)[1])
        one.append(bench.one_axis_session("realtime", 2, TS, samples=n))
    load_after = os.getloadavg()
    one_frac = [late_fraction(s) for s, *_ in one]
    print(f"realtime {HZ // 1000} kHz, 2 tasks of {n} samples a session; {pairs} 6-axis "
          f"sessions, each between two one-axis sessions ({len(one)} in all; a warm-up pair "
          f"before, not counted); load average {load_before[0]:.2f} before, {load_after[0]:.2f} "
          f"after; late ticks: each controller's own count (`overruns`); criterion: each axis at "
          f"most {CRITERION} x the one-axis rig's")
    ok_one = sum(bench.tuned(s) for s, *_ in one)
    print(f"  one-axis rig : late ticks {100 * med(one_frac):6.3f} % median (sessions "
          f"{', '.join(f'{100 * f:.2f}' for f in one_frac)} %); u->y p99 "
          f"{med([t['latency_p99_us'] for s, *_ in one for t in s['tasks']]):4.0f} us; "
          f"tuned {ok_one}/{len(one)}")
    met = undecided = 0
    worst = 0.0
    for a in axes:
        fracs = [late_fraction(r[a][0]) for r in six]
        pairs = paired_ratios(fracs, one_frac)
        ratio = median_ratio(pairs)
        lo, hi = bootstrap_interval(pairs)
        per_pair = [r for r in (pair_ratio(x, b) for x, b in pairs) if r is not None]
        pooled = sum(x for x, _ in pairs) / max(1e-12, sum(b for _, b in pairs))
        lost = sum(t["missing"] for r in six for t in r[a][1]["tasks"])
        ok = sum(bench.tuned(r[a][0]) for r in six)
        p99 = med([t["latency_p99_us"] for r in six for t in r[a][0]["tasks"]])
        holds = ratio <= CRITERION
        met += holds
        undecided += lo <= CRITERION < hi
        worst = max(worst, ratio)
        print(f"  axis {a:4s}    : late ticks {100 * med(fracs):6.3f} % median; paired ratio "
              f"{ratio:5.2f} x median (95 % interval {lo:.2f}-{hi:.2f}; pairs "
              f"{min(per_pair):.2f}-{max(per_pair):.2f}; pooled {pooled:.2f} x): "
              f"{'met' if holds else 'NOT met'}; u->y p99 {p99:4.0f} us; logger lost {lost}; "
              f"tuned {ok}/{len(six)}")
    print(f"  criterion (late ticks per axis <= {CRITERION} x the one-axis rig's at "
          f"{HZ // 1000} kHz): {'met' if met == len(axes) else 'NOT met'} (held on {met} of "
          f"{len(axes)} axes; worst axis {worst:.2f} x; the interval straddles {CRITERION} on "
          f"{undecided} of {len(axes)})", flush=True)


def run(bench):
    axes = axis_names(stage_text())
    print(f"\nmulti-axis: {STAGE}, {len(axes)} axes ({', '.join(axes)}): one plant, a controller "
          f"and a logger per axis, one tuner; each session interleaved with one of the one-axis "
          f"rig", flush=True)
    if bench.lockstep:
        lockstep(bench, axes)
    if bench.realtime:
        realtime(bench, axes)
