"""The multi-axis plant's fault points (issue 26), the one-axis plant's keys per axis: in one
session of the H-drive (examples/gantry), [plant_sim] fault_axes = ["y"] and fault_tasks = [1]
make the plant lose axis y's first u(LOSE_U), delay its answer to u(STALL) by STALL_MS and lose
its y(LOSE_Y), in task 1 only. The rig must:
- inject each fault once, where it was asked for, and nowhere else (the plant names each on
  stderr: axis, task, k); never see a u out of order (nothing ignored);
- repair them as the one-axis rig does: y's controller re-sends u(k) (>= 2 re-sends in task 1:
  the lost u, the lost y), its u->y latency in task 1 shows the stall; with the realtime clock
  the samples the stall forces late are marked late in y's task file;
- give ffrig-session's theta sequence and stop-rule verdict bit for bit, every task file of every
  axis complete.
A fault_axes entry that names no axis is refused by ffrig-plant, naming it and the axes.
    tests/integration/test_mimo_plant_faults.py lockstep|realtime"""
import json
import os
import re
import sys

import mimo_session
import rig

clock = sys.argv[1] if len(sys.argv) > 1 else "lockstep"
TASKS = 3
FAULT_TASK = 1
LOSE_U, STALL, LOSE_Y = 700, 1500, 2200
STALL_MS = 20.0
TS = 5e-4  # examples/gantry/gantry.toml's Ts
PLANT_SIM = f"""
[plant_sim]
fault_axes = ["y"]
fault_tasks = [{FAULT_TASK}]
lose_u_at = [{LOSE_U}]
stall_at = [{STALL}]
stall_ms = {STALL_MS}
lose_y_at = [{LOSE_Y}]
"""
work = rig.Workdir("mimo-plant-faults-" + clock)
config, axes = mimo_session.stage_config(
    work, "examples/gantry/gantry.toml", TASKS, clock,
    controller="resend_after = 0.004", extra=PLANT_SIM)
rig.check(axes == ["x", "y"], f"the H-drive's axes {axes}")
# The reference: ffrig-session on the same config (no bus: the fault keys change nothing there).
expected = mimo_session.session_record(work, config)

# ---- a fault_axes entry naming no axis: refused, named, the axes listed
bad = work.config(open(config).read().replace('fault_axes = ["y"]', 'fault_axes = ["z"]'),
                  name="bad_axes.toml")
r = rig.run([os.path.join(rig.BIN, "ffrig-plant"), "--config", bad], timeout=30)
rig.check(r.returncode != 0 and '[plant_sim] fault_axes: "z" is not an axis of this stage '
          "(its axes: x, y)" in r.stderr,
          f"ffrig-plant refused fault_axes = [\"z\"] (exit {r.returncode}): {r.stderr.strip()}")

procs = mimo_session.start_stage(work, config, axes)
controllers = {a: mimo_session.start_controller(work, config, a) for a in axes}
summaries = mimo_session.finish(work, procs, controllers, TASKS)

# ---- each fault injected once, where asked, on y in task 1 only
plant_err = procs["plant"].err()
injected = re.findall(r"^ffrig-plant: axis (\w+): fault injected at task (\d+), k = (\d+): .* "
                      r"\(\[plant_sim\] (\w+)\)$", plant_err, re.M)
want = sorted([("y", str(FAULT_TASK), str(LOSE_U), "lose_u_at"),
               ("y", str(FAULT_TASK), str(STALL), "stall_at"),
               ("y", str(FAULT_TASK), str(LOSE_Y), "lose_y_at")])
rig.check(sorted(injected) == want, f"the plant injected {sorted(injected)}, asked {want}")
rig.check("ignored" not in plant_err,
          f"the plant never saw a u out of order: {plant_err[-600:]}")

# ---- the rig's repair: y re-sends, its latency shows the stall; late samples marked (realtime)
y_task = summaries["y"]["tasks"][FAULT_TASK]
rig.check(y_task["resends"] >= 2,
          f"axis y task {FAULT_TASK}: {y_task['resends']} re-sends >= 2 (its lost u and y)")
rig.check(y_task["latency_max_us"] >= STALL_MS * 1000,
          f"axis y task {FAULT_TASK}: u->y max {y_task['latency_max_us']:.0f} us shows the "
          f"{STALL_MS} ms stall")
indexes = {}
for a in axes:
    with open(os.path.join(work.file("log"), a, "index.json")) as f:
        indexes[a] = json.load(f)
if clock == "realtime":
    # A stall of S ms at k delays y(k) by more than S and every later y after it: samples
    # k .. k + floor(S / Ts) - 1 are late whatever the load (realtime_common.check_injected_late).
    forced = set(range(STALL, STALL + int(STALL_MS * 1e-3 / TS + 1e-9)))
    path = os.path.join(work.file("log"), "y", f"task_{FAULT_TASK:04d}.lcmlog")
    r = rig.run([os.path.join(rig.TEST_BIN, "servo_late_count"), path])
    rig.check(r.returncode == 0, f"y's task file reads ({r.stderr.strip()})")
    late = set(json.loads(r.stdout)["late_k"])
    rig.check(forced <= late, f"axis y task {FAULT_TASK}: the stall's samples "
                              f"{min(forced)}..{max(forced)} marked late; not: "
                              f"{sorted(forced - late)}")
    rig.check(len(late) == y_task["overruns"],
              f"axis y: {len(late)} samples marked late == {y_task['overruns']} late ticks")
for a in axes:
    print(f"axis {a}: {clock}, re-sends per task "
          f"{[t['resends'] for t in summaries[a]['tasks']]}, late ticks per task "
          f"{[t['overruns'] for t in summaries[a]['tasks']]}", flush=True)

# ---- the same session as without the faults
mimo_session.check_rig_equals_session(expected, summaries, indexes, TASKS)
report = mimo_session.check_verdict(work, config, expected, summaries)
print(f"mimo plant faults ({clock}): lose_u_at {LOSE_U}, stall_at {STALL} ({STALL_MS} ms), "
      f"lose_y_at {LOSE_Y} on y in task {FAULT_TASK}; session.json: {report['outcome']}",
      flush=True)
print("PASS")
