"""A process of a multi-axis rig killed mid-session and restarted (issue 26), on the H-drive
(examples/gantry): `controller` kills axis y's controller, `plant` the plant, each at its kill
point (sample KILL_K of task 2, kill_point.hpp: a chosen point, not a moment a sleep lands on),
and starts it again. The stated outcome, asserted:
- tasks 0-2 ran with ffrig-session's theta, bit for bit; task 2 is cut off on both axes (the
  plant stands still without every axis's u(k); the axis left alone stops it as "plant silent")
  and no update comes from it: task 3 runs with task 2's theta;
- the session goes on and completes on both axes, every task id once on each axis (a restarted
  controller never reuses one; the plant, restarted, takes the next task at k = 0);
- every update after the restart is ffrig-tuner --log's on the axes' task files of its task
  (the offline estimator on the data as logged), bit for bit."""
import os
import sys

import mimo_session
import rig

case = sys.argv[1]
TASKS = 5
KILL_K = 1500
work = rig.Workdir("mimo-restart-" + case)
config, axes = mimo_session.stage_config(
    work, "examples/gantry/gantry.toml", TASKS, controller='no_theta = "repeat"')
expected = mimo_session.session_record(work, config)

kill = rig.kill_at(2, KILL_K)
procs = {"plant": rig.start(work, "ffrig-plant", "--config", config,
                            env=kill if case == "plant" else None),
         "tuner": rig.start(work, "ffrig-tuner", "--config", config, "--watch")}
for a in axes:
    procs["logger_" + a] = rig.Process(work, "logger_" + a, [
        os.path.join(rig.BIN, "ffrig-logger"), "--config", config, "--axis", a])
controllers = {a: mimo_session.start_controller(work, config, a,
                                                env=kill if case == "controller" and a == "y"
                                                else None) for a in axes}
if case == "controller":
    rig.wait_killed(controllers["y"], 120)
    controllers["y"] = mimo_session.start_controller(work, config, "y")
else:
    rig.wait_killed(procs["plant"], 120)
    procs["plant"] = rig.start(work, "ffrig-plant", "--config", config)
summaries = mimo_session.finish(work, procs, controllers, TASKS)


def task(a, j):
    return next(t for t in summaries[a]["tasks"] if t["task"] == j)


for a in axes:
    ids = [t["task"] for t in summaries[a]["tasks"]]
    rig.check(ids == list(range(TASKS)), f"axis {a}: tasks 0..{TASKS - 1}, each once ({ids})")
order = mimo_session.stacked_order(expected)
for j in range(3):
    got = [task(a, j)["theta"][i] for a, i in order]
    rig.check(got == expected["tasks"][j]["theta"],
              f"task {j}: theta {got} == ffrig-session's {expected['tasks'][j]['theta']}")
for a in axes:
    rig.check(not task(a, 2).get("usable", False), f"axis {a}: task 2 cut off, not usable")
    rig.check(task(a, 3)["theta"] == task(a, 2)["theta"],
              f"axis {a}: task 3 ran with task 2's theta (no update from a cut task)")
for j in range(3, TASKS - 1):
    name = f"task_{j:04d}.lcmlog"
    p = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config, "--log",
                 os.path.join(work.file("log"), axes[0], name)])
    rig.check(p.returncode == 0, f"task {j}: ffrig-tuner --log ({p.stderr.strip()})")
    for row in rig.json_lines(p.stdout)[-1]["axes"]:
        got = task(row["name"], j + 1)["theta"]
        rig.check(got == row["theta_next"], f"task {j + 1} of axis {row['name']} ran theta {got}, "
                  f"the offline update of task {j} {row['theta_next']}")
print(f"mimo restart {case}: tasks {list(range(TASKS))} on both axes, task 2 cut off, "
      f"tasks 0-2 ffrig-session's, the later updates the offline tuner's")
print("PASS")
