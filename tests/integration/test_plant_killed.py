"""Killing the plant mid-task makes the controller stop that task and say so within a second; no
theta is computed from that task; the controller waits (never hangs) and goes on when the plant
is back."""
import json
import os
import time

import rig

work = rig.Workdir("plant-killed")
config = rig.rig_config(work, tasks=3, samples=6000, lcm="heartbeat_period = 0.1")
# The plant kills itself mid-task 1, before it answers u(KILL_K) (kill_point.hpp): a chosen
# sample, not a moment after a sleep.
KILL_K = 3000
procs = {
    "plant": rig.start(work, "ffrig-plant", "--config", config, env=rig.kill_at(1, KILL_K)),
    "logger": rig.start(work, "ffrig-logger", "--config", config),
    "tuner": rig.start(work, "ffrig-tuner", "--config", config, "--watch"),
}
controller = rig.start(work, "ffrig-controller", "--config", config)
rig.wait_killed(procs["plant"], 60)
t_kill = time.monotonic()
rig.check("theta from task 0 applied" in controller.out(), "task 0 ran and was tuned first")
controller.wait_for("task 1 STOPPED", 3)
elapsed = time.monotonic() - t_kill
rig.check(elapsed < 1.0,
          f"the controller stopped task 1 {elapsed:.2f} s after the plant died (< 1 s)")
rig.check(f"task 1 stopped at sample {KILL_K}: no y(k) from the plant on FFRIG_PLANT_Y"
          in controller.err(),
          "and said where and why, naming the sample and the channel")
controller.wait_for("waiting for the plant to come back", 2, stream="err")

procs["tuner"].wait_for("marked it unusable", 5, stream="err")
rig.check(controller.proc.poll() is None,
          "the controller waits for the plant instead of exiting or hanging")
rig.check("task 1: the controller marked it unusable" in procs["tuner"].err(),
          "the tuner refused task 1, naming it")
rig.check(all(u["task"] != 1 for u in rig.json_lines(procs["tuner"].out())),
          "no theta computed from task 1")

procs["plant"] = rig.start(work, "ffrig-plant", "--config", config)
rig.check(controller.wait(30) == 0, "with the plant back, the session went on to its end")
rig.stop_all(procs)
s = rig.summary(work)
rig.check([t["status"] for t in s["tasks"]] == [0, 1, 0],
          "task 1 stopped (status 1), tasks 0 and 2 complete")
rig.check(s["tasks"][2]["theta"] == s["tasks"][1]["theta"],
          "task 2 ran with the theta of task 1 (no update from it)")
with open(os.path.join(work.file("log"), "index.json")) as f:
    index = json.load(f)
t1 = [t for t in index["tasks"] if t["task"] == 1][0]
rig.check(not t1["usable"] and t1["missing"] > 0,
          f"the logger's index marks task 1 unusable with {t1['missing']} samples missing")
print("PASS")
