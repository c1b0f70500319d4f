"""The tuner's --log result on a logged task equals its --live result when that task is replayed
with lcm-logplayer, and equals the --watch theta the controller received. With the argument
"rational": the same for a rational basis B/A (the two-mass stage of rational_stage.py), whose
denominator parameters start at 0 and move."""
import os
import sys

import rational_stage
import rig

rational = sys.argv[1:] == ["rational"]
work = rig.Workdir("tuner-sources-rational" if rational else "tuner-sources")
if rational:
    config = rig.rig_config(work, method="prop", tasks=2, tuning=rational_stage.TUNING,
                            extra=rational_stage.BASIS_PLANT + rational_stage.LIMITS)
else:
    config = rig.rig_config(work, method="prop", tasks=2)
procs = rig.start_rig(work, config)
controller = rig.start(work, "ffrig-controller", "--config", config)
rig.check(controller.wait(60) == 0, "a 2-task session ran")
rig.stop_all(procs)

task_file = os.path.join(work.file("log"), "task_0000.lcmlog")
watch = [u for u in rig.json_lines(procs["tuner"].out()) if u["task"] == 0]
rig.check(len(watch) == 1, "the --watch tuner broadcast one update for task 0")
watch = watch[0]
applied = rig.summary(work)["tasks"][1]["theta"]
rig.check(applied == watch["theta_next"],
          f"the controller ran task 1 with the --watch theta {applied}")

offline = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config, "--log", task_file])
rig.check(offline.returncode == 0, f"--log exits 0 ({offline.stderr.strip()})")
log = rig.json_lines(offline.stdout)[0]
for key in ["task", "method", "theta_prev", "theta_next", "delta", "std", "ci95", "cond",
            "samples"]:
    rig.check(key in log, f"--log JSON has '{key}'")
rig.check(log["samples"] == 6000 and log["method"] == "prop" and log["task"] == 0,
          "task 0, prop, N = 6000")
for key in ["theta_prev", "theta_next", "delta", "std", "ci95", "cond", "warnings"]:
    rig.check(log[key] == watch[key], f"--log {key} == --watch {key}")
if rational:
    rig.check(log["names"] == rational_stage.NAMES, f"the update names B's, then A's parameters "
                                                    f"({log['names']})")
    moved = [i for i, v in enumerate(log["theta_prev"]) if v == 0.0]
    rig.check(moved == [1, 2, 3, 4] and all(log["theta_next"][i] != 0.0 for i in moved),
              f"every parameter that started at 0 moved: {log['theta_next']}")

# Replay the logged task into a live tuner (only the task's own channels, at 4x speed).
live = rig.start(work, "ffrig-tuner", "--config", config, "--live", "--once")
live.wait_for("live on", 5, stream="err")
player = rig.run(["lcm-logplayer", "--speed=4",
                  "--regexp=FFRIG_(TASK_START|SERVO_BLK|SERVO|TASK_END)",
                  task_file], timeout=30)
rig.check(player.returncode == 0, "lcm-logplayer played the task file")
rig.check(live.wait(15) == 0, "--live computed an update from the replay and exited 0")
replayed = rig.json_lines(live.out())[0]
for key in ["theta_prev", "theta_next", "delta", "std", "ci95", "cond", "samples", "warnings"]:
    rig.check(replayed[key] == log[key], f"--live {key} == --log {key}")
print("PASS")
