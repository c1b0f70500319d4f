"""What the multi-axis rig is held to (issue 26): the real `ffrig-session` on the same config,
its session record (--session-json). One reference for the rig's theta sequence: the engine's
MimoSession, whose guard (core/mimo_guard, check_mimo_update) decides per axis as the rig's
controllers do."""
import json
import os
import re

import rig


def session_record(work, config, name="inprocess.json"):
    """ffrig-session --config CONFIG --session-json FILE; the record, every task's stacked theta
    (theta_hex) and each axis's decision per update in it."""
    path = work.file(name)
    p = rig.run([os.path.join(rig.BIN, "ffrig-session"), "--config", config,
                 "--session-json", path], timeout=180)
    rig.check(p.returncode == 0, f"ffrig-session ran the config ({p.stderr.strip()})")
    with open(path) as f:
        return json.load(f)


def applied_per_axis(record):
    """{axis: the updates its guard applied} over the record's tasks (one decision per axis)."""
    names = [a["name"] for a in record["axes"]]
    applied = {a: 0 for a in names}
    for t in record["tasks"]:
        for a, d in zip(names, t.get("decisions", [])):
            applied[a] += 1 if d["accepted"] else 0
    return applied


def stacked_order(record):
    """(axis, index in its row) of each parameter of the stacked theta, from the record's
    per-axis theta_names: each axis's controller runs its row in this order."""
    where = {}
    for a in record["axes"]:
        for i, n in enumerate(a["theta_names"]):
            where[n] = (a["name"], i)
    return [where[n] for n in record["theta_names"]]


def stack(record, rows):
    """The axes' rows ({axis: [hex, ...]}) put back in the stacked theta's order."""
    return " ".join(rows[a][i] for a, i in stacked_order(record))


def stage_config(work, source, tasks, clock="lockstep", tuning="", controller="", extra=""):
    """The multi-axis config at `source` (relative to the source tree) with `tasks` tasks, the
    test's key and session id, `clock`, the logger's folder work/log; `tuning` lines go into its
    [tuning] table, `controller` lines into [controller], `extra` (tables) at the end. Returns
    (config path, axis names)."""
    with open(os.path.join(rig.SOURCE, source)) as f:
        text = f.read()
    axes = re.findall(r'^\[\[axes\]\]\s*\nname\s*=\s*"([A-Za-z0-9_]+)"', text, re.M)
    rig.check(len(axes) >= 2, f"{source} has {len(axes)} axes: {axes}")
    text = re.sub(r"^tasks\s*=\s*\d+", f"tasks = {tasks}", text, flags=re.M)
    if tuning:
        text = re.sub(r"^\[tuning\]\s*\n", "[tuning]\n" + tuning + "\n", text, count=1, flags=re.M)
    # The process sections after the stage's tables (a TOML table may follow an array of tables).
    config = work.config(text + f"""
[lcm]
key_file = "{work.key()}"
session_id = "{rig.SESSION_ID}"

[controller]
theta_timeout = 30.0
clock = "{clock}"
{controller}

[logger]
dir = "{work.file('log')}"
{extra}""")
    return config, axes


def axis_url(a):
    """Axis a's bus: the rig's URL at port + 4a (axis_bus_url)."""
    m = re.match(r"(udpm://[0-9.]+:)([0-9]+)(.*)", rig.URL)
    return f"{m.group(1)}{int(m.group(2)) + 4 * a}{m.group(3)}"


def start_stage(work, config, axes, tuner="watch"):
    """The plant, the tuner (--watch: the task files; --live: each axis's servo samples) and a
    logger per axis."""
    procs = {"plant": rig.start(work, "ffrig-plant", "--config", config),
             "tuner": rig.start(work, "ffrig-tuner", "--config", config, "--" + tuner)}
    for a in axes:
        procs["logger_" + a] = rig.Process(work, "logger_" + a, [
            os.path.join(rig.BIN, "ffrig-logger"), "--config", config, "--axis", a])
    return procs


def start_controller(work, config, a, env=None):
    return rig.Process(work, "controller_" + a, [
        os.path.join(rig.BIN, "ffrig-controller"), "--config", config, "--axis", a,
        "--summary", work.file(f"controller_{a}.json")], env)


