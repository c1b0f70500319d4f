"""`scripts/rig demo`: one tuning session end to end, then its report, then (--evaluate-on) a
frozen evaluation of its final theta on each other reference. The last line printed is the
tuning session's report's outcome (ffrig-report's, from the session folder)."""
import os
import select
import signal
import time

from . import layout
from .bus import Bus
from .errors import RigError, on_signal, say
from .evaluate import (add_to_report, evaluation_args, evaluation_row, final_theta,
                       say_evaluation)
from .processes import died as process_died
from .processes import (ensure_built, first_dead, need_binaries, process_args,
                        run_then_tear_down, start, wait_ready)
from .outcome import say_feedback, say_warnings_and_failures, session_ok
from .report import report_and_plot, say_report
from .session import Session, command_line_overrides, settings
from . import multi_axis, view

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


def run_processes(session, bus, processes, args=None):
    """Starts `processes` (in layout.PROCESSES order), ffrig-status --follow, ffrig-view if
    `args` asks for it (--view), and the controller on the bus, relays the status lines until the
    controller ends, and stops everything, also on a signal or when a process dies. Returns the
    exit code: 0 if the controller exited 0 and every process stopped cleanly."""
    procs, died = {}, None
    for sig in SIGNALS:
        signal.signal(sig, on_signal)

    def session_body():
        nonlocal died
        bus.create()
        for p in processes:
            procs[p] = start(bus, session, p,
                             process_args(session, p, getattr(args, "tuner", "watch")))
        ready = session.file("status.ready")
        procs["status"] = start(bus, session, "status",
                                ["--config", session.config, "--follow", "--idle-timeout", "60",
                                 "--ready-file", ready],
                                tool="ffrig-status", host="lab" if bus.hosts else "controller",
                                pipe=True)
        got_ready = wait_ready(ready, 10, procs["status"])
        # A process that failed at start is the cause of whatever else went wrong: named first,
        # with its own message (its stderr, passed through).
        dead = first_dead(procs, processes)
        if dead:
            died = dead
            raise process_died(session, dead, procs[dead], "failed at start")
        if got_ready is None:
            if procs["status"].poll() is not None:
                raise process_died(session, "status", procs["status"], "failed at start")
            raise RigError("ffrig-status did not get ready within 10 s")
        if args is not None and view.wanted(args):
            view.start_view(args, bus, session, procs, host="lab" if bus.hosts else "controller")
        procs["controller"] = start(bus, session, "controller", process_args(session, "controller"))
        pending = ""
        while True:
            pending = relay(procs["status"].stdout, pending)
            if procs["controller"].poll() is not None:
                break
            dead = first_dead(procs, processes)
            if dead:
                died = dead
                raise process_died(session, dead, procs[dead],
                                   "died during the session; stopping everything")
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
            raise process_died(session, "controller", procs["controller"], "failed")
        return code

    code, codes = run_then_tear_down(session_body, procs, bus, SIGNALS)
    unclean = {p: c for p, c in codes.items()
               if p in layout.PROCESSES and p != died and c not in (0, None) and code == 0}
    if unclean:
        say(f"rig: processes that did not stop cleanly: {unclean}")
        code = 1
    return code


def session_report(session, code):
    """(session.json, the exit code): the report of the session's folder, None if none."""
    if not os.path.exists(session.file("session.lcmlog")):
        say("rig: no session report: the logger wrote no session.lcmlog")
        return None, code or 1
    try:
        report, figures = report_and_plot(session.dir)
    except RigError as e:
        say(f"rig: no session report: {e}")
        return None, code or 1
    return (report, figures), code


def evaluate_frozen(args, bus, session, report):
    """The --evaluate-on sessions (evaluate.py); True if every one ran complete."""
    rows = []
    for file in args.evaluate_on:
        ev = evaluation_args(args, session.dir, report, file)
        sub = Session(ev, "evaluate")
        sub.write_config(ev, bus)
        say(f"rig: frozen evaluation on {file}: theta = {final_theta(report)}; session {sub.dir}")
        code = run_processes(sub, bus, ["plant", "logger"])
        got, code = session_report(sub, code)
        row = evaluation_row(file, sub.dir, got[0] if got else None)
        row["evaluated"] = row["evaluated"] and code == 0
        say_evaluation(row)
        rows.append(row)
        if code == 130:
            break
    add_to_report(session.dir, rows)
    return len(rows) == len(args.evaluate_on) and all(r["evaluated"] for r in rows)


def cmd_demo(args):
    t_start = time.monotonic()
    bus = Bus(args.netns, args.hosts, args.host_bus)
    bus.check_privileges("demo")  # before a build: a user without root learns it at once
    ensure_built(args)
    need_binaries()
    method = settings(args.config, command_line_overrides(args))["tuning"]["method"]
    for file in args.evaluate_on:  # a bad reference file is refused before anything starts
        if not os.path.isfile(file):
            raise RigError(f"--evaluate-on {file}: no such file")
        settings(file)
    session = Session(args, method)  # sessions/<date>-<time>-<method>
    session.write_config(args, bus)
    s = session.settings
    axes = multi_axis.axis_names(s)
    if axes:  # a multi-axis stage: a controller and a logger per axis (multi_axis.py)
        return multi_axis.demo(session, bus, axes, args.tuner)
    say(f"rig: {s['rig']['tasks']} tasks, method {s['tuning']['method']}, "
        f"{s['controller']['clock']}, on {bus.where()}; session {session.dir}")
    say_feedback(s)
    code = run_processes(session, bus, layout.PROCESSES[:-1], args)
    got, code = session_report(session, code)
    if got is None:
        return code
    report, figures = got
    say_report(report, session.dir, figures, time.monotonic() - t_start)
    say_warnings_and_failures(report)
    if not session_ok(report):  # nothing tuned, or an update failed
        code = code or 1
    if args.evaluate_on and code == 0:
        if not evaluate_frozen(args, bus, session, report):
            code = 1
    elif args.evaluate_on:
        say("rig: no frozen evaluation: the session did not tune")
    say(f"rig: {report['outcome']}")  # the last line says whether the session tuned
    return code
