"""The attack suite: an attacker on the bus of a live, authenticated session (rig_attacker.cpp)
sniffs it and sends forged, tampered, replayed and foreign-session messages at the moments they
would do harm. Asserts that
- the theta sequence the controller applies equals, bit for bit, the offline tuner's
  (`ffrig-tuner --log`) on the session's own task files, and the in-process engine's;
- no process crashes or hangs (the session completes, everything exits 0 on SIGTERM) and none
  grows beyond RSS_BOUND_MB (peak resident set, VmHWM);
- every attack is refused and named: on the stderr of each process it was aimed at and of the
  logger (which logs only authentic messages), and in their heartbeats (decode errors, last
  error), as logged in session.lcmlog.

Each attack is one entry of ATTACKS (the task after whose end it is sent, its name in
rig_attacker, and the refusal text expected per process); a new attack is one entry here and one
function in rig_attacker.cpp."""
import collections
import os
import re
import struct

import rig

Attack = collections.namedtuple("Attack", "task name named")
THETA, Y, FILE = "FFRIG_THETA", "FFRIG_PLANT_Y", "FFRIG_TASK_FILE"
NO_TRAILER = "no authentication trailer"
BAD_TAG = "the authentication tag does not match"
REPLAY = "replayed or reordered"
OTHER_SESSION = "it belongs to another session"
ATTACKS = [
    Attack(0, "forged_theta", {"controller": (THETA, NO_TRAILER)}),
    Attack(1, "tampered_theta", {"controller": (THETA, BAD_TAG)}),
    Attack(2, "replayed_theta", {"controller": (THETA, REPLAY)}),
    Attack(3, "fake_trailer_theta", {"controller": (THETA, BAD_TAG)}),
    Attack(4, "raced_y", {"controller": (Y, BAD_TAG)}),
    Attack(4, "forged_task_file", {"tuner": (FILE, NO_TRAILER)}),
    Attack(5, "replayed_task_file", {"tuner": (FILE, REPLAY)}),
    Attack(6, "other_session_theta", {"controller": (THETA, OTHER_SESSION)}),
]
REFUSALS = [sorted(a.named.items()) for a in ATTACKS]
KINDS = [REFUSALS.index(r) for r in REFUSALS]  # one number per refusal (process, channel, reason)
# Two refusals of one kind (the tampered and the fake-trailer theta) each need a line of their
# own, and a process names one refusal a second per channel and reason: each attack's kind is
# the refusal it provokes, and the attacker sends two of one kind 1.2 s apart, every other one at
# the task end it names. A task of 12000 samples takes 0.35-1 s (lockstep at 12,000-35,000
# samples/s), so the last attack comes by task 6 plus at most 1.2 s: 20 tasks leave a live
# controller for it on a fast machine.
TASKS = 20
SAMPLES = 12000
# Peak RSS of each process. A session of 30 x 12000 samples needs ~15-40 MB per process; the
# issue's attacks took the controller to 790 MB and the logger to 652 MB.
RSS_BOUND_MB = 150

work = rig.Workdir("attacks")
config = rig.rig_config(work, tasks=TASKS, samples=SAMPLES, controller="theta_timeout = 20.0")
STEPS = [f"{a.task}:{a.name}={kind}" for a, kind in zip(ATTACKS, KINDS)]
expected, procs, status, attacker, controller = rig.attacked_session(
    work, config, [work.key(), "0ddba11000000000", "--"] + STEPS)

# Peak RSS per process, sampled while they run (the controller exits by itself at the end).
peak_kb = collections.defaultdict(int)


def sample_rss():
    for name, p in procs.items():
        try:
            peak_kb[name] = max(peak_kb[name], rig.peak_rss_kb(p.proc.pid))
        except OSError:
            pass


sampler = rig.Sampler(sample_rss, 0.05)
code = controller.wait(90)
rig.check(attacker.wait(20) == 0, "the attacker ran every attack")
sampler.stop()
if code != 0:
    controller.dump()
rig.check(code == 0, "the controller completed the session under attack and exited 0")
del procs["controller"]
rig.check(status.wait(10) == 0, "ffrig-status followed the session to its end")
rig.stop_all(procs)
sent = attacker.out()
print(sent)
rig.check("SKIPPED" not in sent, "the attacker had sniffed what every attack needs")
for a in ATTACKS:
    # At or after its task: the attacker lags the rig (it waits before a second attack of a
    # kind).
    after = [int(t) for t in re.findall(rf"^sent {a.name} task (\d+):", sent, re.M)]
    rig.check(len(after) == 1 and after[0] >= a.task,
              f"attack {a.name} was sent once, after task {a.task} ({after})")
for name, kb in sorted(peak_kb.items()):
    rig.check(0 < kb < RSS_BOUND_MB * 1024, f"ffrig-{name}: peak RSS {kb / 1024:.1f} MB < "
              f"{RSS_BOUND_MB} MB")