def finish(work, procs, controllers, tasks, timeout=240):
    """Waits for every axis's controller to end the session (exit 0), stops the rest; returns
    each axis's controller.json, every one complete with `tasks` tasks."""
    for a, c in controllers.items():
        code = c.wait(timeout)
        if code != 0:
            c.dump()
        rig.check(code == 0, f"controller of axis {a} finished the session and exited 0")
    rig.stop_all(procs)
    summaries = {}
    for a in controllers:
        with open(work.file(f"controller_{a}.json")) as f:
            summaries[a] = json.load(f)
        rig.check(summaries[a]["complete"] and len(summaries[a]["tasks"]) == tasks,
                  f"axis {a}: complete, {tasks} tasks")
    return summaries


def axis_indexes(work, axes):
    """{axis: its logger's index.json}: the session folder holds a folder per axis."""
    indexes = {}
    for a in axes:
        with open(os.path.join(work.file("log"), a, "index.json")) as f:
            indexes[a] = json.load(f)
    return indexes


def check_thetas(expected, summaries):
    """Every task's theta and the final theta of the axes (their rows stacked) == ffrig-session's,
    bit for bit, and each axis's guard applied what the engine's applied."""
    def stacked(key, j=None):
        return stack(expected, {
            a: (s["tasks"][j][key] if j is not None else s[key]).split()
            for a, s in summaries.items()})
    for j, e in enumerate(expected["tasks"]):
        rig.check(stacked("theta_hex", j) == e["theta_hex"],
                  f"task {j}: the axes' theta {stacked('theta_hex', j)} == ffrig-session's "
                  f"{e['theta_hex']}")
    rig.check(stacked("final_theta_hex") == expected["final_theta_hex"],
              f"final theta == ffrig-session's {expected['final_theta_hex']}")
    updates = applied_per_axis(expected)
    for a, s in summaries.items():
        applied = sum(1 for t in s["tasks"] for d in t.get("decisions", []) if d["accepted"])
        rig.check(applied == updates[a], f"axis {a}: {applied} updates applied, ffrig-session's "
                  f"guard {updates[a]}")


def check_verdict(work, config, expected, summaries):
    """The stop rule's verdict of the rig == ffrig-session's: each axis's controller (it tests the
    stacked update) and session.json of ffrig-report on the session folder."""
    want = expected.get("converged_after")
    for a, s in summaries.items():
        got = s["converged_after"]
        rig.check((got if got >= 0 else None) == want,
                  f"axis {a}'s controller: converged after {got}, ffrig-session's {want}")
    p = rig.run([os.path.join(rig.BIN, "ffrig-report"), work.file("log"), "--config", config],
                timeout=120)
    rig.check(p.returncode in (0, 1), f"ffrig-report made the report ({p.stderr.strip()})")
    with open(os.path.join(work.file("log"), "session.json")) as f:
        report = json.load(f)
    rig.check(report["converged"] == expected["converged"] and
              report.get("converged_after") == want,
              f"session.json: converged {report['converged']} after "
              f"{report.get('converged_after')}, ffrig-session's {expected['converged']} after "
              f"{want} ({report['outcome']})")
    return report


def check_rig_equals_session(expected, summaries, indexes, tasks):
    """The rig's session (each axis's controller summary and logger index, {axis: ...}) held to
    ffrig-session's record `expected`: every task's theta and the final theta (the axes' rows
    stacked) bit for bit, each axis's guard applying what the engine's applies (at least 2
    updates), every task file complete, no heap call in any loop. `summaries` are finish()'s,
    which has checked that every axis completed its tasks."""
    check_thetas(expected, summaries)
    updates = applied_per_axis(expected)
    for a, s in summaries.items():
        rig.check(updates[a] >= 2, f"axis {a}: ffrig-session's guard applied {updates[a]} >= 2")
        index = indexes[a]
        rig.check(all(t["complete"] and t["missing"] == 0 for t in index["tasks"]) and
                  len(index["tasks"]) == tasks, f"axis {a}: every task file complete")
        for t in s["tasks"]:
            rig.check(t["loop_allocations"] == 0,
                      f"axis {a} task {t['task']}: no heap call in the loop")
