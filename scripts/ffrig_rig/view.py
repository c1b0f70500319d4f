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
import tempfile
import time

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


def listen_address(args, index=0):
    """ADDR:PORT of the page; a multi-axis rig's axis `index` on PORT + index (port 0: any free
    one for each)."""
    addr = args.view_listen or f"127.0.0.1:{args.view if args.view is not None else DEFAULT_PORT}"
    host, _, port = addr.rpartition(":")
    return f"{host}:{int(port) + index if int(port) else 0}"


def start_view(args, bus, session, procs, host="controller", axis=None, index=0):
    """Starts ffrig-view on the bus (in `host`'s namespace) and its relay on the host; adds both to
    `procs` (as "view" and "view-relay", or "view_NAME" and "view-relay_NAME" for axis NAME of
    a multi-axis rig, on its bus and on the page's PORT + index); returns the URL the host's
    browser opens."""
    tag = f"_{axis}" if axis else ""
    sock = session.file(f"view{tag}.sock")
    ready = session.file(f"view{tag}.ready")
    relay_ready = session.file(f"view-relay{tag}.ready")
    for f in (ready, relay_ready):
        if os.path.exists(f):
            os.remove(f)
    procs[f"view{tag}"] = start(bus, session, f"view{tag}",
                                ["--config", session.config, "--unix", sock, "--ready-file", ready]
                                + (["--axis", axis] if axis else []), tool="ffrig-view",
                                host=host)
    got = wait_ready(ready, 10, procs[f"view{tag}"])
    if got is None:
        raise died(session, f"view{tag}", procs[f"view{tag}"], "failed at start")
    out = open(session.file(f"view-relay{tag}.err"), "w")
    listen = listen_address(args, index)
    procs[f"view-relay{tag}"] = subprocess.Popen(
        [sys.executable, os.path.join(layout.PACKAGE, "view_relay.py"), "--listen", listen,
         "--unix", sock, "--ready-file", relay_ready],
        stdout=out, stderr=out, stdin=subprocess.DEVNULL, start_new_session=True)
    relay = wait_ready(relay_ready, 10, procs[f"view-relay{tag}"])
    if relay is None:
        raise RigError(f"the view's relay did not start on {listen}: "
                       f"{open(session.file(f'view-relay{tag}.err')).read().strip()}")
    url = page_url(listen, relay["port"], got["token"])  # port 0: the one it got
    say(f"rig: the live view{' of axis ' + axis if axis else ''}: {url}")
    return url


def start_axis_views(args, bus, session, procs, axes, host="controller"):
    """A multi-axis rig: a page per axis (start_view on its bus), on PORT, PORT + 1, ..."""
    return [start_view(args, bus, session, procs, host, a, i) for i, a in enumerate(axes)]


def page_url(listen, port, token):
    addr = listen.rpartition(":")[0].strip("[]")
    shown = "127.0.0.1" if addr in ("0.0.0.0", "::", "") else addr
    return f"http://{shown}:{port}/?token={token}"


def cmd_view(args):
    """`scripts/rig view SESSION_DIR`: ffrig-view --session on a finished session's files (a
    page per axis for a multi-axis session)."""
    folder = args.session_dir
    config = os.path.join(folder, "rig.toml")
    from .multi_axis import axis_names  # multi_axis starts the pages of a running rig
    from .session import settings
    axes = axis_names(settings(config)) if os.path.isfile(config) else []
    if axes:
        return view_axes(args, folder, config, axes)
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


def view_axes(args, folder, config, axes):
    """A finished multi-axis session: one ffrig-view --session --axis NAME on each axis's folder
    SESSION/NAME (its task files, its row of theta), on PORT + a; a URL per axis; Ctrl-C (or
    one page's end) ends them all."""
    missing = [a for a in axes if not os.path.isfile(os.path.join(folder, a, "session.lcmlog"))]
    if missing:
        raise RigError(f"{folder}: no session.lcmlog of axis {', '.join(missing)} "
                       f"({', '.join(os.path.join(a, 'session.lcmlog') for a in missing)})")
    program = layout.program("ffrig-view")
    if not os.path.exists(program):
        raise RigError(f"{program} is missing: {layout.SETUP_HINT}")
    views = {}
    with tempfile.TemporaryDirectory(prefix="ffrig-view-") as tmp:
        try:
            for i, a in enumerate(axes):
                ready = os.path.join(tmp, f"{a}.ready")
                views[a] = (subprocess.Popen(
                    [program, "--session", os.path.join(folder, a), "--config", config,
                     "--axis", a, "--listen", listen_address(args, i), "--ready-file", ready],
                    stdout=subprocess.DEVNULL), ready)
            for a, (p, ready) in views.items():
                got = wait_ready(ready, 30, p)
                if got is None:
                    raise RigError(f"ffrig-view of axis {a} did not start (exit {p.poll()})")
                say(f"rig: axis {a}: {got['url']}")
            say(f"rig: serving {folder}, a page per axis ({', '.join(axes)}; Ctrl-C ends them)")
            while all(p.poll() is None for p, _ in views.values()):
                time.sleep(0.2)
            return max(p.returncode for p, _ in views.values() if p.returncode is not None)
        except KeyboardInterrupt:
            return 0
        finally:
            for p, _ in views.values():
                if p.poll() is None:
                    p.terminate()
                    p.wait()
