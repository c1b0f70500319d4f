"""`ffrig-export --mcap`: a real session (scripts/rig demo, 3 tasks, its own namespace) exported
as MCAP and read back by an independent reader, Foxglove's @mcap/core (tests/mcap, installed by
scripts/setup.sh with npm ci): indexed and streamed with every CRC checked, every topic's
message count equal to the session's (session.json's tasks, updates, decisions and samples; the
heartbeats counted in session.lcmlog by this test's own reading of the LCM log format), every
message valid against its channel's JSON Schema (ajv), theta and its 95 % interval bit for bit
(the report's, and its hex), servo samples as servo.csv has them; a session whose tasks the tuner
refused shows them as refusals and foxglove.Log warnings. Then the refusals: a truncated
task file or session.lcmlog is named, the export exits 1, and nothing is left half-written (an
earlier export at the same path is untouched, no .partial file)."""
import json
import os
import shutil
import struct
import subprocess

import lab
import rig

CHECK_DIR = os.path.join(lab.SOURCE, "tests", "mcap")
EXPORT = os.path.join(rig.BIN, "ffrig-export")
if not os.path.isdir(os.path.join(CHECK_DIR, "node_modules", "@mcap", "core")):
    rig.fail(f"{CHECK_DIR}/node_modules has no @mcap/core: run scripts/setup.sh (npm ci there)")

tasks = 3
env, work, netns, session, _ = lab.run_demo("mcap", tasks)
lab.check_clean(netns, session)
with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)


def export(folder, out):
    return subprocess.run([EXPORT, "--mcap", folder, "-o", out], capture_output=True, text=True,
                          env=env, timeout=60)


def read_back(path):
    r = subprocess.run(["node", os.path.join(CHECK_DIR, "check_mcap.mjs"), path],
                       capture_output=True, text=True, cwd=CHECK_DIR, timeout=120)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        rig.fail(f"@mcap/core could not read {path} (exit {r.returncode})")
    return json.loads(r.stdout)


def lcm_channels(path):
    """Every event's channel in an LCM log (the format: sync word, eventnum, timestamp, channel
    and data lengths, big-endian, then the channel and the data)."""
    with open(path, "rb") as f:
        data = f.read()
    channels, at = [], 0
    while at < len(data):
        sync, _, _, clen, dlen = struct.unpack_from(">IqqII", data, at)
        if sync != 0xEDA1DA01:
            rig.fail(f"{path}: no LCM event at offset {at}")
        channels.append(data[at + 28:at + 28 + clen].decode())
        at += 28 + clen + dlen
    return channels


mcap = work.file("session.mcap")
p = export(session, mcap)
print(p.stdout + p.stderr)
rig.check(p.returncode == 0 and "-> " + mcap in p.stdout,
          f"ffrig-export --mcap exits 0 ({p.returncode})")
rig.check(not os.path.exists(mcap + ".partial"), "no .partial file is left")
got = read_back(mcap)
print({k: got[k] for k in ["counts", "chunks", "compression", "bytes", "validated"]})

heartbeats = sum(c.startswith("FFRIG_HEARTBEAT_") for c in lcm_channels(
    os.path.join(session, "session.lcmlog")))
expected = {
    "/ffrig/theta": sum(t.get("update") is not None for t in report["tasks"]),
    "/ffrig/decision": sum(len(t["decisions"]) for t in report["tasks"]),
    "/ffrig/refusal": sum(t.get("refusal") is not None for t in report["tasks"]),
    "/ffrig/task": sum(t.get("status") is not None for t in report["tasks"]),
    "/ffrig/servo": sum(t["samples"] for t in report["tasks"]),
    "/ffrig/heartbeat": heartbeats,
}
# foxglove.Log lines: each decision, each refusal, each task the controller marked unusable.
expected["/ffrig/log"] = (expected["/ffrig/decision"] + expected["/ffrig/refusal"]
                          + sum(t.get("usable") is False for t in report["tasks"]))
rig.check(expected["/ffrig/servo"] == tasks * 6000 and expected["/ffrig/theta"] == tasks
          and heartbeats > 0, f"the session has what it should ({expected})")
rig.check(got["counts"] == expected, f"every topic's count is the session's ({got['counts']})")
rig.check(got["stream_counts"] == expected, f"and so streamed ({got['stream_counts']})")
rig.check(got["statistics"] == expected, f"and in the statistics record ({got['statistics']})")
rig.check(all(e[0] == "json" and e[2] == "jsonschema" and e[1].startswith(("ffrig.", "foxglove."))
              for e in got["encodings"].values())
          and got["encodings"]["/ffrig/log"][1] == "foxglove.Log",
          f"JSON messages with JSON Schemas ({got['encodings']})")
