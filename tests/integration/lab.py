"""Helpers for the tests of scripts/rig (the lab workflow). These tests run outside in_netns.sh:
the launcher makes its own network namespaces, each test with names of its own (--netns), so that
they run in parallel."""
import os
import struct
import subprocess
import tempfile
import zlib

import rig  # check, fail, Workdir

SOURCE = rig.SOURCE
RIG = os.path.join(SOURCE, "scripts", "rig")
BUILD = os.environ.get("FFRIG_BUILD_DIR", os.path.join(SOURCE, "build"))


def netns_name(test):
    return f"fft-{test}-{os.getpid()}"


def env():
    e = dict(os.environ)
    e["FFRIG_BUILD_DIR"] = BUILD
    e["FFRIG_STATE_DIR"] = tempfile.mkdtemp(prefix="ffrig-state-")
    # The bus key scripts/rig creates when it is missing: the test's own, not the user's.
    e["FFRIG_KEY_FILE"] = os.path.join(tempfile.mkdtemp(prefix="ffrig-key-"), "bus.key")
    return e


def rig_cmd(*args):
    return [RIG] + [str(a) for a in args]


def run_rig(environment, *args, timeout=120):
    p = subprocess.run(rig_cmd(*args), capture_output=True, text=True, timeout=timeout,
                       env=environment)
    return p


def run_demo(test, tasks, timeout=150):
    """`scripts/rig demo` of `tasks` tasks in a namespace of its own (named after `test`), into the
    folder "session" of a new work folder; its output printed, its exit 0 checked.
    Returns (env, work, netns, session, the finished process)."""
    netns = netns_name(test)
    work = rig.Workdir(f"rig-{test}")
    session = work.file("session")
    environment = env()
    p = run_rig(environment, "demo", "--no-build", "--tasks", tasks, "--netns", netns,
                "--session", session, timeout=timeout)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, "scripts/rig demo exited 0")
    return environment, work, netns, session, p


def namespaces():
    p = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True)
    return [line.split()[0] for line in p.stdout.splitlines() if line.strip()]


def processes_mentioning(text):
    """pids (other than ours) whose command line contains `text` (e.g. the session folder)."""
    out = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
            with open(f"/proc/{pid}/stat") as f:
                if f.read().split()[2] == "Z":
                    continue
        except OSError:
            continue
        if text in cmd:
            out.append((int(pid), cmd.strip()))
    return out


def check_clean(netns, session):
    left = [n for n in namespaces() if n == netns or n.startswith(netns + "-")]
    rig.check(not left, f"no namespace of the rig is left ({left})")
    strays = processes_mentioning(session)
    rig.check(not strays, f"no process of the session is left ({strays})")


def png_info(path):
    """(width, height, distinct scanlines) of an 8-bit PNG; fails if it is not one."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        rig.fail(f"{path} is not a PNG")
    pos, idat, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            channels = {0: 1, 2: 3, 4: 2, 6: 4}.get(colour, 1)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = 1 + width * channels
    rows = {raw[i * stride + 1:(i + 1) * stride] for i in range(height)}
    return width, height, len(rows)
