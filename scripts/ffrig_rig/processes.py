"""Starting, waiting for and stopping the rig's programs; the build. A process says it is ready
by writing its --ready-file (rig/include/ffrig/rig/ready_file.hpp), never in words."""
import json
import os
import signal
import subprocess
import time

from . import layout
from .errors import Interrupted, RigError, say


def start(bus, session, process, args, tool=None, host=None, pipe=False):
    """Starts build/bin/ffrig-<process> on its host with its output in the session folder.
    Each gets its own process group, so that a Ctrl-C reaches only the launcher, which then
    stops every process itself."""
    name = tool or f"ffrig-{process}"
    out = subprocess.PIPE if pipe else open(session.file(f"{process}.out"), "w")
    err = open(session.file(f"{process}.err"), "w")
    cmd = bus.prefix(host or process) + [layout.program(name)] + [str(a) for a in args]
    return subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                            start_new_session=True, text=True)


def process_args(session, process, tuner="watch"):
    args = ["--config", session.config]
    if process == "tuner":
        args += ["--" + tuner, "--json-out", session.file("tuner.jsonl")]
    return args


def wait_ready(path, timeout, proc):
    """The ready file's JSON once `proc` wrote it; None if `proc` ended first or `timeout` [s]
    passed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open(path) as f:
                return json.load(f)  # written whole (renamed into place)
        except (OSError, json.JSONDecodeError):
            pass
        if proc.poll() is not None:
            return None
        time.sleep(0.02)
    return None


def tail(path, n=6):
    try:
        with open(path) as f:
            return "".join(f.readlines()[-n:])
    except OSError:
        return ""


def its_stderr(session, process, limit=60):
    """What `process` wrote to its stderr (<process>.err), as it wrote it (the last `limit`
    lines if longer, saying so), with places in the session's rig.toml named at the user's own
    file and line (origins.py)."""
    path = session.file(f"{process}.err")
    try:
        with open(path, errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return f"  (no {path})"
    if not lines:
        return f"  (nothing on its stderr, {path})"
    shown = lines[-limit:]
    note = [f"  ({len(lines) - limit} earlier lines in {path})"] if len(lines) > limit else []
    return "\n".join(note + ["  " + session.origins.locate(line) for line in shown])


def died(session, process, proc, when):
    """RigError: ffrig-<process> ended (how) `when`, with its stderr passed through."""
    name = "ffrig-status" if process == "status" else f"ffrig-{process}"
    return RigError(f"{name} {when} ({how_it_ended(proc.returncode)}); its stderr:\n"
                    f"{its_stderr(session, process)}")


def first_dead(procs, names):
    """The first of `names` (in order) whose process has ended, or None."""
    for p in names:
        if p in procs and procs[p].poll() is not None:
            return p
    return None


def stop(procs, timeout=5.0):
    """SIGTERM to every process still running, SIGKILL after `timeout`; returns exit codes."""
    for p in procs.values():
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + timeout
    for p in procs.values():
        try:
            p.wait(max(0.05, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    return {name: p.returncode for name, p in procs.items()}


def tear_down(procs, bus, signals):
    """After a session: `signals` ignored while every process is stopped (stop()) and the bus's
    namespaces removed, then back to their defaults; returns the exit codes."""
    for sig in signals:
        signal.signal(sig, signal.SIG_IGN)
    codes = stop(procs)
    bus.destroy()
    for sig in signals:
        signal.signal(sig, signal.SIG_DFL)
    return codes


def run_then_tear_down(body, procs, bus, signals):
    """body() (it starts `procs` and returns the session's exit code), then tear_down, always:
    an interrupt is said and gives 130, a RigError is said and gives 1. Returns the exit code and
    tear_down's codes."""
    try:
        code = body()
    except Interrupted as e:
        say(f"\nrig: {e}: stopping the rig")
        code = 130
    except RigError as e:
        say(f"rig: {e}")
        code = 1
    finally:
        codes = tear_down(procs, bus, signals)
    return code, codes


def how_it_ended(returncode):
    if returncode < 0:
        return f"killed by {signal.Signals(-returncode).name}"
    return f"exit {returncode}"


def ensure_built(args):
    if getattr(args, "no_build", False) or layout.INSTALLED:
        return
    log = os.path.join(layout.ROOT, "build-setup.log") if not os.path.isdir(layout.BUILD) else \
        os.path.join(layout.BUILD, "setup.log")
    t0 = time.monotonic()
    from .errors import say
    # setup.sh's own lines ("setup: building ...", its progress) reach the console as they come,
    # so a first run that installs and builds for minutes says what it does; everything it
    # prints is in the log. Up to date, it prints nothing.
    with open(log, "w") as f:
        p = subprocess.Popen([os.path.join(layout.ROOT, "scripts", "setup.sh")],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, cwd=layout.ROOT,
                             text=True, errors="replace")
        for line in p.stdout:
            f.write(line)
            f.flush()
            if line.startswith("setup: ") and " failed " not in line:  # failures: below
                say(line.rstrip("\n"))
        code = p.wait()
    if code != 0:
        raise RigError(f"scripts/setup.sh failed (exit {code}); its output:\n{tail(log, 30)}")
    if time.monotonic() - t0 > 10:
        say(f"rig: installed and built in {time.monotonic() - t0:.0f} s (log {log})")


def need_binaries():
    for name in layout.PROGRAMS:
        if not os.path.exists(layout.program(name)):
            raise RigError(f"{layout.program(name)} is missing: {layout.SETUP_HINT}")
