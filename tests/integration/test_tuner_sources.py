"""The tuner's --log result on a logged task equals its --live result when that task is replayed
with lcm-logplayer, and equals the --watch theta the controller received."""
import os

import rig

work = rig.Workdir("tuner-sources")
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
for key in ["theta_prev", "theta_next", "delta", "std", "ci95", "cond"]:
    rig.check(log[key] == watch[key], f"--log {key} == --watch {key}")

# Replay the logged task into a live tuner (only the task's own channels, at 4x speed).
live = rig.start(work, "ffrig-tuner", "--config", config, "--live", "--once")
live.wait_for("live on", 5, stream="err")
player = rig.run(["lcm-logplayer", "--speed=4",
                  "--regexp=FFRIG_(TASK_START|SERVO_BLK|SERVO|TASK_END)",
                  task_file], timeout=30)
rig.check(player.returncode == 0, "lcm-logplayer played the task file")
rig.check(live.wait(15) == 0, "--live computed an update from the replay and exited 0")
replayed = rig.json_lines(live.out())[0]
for key in ["theta_prev", "theta_next", "delta", "std", "ci95", "cond", "samples"]:
    rig.check(replayed[key] == log[key], f"--live {key} == --log {key}")
print("PASS")
