"""`scripts/rig status` on a multi-axis rig (issue 26): ffrig-status listens on every axis's bus
at once (port + 4 a); the plant and the tuner, which beat on every bus, get a line each, and each
axis a line of its own: its bus, its controller's and logger's heartbeats, the task, the late
ticks of its last task end, θ of its row by name (its entries' parameters), its last logged
task. A controller that ran its session and exited shows as finished, with its summary's
numbers (controller_NAME.json). --json prints one object with "axes"."""
import json
import os
import subprocess
import sys

from . import records
from .errors import say
from .mimo_figures import entries_of
from .multi_axis import axis_url

SHARED = ("plant", "tuner")  # one process, heard on every axis's bus


def row_names(config, axis):
    """Axis `axis`'s θ row by name: the parameters of the entries that feed its drive, in the
    file's order (the controller's row, mimo_session_report's theta_names of the axis)."""
    return [p for d, _, params in entries_of(config) if d == axis for p in params]


def controller_summary(session_dir, axis, finished=True):
    """controller_NAME.json as the axis's controller last wrote it (after each task), None if
    there is none yet, or (`finished`) if it does not say the session is over."""
    try:
        summary = records.load(
            "controller", os.path.join(session_dir, f"controller_{axis}.json"))
    except (OSError, records.RecordError):
        return None
    return summary if summary.get("finished") or not finished else None


def finished_words(summary):
    return (f"{'complete' if summary.get('complete') else 'stopped early'}, "
            f"{summary.get('tasks_run', 0)} tasks run, {summary.get('updates_applied', 0)} "
            "updates applied")


def last_logged(session_dir, axis):
    try:
        tasks = records.load_in(os.path.join(session_dir, axis), "index")["tasks"]
    except (OSError, records.RecordError):
        return None
    return tasks[-1] if tasks else None


def listen(state, cmd, alive):
    """ffrig-status --json on every axis's bus at once: [(code, parsed JSON or None, stderr)]."""
    procs = []
    for i, a in enumerate(state["axes"]):
        extra = []
        summary = controller_summary(state["session"], a)
        pid = state["pids"].get(f"controller_{a}")
        if summary and (pid is None or not alive(pid)):
            extra = ["--finished", f"controller={finished_words(summary)}"]
        procs.append(subprocess.Popen(cmd + ["--json", "--lcm-url", axis_url(state["url"], i)]
                                      + extra, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      text=True))
    out = []
    for p in procs:
        stdout, stderr = p.communicate()
        try:
            heard = json.loads(stdout)
        except json.JSONDecodeError:
            heard = None
        out.append((p.returncode, heard, stderr))
    return out


def beat_words(name, beat, finished):
    if beat is None:
        return f"{name} {'finished: ' + finished if finished else 'no heartbeat'}"
    lost = f", lost {beat['lost']}" if beat["lost"] else ""
    err = f", decode errors {beat['decode_errors']}" if beat["decode_errors"] else ""
    return f"{name} {beat['state']} (task {beat['task']}{lost}{err})"


def axis_record(state, i, axis, heard):
    """What is known of axis `axis`: heard on its bus, its summary if its controller finished,
    its logger's last entry."""
    session = state["session"]
    heard = heard or {}
    summary = controller_summary(session, axis, finished=False)
    done = summary if summary and summary.get("finished") else None
    names = row_names(state["config"], axis)
    procs = heard.get("processes", {})
    end = heard.get("last_task_end")
    # θ of the row: as heard on the bus in the window, else as the controller's summary has it
    # after its last task (final once it finished).
    if heard.get("theta"):
        theta, source = heard["theta"], "in use, heard on the bus"
    elif summary and summary.get("tasks"):
        theta = summary.get("final_theta")
        source = (f"{'final' if done else 'after task ' + str(summary['tasks'][-1]['task'])}, "
                  f"controller_{axis}.json")
    else:
        theta, source = None, None
    late = None
    if end:
        late = {"task": end["task"], "late_ticks": end["overruns"], "from": "bus"}
    elif summary and summary.get("tasks"):
        t = summary["tasks"][-1]
        late = {"task": t["task"], "late_ticks": t["overruns"], "from": "controller summary",
                "late_ticks_all_tasks": sum(x["overruns"] for x in summary["tasks"])}
    return {"name": axis, "url": axis_url(state["url"], i), "theta_names": names,
            "theta": theta, "theta_from": source, "controller": procs.get("controller"),
            "logger": procs.get("logger"),
            "controller_finished": finished_words(done) if done else None,
            "last_task_end": end, "late": late, "last_logged_task": last_logged(session, axis),
            "status": heard}


def axis_line(r):
    parts = [f"bus {r['url']}", beat_words("controller", r["controller"],
                                           r["controller_finished"]),
             beat_words("logger", r["logger"], None)]
    if r["late"]:
        parts.append(f"late ticks {r['late']['late_ticks']} in task {r['late']['task']}")
    if r["theta"] is not None:
        named = ", ".join(f"{n} = {v:.9g}" for n, v in zip(r["theta_names"], r["theta"]))
        parts.append(f"theta ({r['theta_from']}): {named}")
    t = r["last_logged_task"]
    if t:
        usable = "usable" if t["usable"] else "unusable: " + t["reason"]
        parts.append(f"last logged task {t['task']} ({t.get('servo_samples', 0)}/"
                     f"{t.get('samples', 0)} servo samples, {usable})")
    return f"axis {r['name']}: " + "; ".join(parts)


def shared_record(name, state, heard):
    """The plant's or tuner's heartbeat on each axis's bus."""
    beats = {a: (h or {}).get("processes", {}).get(name) for a, h in zip(state["axes"], heard)}
    return {"pid": state["pids"].get(name), "heard_on": [a for a, b in beats.items() if b],
            "heartbeats": beats}


def shared_line(name, r, axes):
    beat = next((b for b in r["heartbeats"].values() if b), None)
    if beat is None:
        return f"{name}: pid {r['pid']}, no heartbeat on any axis's bus"
    lost = sum(b["lost"] for b in r["heartbeats"].values() if b)
    return (f"{name}: pid {beat['pid']} {beat['state']} (task {beat['task']}), heard on "
            f"{len(r['heard_on'])}/{len(axes)} axes' buses ({', '.join(r['heard_on'])}), "
            f"lost {lost}")


def status(state, cmd, alive, as_json):
    """Prints the lines (or the JSON) of a multi-axis rig; returns ffrig-status's worst exit
    code (1: a process that should beat is silent on some axis's bus)."""
    got = listen(state, cmd, alive)
    heard = [h for _, h, _ in got]
    axes = [axis_record(state, i, a, h) for i, (a, h) in enumerate(zip(state["axes"], heard))]
    shared = {n: shared_record(n, state, heard) for n in SHARED}
    code = max(c for c, _, _ in got)
    if as_json:
        print(json.dumps({"session": state["session"], **shared, "axes": axes}))
    else:
        for n in SHARED:
            say(shared_line(n, shared[n], state["axes"]))
        for r in axes:
            say(axis_line(r))
    for c, _, err in got:
        if c == 2:
            sys.stderr.write(err)
    return code
