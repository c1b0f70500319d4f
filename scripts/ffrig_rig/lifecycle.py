"""`scripts/rig up`, `down` and `status`: a rig left running in the background, its state
(bus, session, pids) in $FFRIG_STATE_DIR (default /tmp/ffrig-rig)."""
import json
import os
import signal
import subprocess
import sys
import time

from . import layout, records
from .bus import Bus
from .errors import RigError, say
from .outcome import say_feedback
from .processes import died, ensure_built, first_dead, need_binaries, process_args, start, stop
from .session import Session
from . import mimo_status, multi_axis, view


def state_path(name):
    return os.path.join(layout.STATE_DIR, f"{name}.json")


def load_state(name, required=True):
    try:
        with open(state_path(name)) as f:
            return json.load(f)
    except OSError:
        if required:
            raise RigError(f"no rig is up as {name!r} (scripts/rig up --netns {name})")
        return None


def cmd_up(args):
    bus = Bus(args.netns, args.hosts, args.host_bus)
    bus.check_privileges("up")  # before a build: a user without root learns it at once
    ensure_built(args)
    need_binaries()
    name = "host" if args.host_bus else args.netns
    if load_state(name, required=False):
        raise RigError(f"a rig is already up as {name!r}: scripts/rig status / down")
    session = Session(args, "up")
    session.write_config(args, bus)
    say_feedback(session.settings)
    wanted = [p for p in layout.PROCESSES if p not in (args.without or [])]
    axes = multi_axis.axis_names(session.settings)
    procs = {}
    try:
        bus.create()
        if axes:  # a multi-axis stage: a logger and a controller per axis (multi_axis.py)
            multi_axis.start_all(session, bus, axes, procs, args.without or [], args)
            wanted = []
        for p in wanted:
            if p == "controller" and view.wanted(args):  # the page sees the session from task 0
                view.start_view(args, bus, session, procs,
                                host="lab" if bus.hosts else "controller")
            procs[p] = start(bus, session, p, process_args(session, p, args.tuner))
        if view.wanted(args) and "view" not in procs and not axes:  # --without controller
            view.start_view(args, bus, session, procs, host="lab" if bus.hosts else "controller")
        time.sleep(0.5)
        dead = first_dead(procs, [p for p in wanted if p != "controller"])
        if dead:
            raise died(session, dead, procs[dead], "did not stay up")
    except BaseException:
        stop(procs)
        bus.destroy()
        raise
    os.makedirs(layout.STATE_DIR, exist_ok=True)
    with open(state_path(name), "w") as f:
        json.dump({"bus": bus.to_state(), "session": session.dir, "config": session.config,
                   "url": bus.url, "pids": {p: q.pid for p, q in procs.items()}, "axes": axes},
                  f, indent=1)
    say(f"rig: up as {name!r} ({', '.join(procs)}); session {session.dir}")
    say("rig: scripts/rig status | spy | replay LOG | down" +
        (f" (with --netns {name})" if name != "ffrig" else ""))
    return 0


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return False


def cmd_down(args):
    name = "host" if args.host_bus else args.netns
    state = load_state(name, required=False)
    if state is None:
        bus = Bus(args.netns, host_bus=args.host_bus)
        for hosts in (False, True):
            bus.hosts = hosts
            if bus.exists():
                bus.destroy()
                say(f"rig: no record of a rig {name!r}; removed its namespaces")
                return 0
        say(f"rig: no rig is up as {name!r}")
        return 0
    bus = Bus.from_state(state["bus"])
    pids = state["pids"]
    for p, pid in pids.items():
        if alive(pid):
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + 5
    while any(alive(pid) for pid in pids.values()) and time.monotonic() < deadline:
        time.sleep(0.05)
    for p, pid in pids.items():
        if alive(pid):
            say(f"rig: ffrig-{p} (pid {pid}) ignored SIGTERM for 5 s: killed")
            os.kill(pid, signal.SIGKILL)
    bus.destroy()
    os.remove(state_path(name))
    say(f"rig: down; the session folder stays: {state['session']}")
    return 0


def finished_session(folder):
    """What the controller's summary (controller.json) says of a session it finished, or None
    if it did not finish it (it is still running, or was killed)."""
    try:
        summary = records.load_in(folder, "controller")
    except OSError:
        return None
    except records.RecordError as e:
        say(f"  {e}")
        return None
    if not summary.get("finished"):
        return None
    return (f"{'complete' if summary.get('complete') else 'stopped early'}, "
            f"{summary.get('tasks_run', 0)} tasks run, {summary.get('updates_applied', 0)} "
            "updates applied")


def last_task_line(t):
    """The last index.json entry in words. An entry the logger adopted after a restart (its
    .part file: the logger never saw the task start) has no theta and no counts."""
    usable = "usable" if t["usable"] else "unusable: " + t["reason"]
    if "theta" not in t:
        return (f"last logged task {t['task']}: {t['file']}, no task start logged "
                f"({t['problem']}), {usable}")
    return (f"last logged task {t['task']}: theta {t['theta']}, servo samples "
            f"{t['servo_samples']}/{t['samples']}, missing {t['missing']}, {usable}")


def index_lines(folder):
    """What `rig status` says of the session's index.json: its last entry, or what is wrong with
    the file; nothing before the logger wrote it."""
    try:
        index = records.load_in(folder, "index")
    except OSError:
        return []
    except records.RecordError as e:
        return [str(e)]
    return [last_task_line(index["tasks"][-1])] if index["tasks"] else []


def cmd_status(args):
    name = "host" if args.host_bus else args.netns
    state = load_state(name)
    bus = Bus.from_state(state["bus"])
    cmd = bus.prefix("lab" if bus.hosts else "controller") + [
        layout.program("ffrig-status"), "--config", state["config"], "--wait", str(args.wait)]
    if state.get("axes"):  # a multi-axis rig: a line per axis (mimo_status.py)
        if not args.json:
            process_lines(state)
        return mimo_status.status(state, cmd, alive, args.json)
    process_lines(state)
    for line in index_lines(state["session"]):
        say(f"  {line}")
    # A controller that ran its session and exited is finished, not missing: a normal state.
    pid = state["pids"].get("controller")
    done = finished_session(state["session"]) if pid is not None and not alive(pid) else None
    if done:
        say(f"  session finished: {done}")
        cmd += ["--finished", f"controller={done}"]
    if args.json:
        cmd.append("--json")
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    if p.returncode == 2:
        sys.stderr.write(p.stderr)
    return p.returncode


def process_lines(state):
    say(f"session {state['session']}")
    for p, pid in state["pids"].items():
        say(f"  ffrig-{p:<11} pid {pid:<8} {'alive' if alive(pid) else 'not running'}")
