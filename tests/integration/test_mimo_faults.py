"""Faults and attacks on one axis of a multi-axis rig (issue 26), all in one session of the
H-drive (examples/gantry), each at a chosen point: on axis y's bus only,
- every 16th servo block (by its count, nftables `numgen inc`) is dropped: y's logger
  repairs the samples it missed from its controller (the repair protocol on y's bus);
- when y(50) of task 1 is seen, a genuine-key u(0) of task 0 (a late resend's shape): the plant
  must not restart under the running task; it names it and ignores it;
- after task 0 a theta without a trailer, after task 1 one behind a trailer with a forged tag
  (another key's) and a genuine theta replayed byte for byte: y's controller refuses each,
  naming the channel, its axis and its task; x's controller sees none of it;
- in task 2, forged answers of the plant on FFRIG_STAGE_Y (axis 0's bus, every axis's y(k) in
  one message) racing it, behind a genuine trailer with a forged tag: every axis's controller
  refuses them, naming the channel.
The session still gives ffrig-session's theta sequence and verdict bit for bit."""
import json
import os
import re

import mimo_session
import netfault
import rig

TASKS = 6
work = rig.Workdir("mimo-faults")
config, axes = mimo_session.stage_config(
    work, "examples/gantry/gantry.toml", TASKS,
    controller='no_theta = "repeat"\nresend_after = 0.003')
rig.check(axes == ["x", "y"], f"the H-drive's axes {axes}")
expected = mimo_session.session_record(work, config)

# Axis y's servo-block port: its bus (the URL at port + 4) plus the channel's offset.
r = rig.run([os.path.join(rig.BIN, "ffrig-status"), "--channels", "--json"])
rig.check(r.returncode == 0, f"ffrig-status --channels --json ran ({r.stderr.strip()})")
offset = {row["channel"]: row for row in json.loads(r.stdout)}["FFRIG_SERVO_BLK"]["port_offset"]
y_url = mimo_session.axis_url(1)
y_block_port = int(y_url.split(":")[2].split("?")[0]) + offset
netfault.add_rule("ffmimo", ["ip", "daddr", "224.0.0.0/4", "udp", "dport", str(y_block_port),
                             "numgen", "inc", "mod", "16", "0", "counter", "drop"])

procs = mimo_session.start_stage(work, config, axes)
# In order (the attacker runs one step after the other): the steps on a theta need a genuine
# theta sniffed first (task 0's, in by the end of task 1).
# Each: the step, the channel and the refusal expected, and the axes whose controllers refuse it.
ATTACKS = [("0:forged_theta", "FFRIG_THETA", "no authentication trailer", ["y"]),
           ("1:old_task_u0", None, None, []),
           ("1:fake_trailer_theta", "FFRIG_THETA", "the authentication tag does not match", ["y"]),
           ("1:replayed_theta", "FFRIG_THETA", "replayed or reordered", ["y"]),
           ("2:raced_stage_y", "FFRIG_STAGE_Y", "the authentication tag does not match",
            ["x", "y"])]
# Their refusals all differ (a line each at once), so the attacker sends each at the task end
# its step names (--gap-ms=0): a gap of its own would let a fast rig end the session first.
attacker = rig.Process(work, "rig_attacker", [
    os.path.join(rig.TEST_BIN, "rig_attacker"), "--gap-ms=0",
    "--stage=" + mimo_session.axis_url(0), y_url, work.path, work.key(),
    rig.SESSION_ID, "--"] + [a[0] for a in ATTACKS])
attacker.wait_ready(work.file("attacker.ready"), 10)
controllers = {a: mimo_session.start_controller(work, config, a) for a in axes}
summaries = mimo_session.finish(work, procs, controllers, TASKS)
code = attacker.wait(30)
print(attacker.out(), flush=True)
rig.check(code == 0, "the attacker ran every step")

# ---- the lost servo blocks: repaired on y from y's bus. x's logger may repair too: a loaded
# machine drops loopback datagrams of its own (a full receive buffer), and repair is the rig's
# answer to any loss; complete files and the theta bits below are what prove the repair.
dropped = netfault.matched_packets("ffmimo")
rig.check(dropped > 0, f"servo blocks of axis y were dropped ({dropped})")
repaired = {}
indexes = mimo_session.axis_indexes(work, axes)
for a in axes:
    index = indexes[a]
    rig.check(len(index["tasks"]) == TASKS and
              all(t["complete"] and t["missing"] == 0 for t in index["tasks"]),
              f"axis {a}: every task file complete")
    repaired[a] = sum(t.get("repaired", 0) for t in index["tasks"])
rig.check(repaired["y"] > 0,
          f"axis y's logger repaired {repaired['y']} samples (axis x's {repaired['x']})")

# ---- the older task's u(0): named by the plant, not restarted on. The attacker sends it in the
# first task >= 1 whose y(50) it sees (a loaded machine can make it lag the rig by a task or
# two), and says which task's u(0) it sent.
plant_err = procs["plant"].err()
sent_u0 = re.search(r"sent old_task_u0 task \d+: u\(0\) of task (\d+) signed", attacker.out())
rig.check(sent_u0 is not None, "the attacker said which task's u(0) it sent")
old_task = sent_u0.group(1) if sent_u0 else "?"
rig.check(f"axis y: ignored u(0) of task {old_task} (k = 0), older than the task the plant "
          "runs: not restarted" in plant_err,
          f"the plant named the older task's u(0): {plant_err[-600:]}")

# ---- the forged thetas: refused by y's controller, each named with channel, axis and task;
# the forged stage answers by every axis's controller
errs = {a: controllers[a].err() for a in axes}
for step, channel, reason, refusers in ATTACKS:
    for a in refusers:
        lines = [line for line in errs[a].splitlines()
                 if line.startswith(f"ffrig-controller --axis {a}: refused a message")
                 and f"on {channel}: {reason}" in line and " at task " in line]
        rig.check(lines, f"{step}: {a}'s controller named the refusal '{reason}' on {channel} "
                  "with its task")
        print(lines[0], flush=True)
rig.check(all("on FFRIG_STAGE_Y" in line for line in errs["x"].splitlines()
              if "refused a message" in line),
          "x's controller refused only the forged stage answers: it saw no other attack")

mimo_session.check_thetas(expected, summaries)
for a in axes:
    rig.check(all(d["accepted"] for t in summaries[a]["tasks"] for d in t.get("decisions", [])),
              f"axis {a}: no forged theta reached its guard")
report = mimo_session.check_verdict(work, config, expected, summaries)
print(f"mimo faults: {dropped} servo blocks of y dropped, {repaired['y']} samples repaired; "
      f"session.json: {report['outcome']}", flush=True)
print("PASS")
