"""Realtime mode runs Ts = 0.5 ms for a whole task on CLOCK_MONOTONIC and reports overrun counts
and u->y latency percentiles (checked for being reported, not for being zero)."""
import rig

work = rig.Workdir("realtime")
config = rig.rig_config(work, tasks=1, controller="""
clock = "realtime"
theta_timeout = 0.2
wait_for = ["plant"]
no_theta = "repeat"
""")
plant = rig.start(work, "ffrig-plant", "--config", config)
controller = rig.start(work, "ffrig-controller", "--config", config)
rig.check(controller.wait(30) == 0, "the realtime session of one task ran")
rig.check(plant.stop() == 0, "the plant shut down cleanly")
task = rig.summary(work)["tasks"][0]
print(task)
rig.check(task["samples_closed"] == 6000, "6000 samples closed at Ts = 0.5 ms")
rig.check(2.9 < task["duration_s"] < 3.3, f"the task took N Ts = 3 s of wall time ({task['duration_s']:.3f} s)")
rig.check(isinstance(task["overruns"], int) and task["overruns"] >= 0, f"overruns reported: {task['overruns']}")
rig.check(0 < task["latency_p50_us"] <= task["latency_p99_us"] <= task["latency_max_us"],
          f"latency reported: p50 {task['latency_p50_us']} us, p99 {task['latency_p99_us']} us")
rig.check(task["loop_allocations"] == 0, "no heap allocation in the realtime loop")
rig.check(task["usable"] == (task["overruns"] == 0), "a task with overruns is unusable for tuning")
rig.check("overruns" in controller.out(), "the controller prints the overruns")
print("PASS")
