"""`--view [PORT]` of `scripts/rig up` and `demo`, and `scripts/rig view SESSION_DIR`: ffrig-view's
live page of the rig, opened from the host's browser.

The rig runs in its own network namespace, whose loopback the host's browser cannot reach. So
ffrig-view runs in that namespace (where the bus is), serving on a Unix socket in the session
folder, and a small relay (view_relay.py) in the host's namespace accepts on 127.0.0.1:PORT
(--view-listen ADDR:PORT for a lab network) and copies bytes to that socket. A Unix socket is a
file, reachable from every namespace, guarded by its mode (0600) and by the token that
ffrig-view asks of every request; nothing is bridged onto the rig's bus, and the rig's
processes are unchanged."""
import os
import subprocess
import sys

from . import layout
from .errors import RigError, say
from .processes import died, start, wait_ready

DEFAULT_PORT = 8750


def add_options(p):
    p.add_argument("--view", nargs="?", type=int, const=DEFAULT_PORT, metavar="PORT",
                   help="serve ffrig-view's live page on the host's 127.0.0.1:PORT (default "
                   f"{DEFAULT_PORT}) and print its URL, token included")
    p.add_argument("--view-listen", metavar="ADDR:PORT",
                   help="serve the page on this address instead (e.g. 0.0.0.0:8750 for a lab "
                   "network; only with the token in the URL does it show anything)")


def wanted(args):
    return getattr(args, "view", None) is not None or getattr(args, "view_listen", None)


def listen_address(args):
    return args.view_listen or f"127.0.0.1:{args.view if args.view is not None else DEFAULT_PORT}"


def start_view(args, bus, session, procs, host="controller"):
    """Starts ffrig-view on the bus (in `host`'s namespace) and its relay on the host; adds both to
    `procs` (as "view" and "view-relay"); returns the URL the host's browser opens."""
    sock = session.file("view.sock")
    ready = session.file("view.ready")
    for f in (ready, session.file("view-relay.ready")):
        if os.path.exists(f):
            os.remove(f)
    procs["view"] = start(bus, session, "view",
                          ["--config", session.config, "--unix", sock, "--ready-file", ready],
                          host=host)
    got = wait_ready(ready, 10, procs["view"])
    if got is None:
        raise died(session, "view", procs["view"], "failed at start")
    relay_ready = session.file("view-relay.ready")
    out = open(session.file("view-relay.err"), "w")
    procs["view-relay"] = subprocess.Popen(
        [sys.executable, os.path.join(layout.PACKAGE, "view_relay.py"), "--listen",
         listen_address(args), "--unix", sock, "--ready-file", relay_ready],
        stdout=out, stderr=out, stdin=subprocess.DEVNULL, start_new_session=True)
    relay = wait_ready(relay_ready, 10, procs["view-relay"])
    if relay is None:
        raise RigError(f"the view's relay did not start on {listen_address(args)}: "
                       f"{open(session.file('view-relay.err')).read().strip()}")
    addr = listen_address(args).rpartition(":")[0].strip("[]")
    shown = "127.0.0.1" if addr in ("0.0.0.0", "::", "") else addr
    url = f"http://{shown}:{relay['port']}/?token={got['token']}"  # port 0: the one it got
    say(f"rig: the live view: {url}")
    return url


def cmd_view(args):
    """`scripts/rig view SESSION_DIR`: ffrig-view --session on a finished session's files."""
    folder = args.session_dir
    config = os.path.join(folder, "rig.toml")
    if not os.path.isfile(os.path.join(folder, "session.lcmlog")):
        raise RigError(f"{folder}: no session.lcmlog (not a session folder?)")
    cmd = [layout.program("ffrig-view"), "--session", folder, "--listen", listen_address(args)]
    if os.path.isfile(config):
        cmd += ["--config", config]
    if not os.path.exists(cmd[0]):
        raise RigError(f"{cmd[0]} is missing: {layout.SETUP_HINT}")
    say(f"rig: serving {folder} (Ctrl-C ends it)")
    try:
        return subprocess.run(cmd).returncode
    except KeyboardInterrupt:
        return 0
