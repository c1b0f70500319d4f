"""A repaired file is a valid file (issue 32, item 2): a session of the real processes in this
test's own network namespace with repairs that outlast [controller] end_resend_after, so that the
controller publishes its task end again while the logger's repair runs:
  servo_loss40  nftables drops 40 % of the packets to the servo blocks' port (FFRIG_SERVO_BLK);
  logger_stop   the logger is stopped (SIGSTOP) when the start of task STOP_TASK is on the bus
                and continued (SIGCONT) when the controller has published that task's end
                STOP_ENDS times (its first send and resends: ~3 s in all);
  logger_stop_lossy  the same, and the servo blocks' port drops everything while the logger is
                stopped (as an overflowing socket buffer would): the task is certain to need a
                repair, run after the end and its repeats are already queued for the logger.
It asserts, for every task file the logger wrote:
  - the file order the tuner's reader demands: per sender, authentication sequence numbers grow
    through the file; the task start is the first event, the task end the last and only once;
  - the index calls it complete and usable only if ffrig-tuner --log takes it;
and that every task tuned, with the loss-free in-process engine's theta sequence bit for bit.
    tests/integration/test_repair_order.py CASE
"""
import json
import os
import select
import socket
import struct
import sys
import time

import netfault
import rig

case = sys.argv[1]
TASKS = 8 if case == "servo_loss40" else 5
SAMPLES = 3000
STOP_TASK = 2
STOP_ENDS = 9  # the first send and 8 resends (end_resend_after = 0.3 s): ~3 s stopped in all
GROUP, PORT = "239.255.76.67", 7667
SERVO_PORT = PORT + 3  # channels.hpp: FFRIG_SERVO_BLK's port_offset
work = rig.Workdir("repair-order-" + case)
log_dir = work.file("log")
config = rig.rig_config(work, method="prop", tasks=TASKS, samples=SAMPLES,
                        controller='theta_timeout = 20.0\nno_theta = "repeat"')


SERVO_BLOCKS = ["ip", "daddr", "224.0.0.0/4", "udp", "dport", str(SERVO_PORT)]


def drop_servo_blocks(percent):
    netfault.add_rule("ffro", SERVO_BLOCKS + netfault.random_share(percent, 100) +
                      ["counter", "drop"])


def drop_all_servo_blocks(on):
    """Drops every packet to the servo blocks' port (on) or stops dropping them (off)."""
    if on:
        netfault.add_rule("ffrs", SERVO_BLOCKS + ["counter", "drop"])
    else:
        netfault.delete("ffrs")


def dropped_packets():
    return netfault.matched_packets("ffro")


def bus_listener():
    """A plain UDP socket on the control port of the namespace's bus (LCM's small-message
    format: "LC02", sequence number, channel, NUL, payload)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as LCM's own sockets
    if hasattr(socket, "SO_REUSEPORT"):
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    s.bind(("", PORT))
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
                 socket.inet_aton(GROUP) + socket.inet_aton("127.0.0.1"))
    return s


def next_control_message(s, timeout):
    """(channel, task id) of the next task start or end on the bus, or None at the timeout."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([s], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            break
        data = s.recv(65536)
        if data[:4] != b"LC02":
            continue
        nul = data.index(b"\0", 8)
        channel, payload = data[8:nul].decode(), data[nul + 1:]
        if channel in ("FFRIG_TASK_START", "FFRIG_TASK_END") and len(payload) >= 24:
            # fingerprint (8), utime (8), task (8): both types begin so
            return channel, struct.unpack(">q", payload[16:24])[0]
    return None


def log_events(path):
    """(channel, data) of every event of an LCM log file."""
    with open(path, "rb") as f:
        b = f.read()
    out, pos = [], 0
    while pos < len(b):
        sync, _, _, clen, dlen = struct.unpack(">IqqII", b[pos:pos + 28])
        if sync != 0xEDA1DA01:
            rig.fail(f"{path}: no event sync word at offset {pos}")
        channel = b[pos + 28:pos + 28 + clen].decode()
        out.append((channel, b[pos + 28 + clen:pos + 28 + clen + dlen]))
        pos += 28 + clen + dlen
    return out


def trailer(data):
    """(sender, seq) of a message's authentication trailer (auth.hpp: the last 64 bytes)."""
    t = data[-64:]
    if len(t) < 64 or t[:4] != b"FFRA":
        return None
    return struct.unpack(">Q", t[8:16])[0], struct.unpack(">Q", t[24:32])[0]


