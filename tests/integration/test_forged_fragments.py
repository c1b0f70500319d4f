"""Bounded cost before trust (issue 32, item 1): an attacker on the bus sends, on every channel's
port while a lockstep session runs, a forged fragmented LCM message declaring 2^28 - 64 bytes
(fragment 0 with the channel name and 1 kB, fragment 1 at offset total - 64 with a trailer-shaped
tail carrying the session id), twice (rig_attacker.cpp, huge_fragments; raw UDP in the test's
own network namespace). Before the bound, LCM reassembled it (a 256 MB malloc) and the trailer
check hashed all of it: the plant reached ~265 MB and stalled, the controller stopped tasks.
Asserts that
- every receiving socket of every process (plant, controller, logger, tuner, ffrig-status) saw
  each forged datagram dropped by the kernel (its drop count in /proc/net/udp), so none reached
  LCM, and no process names one as refused (they never got that far);
- each process's peak RSS (VmHWM) stays under 64 MB;
- no task is stopped, and the theta sequence equals the in-process engine's, bit for bit."""
import collections
import os
import re

import rig

TASKS = 6
SAMPLES = 6000
RSS_BOUND_MB = 64
BASE_PORT = 7667
# Channels per port (channels.hpp): port + 1 u, + 2 y and the stage's y, + 3 servo blocks, the
# rest on the URL's.
PORT_CHANNELS = {BASE_PORT: 12, BASE_PORT + 1: 1, BASE_PORT + 2: 2, BASE_PORT + 3: 1}
ROUNDS, FRAGMENTS = 2, 2  # the attack sends each forged message twice, two datagrams each

work = rig.Workdir("forged-fragments")
config = rig.rig_config(work, tasks=TASKS, samples=SAMPLES)
expected, procs, status, attacker, controller = rig.attacked_session(
    work, config, ["--", "1:huge_fragments"])
procs["status"] = status


def udp_drops():
    """{socket inode: (local port, kernel drops)} of this namespace's UDP sockets."""
    out = {}
    with open("/proc/net/udp") as f:
        next(f)
        for line in f:
            cols = line.split()
            out[int(cols[9])] = (int(cols[1].split(":")[1], 16), int(cols[-1]))
    return out


def socket_inodes(pid):
    inodes = []
    for fd in os.listdir(f"/proc/{pid}/fd"):
        m = re.match(r"socket:\[(\d+)\]", os.readlink(f"/proc/{pid}/fd/{fd}"))
        if m:
            inodes.append(int(m.group(1)))
    return inodes


# Peak RSS and, per receiving socket, the most kernel drops seen, sampled while the processes run
# (the controller exits by itself at the end).
peak_kb = collections.defaultdict(int)
drops = collections.defaultdict(dict)  # process -> {inode: (port, drops)}


def sample():
    table = udp_drops()
    for name, p in procs.items():
        try:
            peak_kb[name] = max(peak_kb[name], rig.peak_rss_kb(p.proc.pid))
            for inode in socket_inodes(p.proc.pid):
                if inode in table and table[inode][0] in PORT_CHANNELS:
                    port, n = table[inode]
                    old = drops[name].get(inode, (port, 0))[1]
                    drops[name][inode] = (port, max(old, n))
        except OSError:
            pass


sampler = rig.Sampler(sample, 0.02)
code = controller.wait(90)
rig.check(attacker.wait(20) == 0, "the attacker ran its attack")
sampler.stop()  # its last sample is of the processes still running
if code != 0:
    controller.dump()
rig.check(code == 0, "the controller completed the session under attack and exited 0")
del procs["controller"]
rig.check(status.wait(10) == 0, "ffrig-status followed the session to its end")
del procs["status"]
rig.stop_all(procs)
sent = attacker.out()
print(sent.strip())
after = [int(t) for t in re.findall(r"^sent huge_fragments task (\d+): \d+ datagrams", sent, re.M)]
rig.check(len(after) == 1 and 1 <= after[0] < TASKS - 1,
          f"the forgeries were sent once, during the session (after task {after})")
n_sent = int(re.search(r"huge_fragments task \d+: (\d+) datagrams", sent).group(1))
rig.check(n_sent == ROUNDS * FRAGMENTS * sum(PORT_CHANNELS.values()),
          f"{n_sent} forged datagrams sent")

# ---- the kernel dropped every forged datagram at every receiving socket
for name in ["plant", "controller", "logger", "tuner", "status"]:
    sockets = drops[name]
    rig.check(any(port == BASE_PORT for port, _ in sockets.values()),
              f"ffrig-{name} receives on the control port ({sorted(sockets.values())})")
    for inode, (port, n) in sorted(sockets.items()):
        want = ROUNDS * FRAGMENTS * PORT_CHANNELS[port]
        rig.check(n >= want, f"ffrig-{name}: its socket on port {port} dropped {n} datagrams "
                  f"(>= the {want} forged ones there)")
errs = {name: p.err() for name, p in {**procs, "controller": controller,
                                      "status": status}.items()}
for name, err in sorted(errs.items()):
    rig.check("larger than any message" not in err and "cannot bound" not in err,
              f"ffrig-{name}: no forgery reached it, and its filters were attached")
rig.check("no y(k) from the plant" not in errs["controller"], "no task lost the plant")
for name, kb in sorted(peak_kb.items()):
    rig.check(0 < kb < RSS_BOUND_MB * 1024,
              f"ffrig-{name}: peak RSS {kb / 1024:.1f} MB < {RSS_BOUND_MB} MB")
rig.check(len(peak_kb) == 5, f"peak RSS sampled for all five processes ({sorted(peak_kb)})")

# ---- no task stopped; the theta sequence is the clean run's
got = rig.summary(work)
rig.check(got["complete"] and len(got["tasks"]) == TASKS, f"{TASKS} tasks ran to the end")
for t in got["tasks"]:
    rig.check(t["status"] == 0 and t["usable"] and t["samples_closed"] == SAMPLES,
              f"task {t['task']}: complete (status {t['status']}), {t['samples_closed']} samples")
rig.check_thetas_equal(got, expected)
print("PASS")
