"""`scripts/rig demo` and `up` as a user without root and without sudo (issue 32, item 5): one
line that says so and offers --host-bus, exit 1, nothing started or written; then `demo
--host-bus` as that user runs a short session to its end.

Run by in_netns.sh: the test's own network namespace (lo with the multicast route) stands in for
"the host", so the host bus's multicast stays on this namespace's loopback, with ttl=0. The user
is nobody (setpriv --reuid=nobody --regid=nogroup --clear-groups), with a PATH that has no sudo
and a HOME, state folder, key file and session folder of its own in a folder it owns; it reads
the build tree in place (it must be readable by others, as a fresh checkout is)."""
import os
import pwd
import shutil
import subprocess
import tempfile

import lab
import rig

BUILD = os.path.dirname(os.path.abspath(rig.BIN))  # FFRIG_BIN is BUILD/bin
nobody = pwd.getpwnam("nobody")
work = tempfile.mkdtemp(prefix="ffrig-noroot-")
os.chmod(work, 0o755)
os.chown(work, nobody.pw_uid, nobody.pw_gid)

# A PATH without sudo: every program of the usual folders but sudo, linked into one folder.
path_dir = os.path.join(work, "bin")
os.mkdir(path_dir)
for folder in ("/usr/local/bin", "/usr/bin", "/bin", "/usr/sbin", "/sbin"):
    if not os.path.isdir(folder):
        continue
    for name in os.listdir(folder):
        target = os.path.join(path_dir, name)
        if name != "sudo" and not os.path.lexists(target):
            os.symlink(os.path.join(folder, name), target)
for build_file in (os.path.join(BUILD, "bin", "ffrig-controller"), lab.RIG):
    rig.check(os.access(build_file, os.R_OK) and os.stat(build_file).st_mode & 0o005 == 0o005,
              f"{build_file} is readable and runnable by others")


def as_nobody(*args, timeout=150):
    env = {"PATH": path_dir, "HOME": work, "LANG": "C.UTF-8",
           "FFRIG_BUILD_DIR": BUILD, "FFRIG_STATE_DIR": os.path.join(work, "state"),
           "FFRIG_KEY_FILE": os.path.join(work, "key", "bus.key")}
    for name in ("PYTHONDONTWRITEBYTECODE",):
        if name in os.environ:
            env[name] = os.environ[name]
    cmd = ["setpriv", f"--reuid={nobody.pw_uid}", f"--regid={nobody.pw_gid}", "--clear-groups",
           "--", "/usr/bin/python3", lab.RIG] + [str(a) for a in args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=work)


r = as_nobody("id")  # argparse's answer: proves the launcher starts as that user at all
rig.check(r.returncode == 2, f"the launcher runs as nobody ({r.stderr.strip()[:200]})")
rig.check(shutil.which("sudo", path=path_dir) is None, "the user's PATH has no sudo")

# ---- demo and up without --host-bus: one line, exit 1, nothing started ----------------------
for command in ("demo", "up"):
    session = os.path.join(work, f"refused-{command}")
    r = as_nobody(command, "--no-build", "--tasks", 1, "--session", session, timeout=60)
    out = (r.stdout + r.stderr).strip()
    print(out)
    rig.check(r.returncode == 1, f"{command}: exit 1 (got {r.returncode})")
    rig.check("Traceback" not in out and len(out.splitlines()) == 1,
              f"{command}: one line, no traceback")
    rig.check(out.startswith("rig: the rig's private network namespace needs root or sudo")
              and f"`scripts/rig {command} --host-bus`" in out and "loopback multicast" in out
              and "ttl=0" in out,
              f"{command}: it says root or sudo is needed and offers --host-bus (the host's "
              f"loopback multicast, ttl=0)")
    rig.check(not os.path.exists(session), f"{command}: no session folder was written")

# ---- demo --host-bus as that user: a short session to its end -------------------------------
session = os.path.join(work, "host-bus")
r = as_nobody("demo", "--no-build", "--host-bus", "--tasks", 2, "--set", "rig.samples=3000",
              "--session", session)
print(r.stdout + r.stderr)
rig.check(r.returncode == 0, f"demo --host-bus as nobody: exit 0 (got {r.returncode})")
rig.check("on the host's network" in r.stdout, "the first line says the host's network")
rig.check(r.stdout.strip().splitlines()[-1].startswith("rig: complete: 2 tasks"),
          "the session completed")
with open(os.path.join(session, "rig.toml")) as f:
    written = f.read()
rig.check("ttl=0" in written and "ttl=1" not in written, "its bus is host-only (ttl=0)")
rig.check(os.stat(os.path.join(session, "index.json")).st_uid == nobody.pw_uid,
          "the session was written as nobody")
lab.check_clean("no-namespace-here", session)
shutil.rmtree(work, ignore_errors=True)
print("PASS")