rig.check(got["compression"] == ["zstd"] and got["chunks"] > tasks,
          f"zstd chunks ({got['chunks']}, {got['compression']})")
rig.check(got["validated"] == sum(expected.values()) and not got["schema_errors"],
          f"every message ({got['validated']}) valid against its schema ({got['schema_errors']})")
rig.check(got["data_crc_ok"] and got["publish_is_log_time"], "the data section's CRC holds")

# theta bit for bit: the first update (theta_next and its 95 % interval) as session.json has it,
# the last decision's theta as the report's final theta in hex; printed with 17 digits.
first = json.loads(got["first"]["/ffrig/theta"])
update = report["tasks"][0]["update"]
ci = [list(pair) for pair in zip(first["ci95_low"], first["ci95_high"])]
print("theta_next of task 0:", " ".join(f"{v:.17g}" for v in first["theta_next"]))
rig.check(first["task"] == 0 and first["theta_next"] == update["theta_next"]
          and ci == update["ci95"]
          and first["std"] == update["std"] and first["names"] == report["theta_names"],
          f"task 0's update bit for bit ({first['theta_next']}, {ci})")
last = json.loads(got["last"]["/ffrig/decision"])
final = [float.fromhex(h) for h in report["final_theta_hex"].split()]
rig.check(last["accepted"] and last["theta"] == final,
          f"the last decision's theta is the final theta's bits ({last['theta']}, {final})")
with open(os.path.join(session, "servo.csv")) as f:
    rows = f.read().splitlines()
for end, row in [("first", rows[1]), ("last", rows[-1])]:  # task,k,t,r,y,e,u,u_ff,u_fb
    servo = json.loads(got[end]["/ffrig/servo"])
    cells = row.split(",")
    rig.check([servo["task"], servo["k"]] == [int(v) for v in cells[:2]] and
              [servo[k] for k in ["r", "y", "e", "u", "u_ff", "u_fb"]]
              == [float(v) for v in cells[3:9]],
              f"the {end} servo sample as servo.csv has it ({servo})")

line = json.loads(got["last"]["/ffrig/log"])
applied = f"after task {tasks - 1}: the update of task {tasks - 1} applied"
rig.check(line["level"] == 2 and applied in line["message"] and line["name"] == "ffrig-controller",
          f"the last log line says the last update was applied ({line})")

# A session in which the tuner refuses every task: its refusals and the kept theta as warnings.
refused = work.file("refused")
p = lab.run_rig(env, "demo", "--no-build", "--tasks", 2, "--netns", netns, "--session", refused,
                "--set", "tuning.max_condition_number=1.0", "--set", "controller.theta_timeout=2.0",
                timeout=150)
rig.check(p.returncode == 1, f"the refused session ran and tuned nothing ({p.returncode})")
lab.check_clean(netns, refused)
p = export(refused, work.file("refused.mcap"))
rig.check(p.returncode == 0, f"a session that tuned nothing exports too ({p.stderr.strip()})")
bad = read_back(work.file("refused.mcap"))
rig.check(bad["counts"]["/ffrig/refusal"] == 2 and bad["counts"]["/ffrig/theta"] == 0
          and bad["counts"]["/ffrig/log"] == 4 and not bad["schema_errors"],
          f"two refusals, no update, four log lines ({bad['counts']})")
line = json.loads(bad["first"]["/ffrig/log"])
rig.check(line["level"] == 3 and "refused by the tuner" in line["message"],
          f"the first log line is the refusal, a warning ({line['message'][:80]})")

p = subprocess.run([EXPORT, "--mcap", session, "--format", "c"], capture_output=True, text=True)
rig.check(p.returncode != 0 and "--mcap excludes --format" in p.stderr,
          f"--mcap with a theta format is a bad command line ({p.stderr.strip()})")

# Refusals, each named; nothing half-written: the good file at the same path stays as it was.
with open(mcap, "rb") as f:
    good = f.read()
for name, cut in [("task_0001.lcmlog", 100), ("session.lcmlog", 7)]:
    broken = work.file(f"broken-{name}")
    shutil.copytree(session, broken)
    path = os.path.join(broken, name)
    os.truncate(path, os.path.getsize(path) - cut)
    p = export(broken, mcap)
    print(p.stderr)
    rig.check(p.returncode == 1 and path in p.stderr and "truncated" in p.stderr.lower(),
              f"{name} cut by {cut} bytes: refused, naming the file "
              f"({p.returncode}: {p.stderr.strip()})")
    with open(mcap, "rb") as f:
        rig.check(f.read() == good, "the earlier export is untouched")
    rig.check(not os.path.exists(mcap + ".partial"), "no .partial file is left")
print("PASS")
