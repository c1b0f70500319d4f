"""`scripts/rig replay SESSION` of a multi-axis session folder (issue 26): every axis's task
files (SESSION/NAME/task_NNNN.lcmlog) onto each axis's own bus (the URL's port + 4 a), task by
task in the session's order, the axes of one task played together (one lcm-logplayer per axis,
started at once), so that a tuner, a logger or lcm-spy on those buses sees what the session
saw. What cannot be replayed is refused before anything is played, with the reason: a session
whose axes are not the rig's, a task some axis did not log, a one-axis log on a multi-axis rig
and the other way round."""
import os
import re
import subprocess

from . import layout
from .errors import RigError, say
from .multi_axis import axis_names, axis_url
from .session import settings

TASK_FILE = re.compile(r"task_(\d+)\.lcmlog")


def session_axes(path):
    """The axes of a multi-axis session folder (its rig.toml's [[axes]]), [] for anything
    else (a task file, a one-axis session folder)."""
    config = os.path.join(path, "rig.toml")
    if not os.path.isdir(path) or not os.path.isfile(config):
        return []
    return axis_names(settings(config))


def refuse_mismatch(path, axes, state):
    """RigError if the session folder at `path` (its axes `axes`, [] for one axis) cannot be
    played into the rig that is up (`state`, None if none is recorded)."""
    rig_axes = (state or {}).get("axes") or []
    where = f"the rig up in {state['bus']['name']!r}" if state else "the bus"
    if rig_axes and not axes:
        raise RigError(
            f"{path}: a one-axis log, and {where} has {len(rig_axes)} axes "
            f"({', '.join(rig_axes)}): give the multi-axis session folder (its "
            f"{'/, '.join(rig_axes)}/ task files of every task are played together)")
    if axes and state and not rig_axes:
        raise RigError(
            f"{path}: a session of {len(axes)} axes ({', '.join(axes)}), and {where} has one: "
            f"start it with `scripts/rig up --config {os.path.join(path, 'rig.toml')}`")
    if axes and rig_axes and axes != rig_axes:
        raise RigError(
            f"{path}: its axes {', '.join(axes)} are not the rig's {', '.join(rig_axes)} (in "
            "order: axis a plays on the bus at port + 4 a)")


def task_plan(path, axes):
    """[(task, {axis: its task file})] in task order; RigError naming every task some axis did
    not log (the tuner stacks the axes' files of a task: a task short of one is no task)."""
    found = {}
    for a in axes:
        folder = os.path.join(path, a)
        names = os.listdir(folder) if os.path.isdir(folder) else []
        for n in names:
            m = TASK_FILE.fullmatch(n)
            if m:
                found.setdefault(int(m.group(1)), {})[a] = os.path.join(folder, n)
    if not found:
        raise RigError(f"{path}: no task_NNNN.lcmlog in its axes' folders "
                       f"({', '.join(a + '/' for a in axes)})")
    short = [f"task {j} has no file of axis {', '.join(a for a in axes if a not in files)}"
             for j, files in sorted(found.items()) if len(files) != len(axes)]
    if short:
        raise RigError(f"{path}: cannot be replayed: {'; '.join(short)}")
    return sorted(found.items())


def resealed(f, axis, state, as_is):
    """The file to play: `f` re-signed for the rig's session (ffrig-key reseal, which checks
    every event first), or `f` itself with --as-is or when no rig's config is known."""
    if not state or as_is:
        return f
    out = os.path.join(layout.STATE_DIR, f"replay-{os.getpid()}-{axis}.lcmlog")
    p = subprocess.run([layout.program("ffrig-key"), "reseal", f, out, "--config",
                        state["config"]], capture_output=True, text=True)
    if p.returncode != 0:
        raise RigError(f"cannot re-sign {f} for the rig's session: {p.stderr.strip()}")
    return out


def replay(args, bus, state, axes, host, channels):
    """Plays the session folder args.log; 0, or RigError naming the file lcm-logplayer failed."""
    plan = task_plan(args.log, axes)
    url = state["url"] if state else bus.url
    for task, files in plan:
        played = {a: resealed(files[a], a, state, args.as_is) for a in axes}
        say(f"rig: replaying task {task} of {len(axes)} axes ({channels}) at {args.speed}x: "
            + ", ".join(f"{a} on {axis_url(url, i)}" for i, a in enumerate(axes)))
        players = {a: subprocess.Popen(bus.prefix(host) + [
            "lcm-logplayer", f"--speed={args.speed}", f"--regexp={channels}",
            f"--lcm-url={axis_url(url, i)}", played[a]]) for i, a in enumerate(axes)}
        codes = {a: p.wait() for a, p in players.items()}
        for a in axes:
            if played[a] != files[a]:
                os.unlink(played[a])
        bad = [a for a in axes if codes[a] != 0]
        if bad:
            raise RigError(f"lcm-logplayer exited {codes[bad[0]]} on {files[bad[0]]}")
    return 0