def check_file_order(path):
    """The order the tuner's reader accepts (auth.hpp LogVerifier, task_log.hpp)."""
    events = log_events(path)
    name = os.path.basename(path)
    last = {}
    for i, (channel, data) in enumerate(events):
        t = trailer(data)
        if t is None:
            rig.fail(f"{name}: event {i} on {channel} has no authentication trailer")
        sender, seq = t
        if sender in last and seq <= last[sender]:
            rig.fail(f"{name}: event {i} on {channel}: sequence number {seq} of sender "
                     f"{sender:016x} after {last[sender]} (the file's order goes backwards)")
        last[sender] = seq
    ends = [i for i, (c, _) in enumerate(events) if c == "FFRIG_TASK_END"]
    starts = [i for i, (c, _) in enumerate(events) if c == "FFRIG_TASK_START"]
    rig.check(starts == [0] and ends == [len(events) - 1],
              f"{name}: {len(events)} events from {len(last)} senders, each sender's sequence "
              f"growing; the task start first, the task end last, once each")


if case == "servo_loss40":
    drop_servo_blocks(40)
stopping = case.startswith("logger_stop")
listener = bus_listener() if stopping else None
procs = rig.start_rig(work, config)
controller = rig.start(work, "ffrig-controller", "--config", config)
stopped_for = None
if stopping:
    while True:
        m = next_control_message(listener, 120)
        if m is None:
            rig.fail(f"no start of task {STOP_TASK} on the bus within 120 s")
        if m == ("FFRIG_TASK_START", STOP_TASK):
            break
    if case == "logger_stop_lossy":
        drop_all_servo_blocks(True)
    procs["logger"].proc.send_signal(19)  # SIGSTOP
    t_stop = time.monotonic()
    ends = 0
    while ends < STOP_ENDS:
        m = next_control_message(listener, 60)
        if m is None:
            rig.fail(f"the controller published the end of task {STOP_TASK} {ends} times, "
                     f"not {STOP_ENDS}")
        if m == ("FFRIG_TASK_END", STOP_TASK):
            ends += 1
    if case == "logger_stop_lossy":
        drop_all_servo_blocks(False)
    procs["logger"].proc.send_signal(18)  # SIGCONT
    stopped_for = time.monotonic() - t_stop
    listener.close()
code = controller.wait(240)
if code not in (0, 4):
    controller.dump()
rig.check(code in (0, 4), f"the controller ended the session (exit {code})")
time.sleep(0.5)  # the last task file's announcement and theta
codes = {name: p.stop() for name, p in procs.items()}
for name, c in codes.items():
    if c != 0:
        procs[name].dump()
    rig.check(c == 0, f"{name} stopped cleanly (exit {c})")

summary = rig.summary(work)
with open(os.path.join(log_dir, "index.json")) as f:
    index = json.load(f)
rig.check([t["task"] for t in index["tasks"]] == list(range(TASKS)),
          f"the index holds tasks 0..{TASKS - 1}, once each")

# ---- the scenario happened: task ends repeated while a repair ran -------------------------
session_ends = sum(1 for c, _ in log_events(os.path.join(log_dir, "session.lcmlog"))
                   if c == "FFRIG_TASK_END")
repaired = sum(t.get("repaired", 0) for t in index["tasks"])
rig.check(session_ends > TASKS,
          f"the controller published task ends again ({session_ends} for {TASKS} tasks)")
if case == "servo_loss40":
    rig.check(dropped_packets() > 0 and repaired > 0,
              f"{dropped_packets()} servo packets dropped, {repaired} samples repaired")
if case == "logger_stop_lossy":
    stopped_entry = index["tasks"][STOP_TASK]
    rig.check(stopped_entry["repaired"] > 0 and stopped_entry["repair_requests"] > 0,
              f"task {STOP_TASK}: {stopped_entry['repaired']} samples repaired after the stop "
              f"({stopped_entry['repair_requests']} requests)")

# ---- every file in the tuner's order; the index true to the tuner --------------------------
for t in index["tasks"]:
    path = os.path.join(log_dir, t["file"])
    check_file_order(path)
    r = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config, "--log", path])
    takes = r.returncode == 0
    rig.check(takes == (t["complete"] and t["usable"]) and t.get("tuner_accepts") == takes,
              f"{t['file']}: the index says complete={t['complete']} usable={t['usable']} "
              f"tuner_accepts={t.get('tuner_accepts')}; ffrig-tuner --log "
              f"{'takes it' if takes else 'refuses it: ' + r.stderr.strip()[:300]}")

# ---- every task tuned, the loss-free theta sequence ----------------------------------------
tuned = sum(1 for s in summary["tasks"] for d in s.get("decisions", []) if d["accepted"])
print(f"repair order {case}: tasks {TASKS}, tuned {tuned}, repaired samples {repaired}, "
      f"task ends on the bus {session_ends}"
      + (f", servo packets dropped {dropped_packets()}" if case == "servo_loss40" else "")
      + (f", logger stopped {stopped_for:.2f} s" if stopped_for is not None else ""))
rig.check(tuned == TASKS, f"every task tuned ({tuned} of {TASKS})")
rig.check_thetas_equal(summary, rig.inprocess_thetas(config))
rig.check(summary["complete"], "the session is complete")
print("PASS")
