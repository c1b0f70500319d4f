"""`scripts/rig spy` on a running rig: lcm-spy itself (its window under Xvfb, its decoder, the
ffrig types jar) lists every FFRIG_ channel with its ffrig_lcm type, and a picture of its window
is saved. The check can fail: a channel whose messages are no ffrig type makes it exit 1."""
import json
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
# A session that outlasts every check below whatever the machine's speed (it ends at `rig down`):
# 120 tasks of 6000 samples, which it had, were over in 30 s on a fast rig before the last check
# looked at FFRIG_SERVO_BLK. Tasks of 2000 samples keep the folder small (0.4 MB a task).
p = lab.run_rig(env, "up", "--no-build", "--tasks", 100000, "--set", "rig.samples=2000",
                "--netns", netns, "--session", session)
rig.check(p.returncode == 0, f"scripts/rig up ({p.stdout} {p.stderr})")
# `up` prints the loop's feedback checks before it starts the processes, as `demo` does.
rig.check("max|S|" in p.stdout and "phase margin" in p.stdout,
          f"scripts/rig up prints the feedback checks ({p.stdout})")
# What spy must decode, channel by channel: the rig's channel table, as the program prints it.
table = rig.run([os.path.join(rig.BIN, "ffrig-status"), "--channels", "--json"])
rig.check(table.returncode == 0, f"ffrig-status --channels --json ({table.stderr})")
expected = {row["channel"]: row["type"] for row in json.loads(table.stdout)}
rig.check(len(expected) >= 14, f"the channel table lists the rig's channels ({len(expected)})")
# The per-sample channels travel on ports of their own: spy sees each with --channel NAME.
own_port = {row["channel"] for row in json.loads(table.stdout) if row["port_offset"] > 0}
rig.check(own_port == {"FFRIG_PLANT_U", "FFRIG_PLANT_Y", "FFRIG_STAGE_Y", "FFRIG_SERVO_BLK"},
          f"u, y and the servo samples have ports of their own ({sorted(own_port)})")
# A multi-axis plant's answers (FFRIG_STAGE_Y, on the y port): a one-axis rig never sends them.
multi_axis_only = {"FFRIG_STAGE_Y"}
try:
    picture = work.file("spy.png")
    # 12 s: a loaded machine's lcm-spy (Java) drops datagrams in per-sample bursts, and a task's
    # end comes right after one; over 12 s it sees several task ends (about one a second).
    p = lab.run_rig(env, "spy", "--netns", netns, "--check", 12, "--screenshot", picture)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, "spy --check: every FFRIG_ channel decoded")
    listed = {line.split()[0]: line.split()[1] for line in p.stdout.splitlines()
              if line.startswith("FFRIG_")}
    # A healthy session carries every channel but the fault-only ones (no refusal, no repair)
    # and the session end, which comes only at `rig down` (spy looks while the tasks run: 12 s
    # here, then 3 s for each per-sample channel on its own port).
    fault_only = {"FFRIG_TUNER_REFUSAL", "FFRIG_REPAIR_REQUEST", "FFRIG_SESSION_END"}
    for channel, type_name in expected.items():
        if channel in own_port or (channel in fault_only and channel not in listed):
            continue
        rig.check(listed.get(channel) == "ffrig_lcm." + type_name,
                  f"lcm-spy decodes {channel} as ffrig_lcm.{type_name}")
    for channel in listed:
        rig.check(channel in expected and channel not in own_port,
                  f"{channel} is in the rig's channel table, on the control bus")
    for channel in sorted(own_port - multi_axis_only):
        p = lab.run_rig(env, "spy", "--netns", netns, "--check", 3, "--channel", channel)
        print(p.stdout + p.stderr)
        on_port = {line.split()[0]: line.split()[1] for line in p.stdout.splitlines()
                   if line.startswith("FFRIG_")}
        rig.check(p.returncode == 0 and on_port == {channel: "ffrig_lcm." + expected[channel]},
                  f"spy --channel {channel}: only {channel} on its port, decoded as "
                  f"ffrig_lcm.{expected[channel]} ({on_port})")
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
        lab.run_rig(env, "replay", junk, "--all-channels", "--as-is", "--speed", 8,
                    "--netns", netns)
    p = subprocess.CompletedProcess(spy.args, spy.returncode, *spy.communicate())
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 1 and "FFRIG_JUNK ?" in p.stdout,
              "spy --check fails on a channel it cannot decode (FFRIG_JUNK ?)")
finally:
    down = lab.run_rig(env, "down", "--netns", netns)
    print(down.stdout + down.stderr)
lab.check_clean(netns, session)
print("PASS")