# ---- the theta sequence: the controller's equals the offline tuner's, and the in-process one
got = rig.summary(work)
rig.check(got["complete"] and len(got["tasks"]) == TASKS, f"{TASKS} tasks ran to the end")
log_dir = work.file("log")
for t in got["tasks"][:-1]:
    j = t["task"]
    task_file = os.path.join(log_dir, f"task_{j:04d}.lcmlog")
    offline = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config,
                       "--log", task_file])
    rig.check(offline.returncode == 0, f"offline tuner on task {j} ({offline.stderr.strip()})")
    theta_next = rig.json_lines(offline.stdout)[0]["theta_next"]
    applied = [float.fromhex(h) for h in got["tasks"][j + 1]["theta_hex"].split()]
    rig.check(applied == theta_next, f"task {j + 1} ran with the offline tuner's theta "
              f"{theta_next} of task {j}, bit for bit")
for e, g in zip(expected["tasks"], got["tasks"]):
    rig.check(g["theta_hex"] == e["theta_hex"], f"task {e['task']}: theta == in-process")
rig.check(got["final_theta_hex"] == expected["final_theta_hex"], "final theta == in-process")
for t in got["tasks"]:
    rig.check(t["loop_allocations"] == 0 and t["usable"],
              f"task {t['task']}: usable, no allocation in the loop ({t['loop_allocations']})")
    rig.check(all(d["accepted"] for d in t.get("decisions", [])),
              f"task {t['task']}: no theta message reached the controller's checks but the tuner's")

# ---- every refusal named: stderr of each target (and the logger), and the heartbeats
errs = {name: p.err() for name, p in procs.items()}
errs["controller"] = controller.err()
wanted = collections.Counter()
for a in ATTACKS:
    for process, (channel, reason) in a.named.items():
        wanted[(process, channel, reason)] += 1
        if channel != Y:  # the logger does not receive y: it travels on a port of its own
            wanted[("logger", channel, reason)] += 1
for (process, channel, reason), n in sorted(wanted.items()):
    lines = [line for line in errs[process].splitlines()
             if f"ffrig-{process}: refused a message" in line
             and f"on {channel}: {reason}" in line]
    rig.check(len(lines) >= n, f"ffrig-{process} named {n} refusal(s) on {channel}: '{reason}' "
              f"({len(lines)} lines)")
rig.check("refused by authentication" in status.out() + status.err() or
          "ffrig-status: refused a message" in status.err(), "ffrig-status named refusals too")


def heartbeats(path):
    """The heartbeat_t events of an LCM log: (process, decode_errors, last_error)."""
    with open(path, "rb") as f:
        data = f.read()
    out, pos = [], 0
    while pos + 28 <= len(data):
        sync, _, _, clen, dlen = struct.unpack(">IqqII", data[pos:pos + 28])
        assert sync == 0xEDA1DA01, f"{path}: no LCM event at offset {pos}"
        channel = data[pos + 28:pos + 28 + clen].decode()
        body = data[pos + 28 + clen:pos + 28 + clen + dlen]
        pos += 28 + clen + dlen
        if not channel.startswith("FFRIG_HEARTBEAT_"):
            continue
        p = 16  # fingerprint, utime

        def string():
            nonlocal p
            (n,) = struct.unpack(">i", body[p:p + 4])
            s = body[p + 4:p + 4 + n - 1].decode()
            p += 4 + n
            return s
        process = string()
        p += 4 + 8  # pid, seq
        string()  # state
        _, _, decode_errors, _ = struct.unpack(">qqqq", body[p:p + 32])
        p += 32
        out.append((process, decode_errors, string()))
    return out


beats = heartbeats(os.path.join(log_dir, "session.lcmlog"))
refused = collections.Counter(p for a in ATTACKS for p in a.named)
for process, n in sorted(refused.items()):
    mine = [b for b in beats if b[0] == f"ffrig-{process}"]
    rig.check(mine and max(b[1] for b in mine) >= n,
              f"ffrig-{process}'s heartbeat counts its refusals ({max(b[1] for b in mine)} >= {n})")
    rig.check(any("refused by authentication" in b[2] for b in mine),
              f"ffrig-{process}'s heartbeat names the last refusal")

# ---- a tampered task file is refused by the offline tuner, naming the file and the event
task_file = os.path.join(log_dir, "task_0001.lcmlog")
with open(task_file, "rb") as f:
    data = bytearray(f.read())
# One bit of a servo sample's payload in the middle of the file (not of the log's own event
# header, whose timestamp no trailer covers): LCM log events are sync word, event number,
# timestamp, channel length, data length (28 bytes), channel, data.
SYNC = bytes.fromhex("EDA1DA01")
event = data.find(SYNC, len(data) // 2)
channel_len = int.from_bytes(data[event + 20:event + 24], "big")
data[event + 28 + channel_len + 10] ^= 0x01
tampered = work.file("tampered.lcmlog")
with open(tampered, "wb") as f:
    f.write(data)
r = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config, "--log", tampered])
rig.check(r.returncode == 1 and tampered in r.stderr and "fails authentication" in r.stderr,
          f"the offline tuner refuses a task file with one flipped bit ({r.stderr.strip()[:200]})")
print("PASS")
