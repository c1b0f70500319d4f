"""ffrig-tuner --watch reads only regular files inside the session folder. Announcements (with
the file's correct checksum, as an attacker on the bus can compute it) of a file outside the
folder, symlinks, /dev/zero, a FIFO, an oversize file and /etc/passwd are refused by name, and no
refusal holds a hash of the file; the tuner stays responsive (a genuine task file is still
estimated) and exits on SIGTERM within a second, also right after an announcement."""
import os
import re
import signal
import time

import rig


work = rig.Workdir("tuner-confined")
config = rig.rig_config(work, tasks=1, extra="[tuner]\nmax_file_bytes = 2000000\n")
log = work.file("log")
os.makedirs(log)
# --insecure: confinement is what stands between a key holder's (or a trusted bus's) forged
# announcement and the tuner's file access; announce_task_file signs nothing.
tuner = rig.start(work, "ffrig-tuner", "--config", config, "--watch", "--insecure")
tuner.wait_for("watching task files", 10, stream="err")
announce = os.path.join(rig.TEST_BIN, "announce_task_file")


def send(task, path, *extra):
    r = rig.run([announce, rig.URL, task, path, *extra])
    rig.check(r.returncode == 0, f"announced {path}: {r.stderr}")


outside = work.file("outside.lcmlog")
genuine = os.path.join(log, "task_0000.lcmlog")
os.symlink(outside, os.path.join(log, "link_out.lcmlog"))
fifo = os.path.join(log, "fifo.lcmlog")
os.mkfifo(fifo)
big = os.path.join(log, "big.lcmlog")
with open(big, "wb") as f:
    f.truncate(3_000_000)
cases = [
    (outside, "--example", "it is not inside the session folder"),
    (os.path.join(log, "link_out.lcmlog"), None, "it is not inside the session folder"),
    (os.path.join(log, "..", "outside.lcmlog"), None, "it is not inside the session folder"),
    ("/dev/zero", None, "it is not inside the session folder"),
    (fifo, None, "it is not a regular file"),
    (big, None, "it has 3000000 bytes, more than [tuner] max_file_bytes = 2000000"),
    ("/etc/passwd", None, "it is not inside the session folder"),
]
for i, (path, flag, why) in enumerate(cases):
    send(90 + i, path, *([flag] if flag else []))
    tuner.wait_for(f"refused: {path}: refused: {why}", 10, stream="err")
    if path == outside:  # now that it exists: a symlink inside the folder to a file inside
        send(0, genuine, "--example")
        # A genuine file is read and estimated: an update, or the estimator's verdict on the
        # made-up data (not a refusal of the file).
        t0 = time.monotonic()
        while not ('"task":0' in tuner.out() or f"{genuine}: task 0: estimator" in tuner.err()):
            rig.check(time.monotonic() - t0 < 20, "the genuine task file was estimated")
            time.sleep(0.05)
        os.symlink(genuine, os.path.join(log, "link_in.lcmlog"))
        send(89, os.path.join(log, "link_in.lcmlog"))
        tuner.wait_for(f"refused: {os.path.join(log, 'link_in.lcmlog')}: refused: it is a "
                       "symbolic link", 10, stream="err")

err = tuner.err()
refusals = [line for line in err.splitlines() if "refused" in line]
rig.check(len(refusals) >= len(cases) + 1, "every forged announcement was refused")
for path in ["/etc/passwd", outside, genuine]:
    rig.check(rig.fnv1a64(path) not in err, f"no hash of {path} on stderr (nor in the refusals)")
rig.check(not any(re.search(r"\b[0-9a-f]{16}\b", line) for line in refusals),
          "no refusal holds a 16-digit hash")

# Still responsive after the attacks; SIGTERM right after an announcement ends it within 1 s.
# SIGTERM at once after the send (no sleep aimed at a moment): whether it lands before, during or
# after the tuner's read of the file, the tuner must be gone within the second.
send(1, genuine)
t0 = time.monotonic()
tuner.proc.send_signal(signal.SIGTERM)
tuner.wait(5)
dt = time.monotonic() - t0
rig.check(dt < 1.0, f"the tuner exited {dt:.3f} s after SIGTERM")
print("PASS")
