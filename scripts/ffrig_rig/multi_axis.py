"""`scripts/rig demo` on a multi-axis config ([[axes]] of two or more, issue 26): one ffrig-plant
for the coupled stage, a ffrig-logger and a ffrig-controller per axis (--axis NAME, each on its
axis's bus, its task files in the session's subfolder of its name), one ffrig-tuner --watch that
tunes every axis's theta from the axes' task files of each task. Ends with a line per axis:
its final theta, the last task's rms(e) and how far that is above its lambda; session.json (by
ffrig-report) has the stacked session and "axes"."""
import json
import math
import signal
import time

from .errors import RigError, on_signal, say
from .processes import died, first_dead, run_then_tear_down, start
from .report import report_and_plot
from . import view

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def axis_names(settings):
    """The axes' names of a multi-axis config's settings (ffrig-config --json); [] for a
    one-axis stage (it runs today's rig)."""
    axes = settings.get("axes") or []
    return [a["name"] for a in axes] if len(axes) >= 2 else []


def axis_lambda(settings, name):
    for a in settings.get("axes", []):
        if a["name"] == name:
            return a.get("lambda", settings["noise"]["lambda"])
    return float("nan")


def summary_of(session, axis):
    with open(session.file(f"controller_{axis}.json")) as f:
        return json.load(f)


def axis_line(settings, axis, summary):
    """axis x: 8 tasks, final theta [...], rms(e) of the last task 2.61e-08 m = 1.04 lambda."""
    tasks = summary.get("tasks", [])
    lam = axis_lambda(settings, axis)
    if not tasks:
        return f"axis {axis}: no task ran"
    rms = tasks[-1]["error_rms"]
    ratio = rms / lam if lam and not math.isnan(lam) else float("nan")
    return (f"axis {axis}: {len(tasks)} tasks, {summary.get('updates_applied', 0)} updates "
            f"applied, final theta {summary.get('final_theta')}, rms(e) of the last task "
            f"{rms:.3g} m = {ratio:.3g} lambda ({lam:.3g} m)")


def controller_hosts(bus, axes):
    """--hosts: each axis's controller on a host of its own (the launcher's network namespaces
    NAME-controller-AXIS on the bridge); else all on the controller's."""
    hosts = {a: f"controller-{a}" if bus.hosts else "controller" for a in axes}
    if bus.hosts:
        bus.extra_hosts = [hosts[a] for a in axes]
    return hosts


def start_all(session, bus, axes, procs, without=(), args=None):
    """Into `procs`: the plant, the tuner (`args.tuner`: "watch", the task files, or "live", each
    axis's servo samples) and a logger per axis, then (once those stayed up) a controller per
    axis, each axis's controller on its host (controller_hosts); none of the processes `without`
    names (`scripts/rig up --without controller --without plant`: a replay's rig); with `args`
    asking for --view, a page per axis before the controllers start (so that it sees task 0)."""
    cfg = session.config
    controller_host = controller_hosts(bus, axes)
    if "plant" not in without:
        procs["plant"] = start(bus, session, "plant", ["--config", cfg])
    if "tuner" not in without:
        tuner = getattr(args, "tuner", None) or "watch"
        procs["tuner"] = start(bus, session, "tuner", ["--config", cfg, "--" + tuner, "--json-out",
                                                       session.file("tuner.jsonl")])
    for a in axes if "logger" not in without else []:
        procs[f"logger_{a}"] = start(bus, session, f"logger_{a}",
                                     ["--config", cfg, "--axis", a, "--dir", session.dir],
                                     tool="ffrig-logger", host="logger")
    time.sleep(0.5)
    dead = first_dead(procs, list(procs))
    if dead:
        raise died(session, dead, procs[dead], "failed at start")
    if args is not None and view.wanted(args):
        view.start_axis_views(args, bus, session, procs, axes,
                              host="lab" if bus.hosts else "controller")
    for a in axes if "controller" not in without else []:
        procs[f"controller_{a}"] = start(
            bus, session, f"controller_{a}",
            ["--config", cfg, "--axis", a, "--summary", session.file(f"controller_{a}.json")],
            tool="ffrig-controller", host=controller_host[a])


def axis_url(url, axis):
    """Axis `axis`'s bus (axis_bus_url, rig/include/ffrig/rig/bus_url.hpp): the URL's group at
    port + 4 axis."""
    if axis == 0 or not url.startswith("udpm://"):
        return url
    address, _, options = url[len("udpm://"):].partition("?")
    group, _, port = address.rpartition(":") if ":" in address else (address, "", "7667")
    url_of_axis = f"udpm://{group or '239.255.76.67'}:{int(port) + 4 * axis}"
    return url_of_axis + (f"?{options}" if options else "")


def run_multi_axis(session, bus, axes, timeout=600, args=None):
    """Plant, tuner, a logger per axis, then a controller per axis, until every controller
    ends; everything stopped. Returns the exit code (0: every controller exited 0 and every
    process stopped cleanly)."""
    procs = {}
    for sig in SIGNALS:
        signal.signal(sig, on_signal)

    def session_body():
        bus.create()
        start_all(session, bus, axes, procs, args=args)
        controllers = [f"controller_{a}" for a in axes]
        deadline = time.monotonic() + timeout
        while any(procs[c].poll() is None for c in controllers):
            others = [p for p in procs if p not in controllers]
            dead = first_dead(procs, others)
            if dead:
                raise died(session, dead, procs[dead], "died during the session")
            if time.monotonic() > deadline:
                raise RigError(f"the controllers did not end within {timeout} s")
            time.sleep(0.1)
        failed = [c for c in controllers if procs[c].returncode != 0]
        if failed:
            raise died(session, failed[0], procs[failed[0]], "failed")
        return 0

    code, codes = run_then_tear_down(session_body, procs, bus, SIGNALS)
    unclean = {p: c for p, c in codes.items() if c not in (0, None) and code == 0}
    if unclean:
        say(f"rig: processes that did not stop cleanly: {unclean}")
        code = 1
    return code


def demo(session, bus, axes, args=None):
    """The multi-axis demo: the session, then a line per axis (the last line of all)."""
    s = session.settings
    controller_hosts(bus, axes)  # before bus.where() counts the hosts
    say(f"rig: {len(axes)} axes ({', '.join(axes)}), {s['rig']['tasks']} tasks, method "
        f"{s['tuning']['method']}, {s['controller']['clock']}, on {bus.where()}; session "
        f"{session.dir}")
    code = run_multi_axis(session, bus, axes, args=args)
    # session.json: ffrig-report on the session folder, each axis's folder reported and the
    # axes stacked, "axes" per axis (lab/include/ffrig/lab/mimo_session_report.hpp).
    try:
        report, figures = report_and_plot(session.dir)
        say(f"rig: session.json: {report['outcome']}")
        say(f"rig: wrote {session.file('session.json')} and {figures}")
    except (RigError, OSError, ValueError, KeyError) as e:
        say(f"rig: no session report: {e}")
        code = code or 1
    for a in axes:
        try:
            say(axis_line(s, a, summary_of(session, a)))
        except (OSError, ValueError, KeyError) as e:
            say(f"axis {a}: no summary ({e})")
            code = code or 1
    return code
