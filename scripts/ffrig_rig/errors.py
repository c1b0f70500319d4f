"""How the launcher talks and fails."""
import os
import signal
import subprocess


class RigError(Exception):
    """A problem the user can act on: printed without a traceback, exit 1."""


class Interrupted(Exception):
    """SIGINT/SIGTERM/SIGHUP reached the launcher."""


def on_signal(signum, frame):
    raise Interrupted(signal.Signals(signum).name)


def say(text=""):
    print(text, flush=True)


def sudo():
    return [] if os.geteuid() == 0 else ["sudo", "-n"]


def run(cmd, check=True):
    """Runs a short command; RigError naming it and its stderr when `check` and it fails."""
    p = subprocess.run(cmd, capture_output=True, text=True)
    if check and p.returncode != 0:
        raise RigError(f"{' '.join(cmd)} failed: {p.stderr.strip() or p.stdout.strip()}")
    return p
