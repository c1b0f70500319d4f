"""The realtime clock (Ts = 0.5 ms on CLOCK_MONOTONIC) with the full rig gives the in-process
engine's theta sequence bit for bit (and so lockstep's): late ticks are waited for and only
counted; the counts the controller reports are those logged. Late samples on purpose: the plant
stalls 5 ms at k = 1500 of every task, which forces samples 1500..1509 late (each must be found
marked late, by its k), and the session still converges to the in-process theta sequence. A
tuner daemon that refused a task still exits 0 on SIGTERM."""
import rig
import realtime_common as rt

tasks = 3
stall_at, stall_ms = [1500], 5.0
work = rig.Workdir("realtime")
config = rig.rig_config(work, tasks=tasks, controller="""
clock = "realtime"
theta_timeout = 20.0
""", extra=f"""
[tuner]
live_idle_timeout = 0.3

[plant_sim]
stall_at = {stall_at}
stall_ms = {stall_ms}
""")
got, _ = rt.run_session(work, config, tasks)
unforced = rt.check_injected_late(work, got, stall_at, stall_ms)
print(f"late ticks no stall forced, per task: {unforced}")

# The daemon's exit code: a live tuner fed a task cut off mid-way refuses it, and still exits 0
# on SIGTERM (a code for refused tasks belongs to --log and --once).
live = rig.start(work, "ffrig-tuner", "--config", config, "--live")
live.wait_for("live on", 5, stream="err")
p = rig.run(["lcm-logplayer", "--speed=4", rt.cut_task_file(work, 1)], timeout=30)
rig.check(p.returncode == 0, "lcm-logplayer played the cut task file")
live.wait_for("refused", 5, stream="err")
rig.check("task 1" in live.err(), "the live tuner refused task 1, naming it")
rig.check(live.stop() == 0, "after a refusal, the tuner daemon exits 0 on SIGTERM")
print("PASS")
