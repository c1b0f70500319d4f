"""`scripts/rig spy` on a running rig: lcm-spy itself (its window under Xvfb, its decoder, the
ffrig types jar) lists every FFRIG_ channel with its ffrig_lcm type, and a picture of its window
is saved. The check can fail: a channel whose messages are no ffrig type makes it exit 1."""
import os
import struct
import subprocess

import lab
import rig

netns = lab.netns_name("spy")
work = rig.Workdir("rig-spy")
env = lab.env()
env.pop("DISPLAY", None)
session = work.file("session")
p = lab.run_rig(env, "up", "--no-build", "--tasks", 40, "--netns", netns, "--session", session)
rig.check(p.returncode == 0, f"scripts/rig up ({p.stdout} {p.stderr})")
expected = {
    "FFRIG_PLANT_U": "plant_input_t", "FFRIG_PLANT_Y": "plant_output_t",
    "FFRIG_SERVO": "servo_sample_t", "FFRIG_TASK_START": "task_start_t",
    "FFRIG_TASK_END": "task_end_t", "FFRIG_THETA": "theta_update_t",
    "FFRIG_THETA_DECISION": "theta_decision_t", "FFRIG_TASK_FILE": "task_file_t",
    "FFRIG_HEARTBEAT_PLANT": "heartbeat_t", "FFRIG_HEARTBEAT_CONTROLLER": "heartbeat_t",
    "FFRIG_HEARTBEAT_LOGGER": "heartbeat_t", "FFRIG_HEARTBEAT_TUNER": "heartbeat_t"}
try:
    picture = work.file("spy.png")
    p = lab.run_rig(env, "spy", "--netns", netns, "--check", 5, "--screenshot", picture)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, "spy --check: every FFRIG_ channel decoded")
    listed = {l.split()[0]: l.split()[1] for l in p.stdout.splitlines()
              if l.startswith("FFRIG_")}
    for channel, type_name in expected.items():
        rig.check(listed.get(channel) == "ffrig_lcm." + type_name,
                  f"lcm-spy decodes {channel} as ffrig_lcm.{type_name}")
    w, h, rows = lab.png_info(picture)
    rig.check(w >= 600 and h >= 400 and rows >= 40,
              f"the spy window picture has its table drawn ({w}x{h}, {rows} distinct rows)")

    # Messages no type decodes, on an FFRIG_ channel: spy lists it undecoded and the check fails.
    junk = work.file("junk.lcmlog")
    with open(junk, "wb") as f:
        for i in range(20):
            data = bytes((i * 7 + j) % 256 for j in range(24))
            f.write(struct.pack(">IqqII", 0xEDA1DA01, i, 1_000_000 + i * 100_000, 10, len(data)))
            f.write(b"FFRIG_JUNK" + data)
    # Played over and over until spy is done: its JVM may take seconds to start on a busy machine.
    spy = subprocess.Popen(lab.rig_cmd("spy", "--netns", netns, "--check", 3),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    while spy.poll() is None:
        lab.run_rig(env, "replay", junk, "--all-channels", "--as-is", "--speed", 8, "--netns", netns)
    p = subprocess.CompletedProcess(spy.args, spy.returncode, *spy.communicate())
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 1 and "FFRIG_JUNK ?" in p.stdout,
              "spy --check fails on a channel it cannot decode (FFRIG_JUNK ?)")
finally:
    down = lab.run_rig(env, "down", "--netns", netns)
    print(down.stdout + down.stderr)
lab.check_clean(netns, session)
print("PASS")
