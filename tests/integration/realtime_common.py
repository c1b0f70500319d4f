"""Shared by the realtime integration tests: a realtime session of the full rig (plant, logger,
tuner --watch, controller) checked against the in-process engine bit for bit, with the timing
figures checked against what was logged."""
import json
import os

import rig

N, TS = 6000, 5e-4


def logged_late(work, task):
    path = os.path.join(work.file("log"), f"task_{task:04d}.lcmlog")
    r = rig.run([os.path.join(rig.TEST_BIN, "servo_late_count"), path])
    rig.check(r.returncode == 0, f"task {task}: the logged task file reads ({r.stderr.strip()})")
    return json.loads(r.stdout)


def thread_priorities(pid):
    """(policy, rt priority, nice) of every thread of a process (/proc/PID/task/*/stat fields
    41, 40 and 19)."""
    out = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{tid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        out.append((int(fields[38]), int(fields[37]), int(fields[16])))
    return out


def check_priorities(procs):
    """The plant (every thread, LCM's receive thread too) at SCHED_FIFO, or one warning line
    saying why not; the logger and the tuner below it (SCHED_FIFO at a lower priority, or
    normal with nice >= 0): never above the loop."""
    plant = thread_priorities(procs["plant"].proc.pid)
    warnings = [line for line in procs["plant"].err().splitlines()
                if "real-time set-up refused" in line]
    if warnings:
        rig.check(len(warnings) == 1, f"the plant may not run at SCHED_FIFO and says so once: "
                                      f"{warnings[0]}")
        loop = 0
    else:
        rig.check(len(plant) >= 3 and all(policy == 1 for policy, _, _ in plant),
                  f"every thread of the plant (main, LCM receive, heartbeat) at SCHED_FIFO: "
                  f"{plant}")
        loop = min(prio for _, prio, _ in plant)
    logger = thread_priorities(procs["logger"].proc.pid)
    rig.check(all((policy == 1 and prio < loop) or (policy == 0 and nice >= 0)
                  for policy, prio, nice in logger),
              f"the logger runs below the loop (SCHED_FIFO {loop}): {logger}")
    tuner = thread_priorities(procs["tuner"].proc.pid)
    rig.check(all((policy == 1 and prio < loop) or (policy == 0 and nice >= 0)
                  for policy, prio, nice in tuner),
              f"the tuner runs below the loop (SCHED_FIFO {loop}): {tuner}")


def run_session(work, config, tasks):
    """Runs the session; returns (summary, procs) with the rig already stopped (all exit 0)."""
    expected = rig.inprocess_thetas(config)
    procs = rig.start_rig(work, config)
    controller = rig.start(work, "ffrig-controller", "--config", config)
    code = controller.wait(30 + 10 * tasks)
    if code != 0:
        controller.dump()
    rig.check(code == 0, "the realtime session ran and the controller exited 0")
    check_priorities(procs)
    rig.stop_all(procs)  # fails unless plant, logger and tuner exit 0 on SIGTERM
    got = rig.summary(work)
    rig.check(got["complete"] and got["clock"] == "realtime", "the session is complete, realtime")
    rig.check(len(got["tasks"]) == tasks, f"{tasks} tasks ran")
    rig.check_thetas_equal(got, expected)
    out = controller.out()
    for t in got["tasks"]:
        j = t["task"]
        rig.check(t["samples_closed"] == N and t["usable"] and t["status"] == 0,
                  f"task {j}: {N} samples, complete, usable (late ticks: {t['overruns']})")
        rig.check(t["loop_allocations"] == 0, f"task {j}: no heap allocation in the loop")
        # Paced: a lockstep run takes a fraction of N Ts. Catching up, never re-anchored: the
        # task ends at most the largest lag after N Ts.
        behind = t["behind_max_us"] / 1e6
        rig.check((N - 1) * TS <= t["duration_s"] <= N * TS + behind + 0.05,
                  f"task {j}: {t['duration_s']:.3f} s within [(N-1) Ts, N Ts + {behind:.4f} s "
                  "largest lag + 50 ms]")
        rig.check((t["overruns"] == 0) == (t["behind_max_us"] == 0),
                  f"task {j}: late ticks {t['overruns']} and largest lag {t['behind_max_us']} us "
                  "agree")
        rig.check(0 < t["latency_p50_us"] <= t["latency_p99_us"] <= t["latency_p999_us"]
                  <= t["latency_max_us"],
                  f"task {j}: u->y p50 {t['latency_p50_us']} <= p99 {t['latency_p99_us']} <= "
                  f"p99.9 {t['latency_p999_us']} <= max {t['latency_max_us']} us")
        logged = logged_late(work, j)
        rig.check(logged["servo_samples"] == N and logged["late"] == t["overruns"],
                  f"task {j}: the log holds {logged['servo_samples']} servo samples, "
                  f"{logged['late']} marked late == {t['overruns']} late ticks in TASK_END")
        rig.check(f"task {j} done" in out and f"late ticks {t['overruns']} " in out,
                  f"task {j}: the controller printed its late ticks ({t['overruns']})")
    return got, procs


def check_injected_late(work, got, stall_at, stall_ms):
    """The late samples a plant stall must cause, each found marked late in the log, in every
    task. A stall of S ms at k delays y(k) by more than S, and every later y comes after it: y(k+j)
    arrives after t0 + k Ts + S, so it is late (after tick k+j+1 was due) for every j with
    (j + 1) Ts <= S. Those floor(S / Ts) samples are late whatever the machine's load; later ones
    may be late too (catching up takes time), and so may others on a loaded machine: they are
    counted like any other, but only the forced ones are asserted. Returns the late ticks per task
    that no stall forced."""
    forced_per_stall = int(stall_ms * 1e-3 / TS + 1e-9)
    rig.check(forced_per_stall >= 1, f"a stall of {stall_ms} ms forces a late sample at Ts = {TS}")
    unforced = []
    for t in got["tasks"]:
        j = t["task"]
        late_k = logged_late(work, j)["late_k"]
        late = set(late_k)
        rig.check(len(late) == len(late_k) == t["overruns"],
                  f"task {j}: {len(late_k)} samples marked late, each once, == {t['overruns']} "
                  "late ticks in TASK_END")
        forced = set()
        for k in stall_at:
            want = set(range(k, k + forced_per_stall))
            missing = sorted(want - late)
            rig.check(not missing, f"task {j}: the stall at k = {k} ({stall_ms} ms) makes samples "
                                   f"{k}..{k + forced_per_stall - 1} late; not marked: {missing}")
            forced |= want
        unforced.append(len(late - forced))
        rig.check(t["behind_max_us"] > (forced_per_stall - 1) * TS * 1e6,
                  f"task {j}: largest lag {t['behind_max_us']:.0f} us > {forced_per_stall - 1} Ts "
                  "(the stall)")
    return unforced


def cut_task_file(work, task):
    """A copy of a logged task file cut in half (a task that ends mid-way)."""
    src = os.path.join(work.file("log"), f"task_{task:04d}.lcmlog")
    cut = work.file("cut.lcmlog")
    with open(src, "rb") as f:
        data = f.read()
    with open(cut, "wb") as f:
        f.write(data[: len(data) // 2])
    return cut
