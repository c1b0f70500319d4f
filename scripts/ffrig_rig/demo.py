"""`scripts/rig demo`: one tuning session end to end, then its report. The last line printed is
the report's outcome (ffrig-report's, from the session folder)."""
import os
import select
import signal
import time

from . import layout
from .bus import Bus
from .errors import Interrupted, RigError, on_signal, say
from .processes import (ensure_built, how_it_ended, need_binaries, process_args, start, stop,
                        tail, wait_ready)
from .report import report_and_plot, say_report
from .session import Session, command_line_overrides, settings

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def relay(stream, pending):
    """Prints the complete lines ffrig-status --follow wrote (its per-task lines, for the user;
    nothing is read from them); returns what is left of a line."""
    ready, _, _ = select.select([stream], [], [], 0.05)
    if ready:
        pending += os.read(stream.fileno(), 65536).decode()
        *lines, pending = pending.split("\n")
        for line in lines:
            say(line)
    return pending


def cmd_demo(args):
    t_start = time.monotonic()
    ensure_built(args)
    need_binaries()
    bus = Bus(args.netns, args.hosts, args.host_bus)
    method = settings(args.config, command_line_overrides(args))["tuning"]["method"]
    session = Session(args, method)  # sessions/<date>-<time>-<method>
    session.write_config(args, bus)
    s = session.settings
    say(f"rig: {s['rig']['tasks']} tasks, method {s['tuning']['method']}, "
        f"{s['controller']['clock']}, on {bus.where()}; session {session.dir}")
    procs, code, died = {}, 1, None
    for sig in SIGNALS:
        signal.signal(sig, on_signal)
    try:
        bus.create()
        for p in layout.PROCESSES[:-1]:
            procs[p] = start(bus, session, p, process_args(session, p))
        ready = session.file("status.ready")
        procs["status"] = start(bus, session, "status",
                                ["--config", session.config, "--follow", "--idle-timeout", "60",
                                 "--ready-file", ready],
                                tool="ffrig-status", host="lab" if bus.hosts else "controller",
                                pipe=True)
        if wait_ready(ready, 10, procs["status"]) is None:
            raise RigError("ffrig-status did not get ready within 10 s"
                           + (f" ({how_it_ended(procs['status'].returncode)}): "
                              f"{tail(session.file('status.err'))}"
                              if procs["status"].poll() is not None else ""))
        procs["controller"] = start(bus, session, "controller", process_args(session, "controller"))
        pending = ""
        while True:
            pending = relay(procs["status"].stdout, pending)
            if procs["controller"].poll() is not None:
                break
            for p in layout.PROCESSES[:-1]:
                if procs[p].poll() is not None:
                    died = p
                    raise RigError(f"ffrig-{p} died ({how_it_ended(procs[p].returncode)}) during "
                                   f"the session; stopping everything. Its last words:\n"
                                   f"{tail(session.file(p + '.err'))}")
        code = procs["controller"].returncode
        # The status listener prints the last task's line once it saw the final decision.
        deadline = time.monotonic() + 3
        while procs["status"].poll() is None and time.monotonic() < deadline:
            pending = relay(procs["status"].stdout, pending)
        if procs["status"].poll() is not None:
            pending += procs["status"].stdout.read()
        for line in pending.split("\n"):
            if line:
                say(line)
        if code != 0:
            raise RigError(f"ffrig-controller exited {code}:\n{tail(session.file('controller.err'))}")
    except Interrupted as e:
        say(f"\nrig: {e}: stopping the rig")
        code = 130
    except RigError as e:
        say(f"rig: {e}")
        code = 1
    finally:
        for sig in SIGNALS:
            signal.signal(sig, signal.SIG_IGN)
        codes = stop(procs)
        bus.destroy()
        for sig in SIGNALS:
            signal.signal(sig, signal.SIG_DFL)
    unclean = {p: c for p, c in codes.items()
               if p in layout.PROCESSES and p != died and c not in (0, None) and code == 0}
    if unclean:
        say(f"rig: processes that did not stop cleanly: {unclean}")
        code = 1
    if not os.path.exists(session.file("session.lcmlog")):
        say("rig: no session report: the logger wrote no session.lcmlog")
        return code or 1
    try:
        report, figures = report_and_plot(session.dir)
    except RigError as e:
        say(f"rig: no session report: {e}")
        return code or 1
    say_report(report, session.dir, figures, time.monotonic() - t_start)
    if not report["tuned"]:
        code = code or 1
    say(f"rig: {report['outcome']}")  # the last line says whether the session tuned
    return code
