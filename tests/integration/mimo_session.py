"""What the multi-axis rig is held to (issue 26): the real `ffrig-session` on the same config,
its session record (--session-json). One reference for the rig's theta sequence: the engine's
MimoSession, whose guard (core/mimo_guard, check_mimo_update) decides per axis as the rig's
controllers do."""
import json
import os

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


def check_rig_equals_session(expected, summaries, indexes, tasks):
    """The rig's session (each axis's controller summary and logger index, {axis: ...}) held to
    ffrig-session's record `expected`: every axis complete, every task's theta and the final
    theta (the axes' rows stacked) bit for bit, each axis's guard applying what the engine's
    applies (at least 2 updates), every task file complete, no heap call in any loop."""
    axes = list(summaries)
    for a in axes:
        rig.check(summaries[a]["complete"] and len(summaries[a]["tasks"]) == tasks,
                  f"axis {a}: complete, {tasks} tasks")

    # Each axis's theta is its row of the stacked theta (its entries in the file's order).
    def stacked(key, j=None):
        return stack(expected, {
            a: (summaries[a]["tasks"][j][key] if j is not None else summaries[a][key]).split()
            for a in axes})

    for j, e in enumerate(expected["tasks"]):
        rig.check(stacked("theta_hex", j) == e["theta_hex"],
                  f"task {j}: the axes' theta {stacked('theta_hex', j)} == ffrig-session's "
                  f"{e['theta_hex']}")
    rig.check(stacked("final_theta_hex") == expected["final_theta_hex"],
              f"final theta == ffrig-session's {expected['final_theta_hex']}")
    updates = applied_per_axis(expected)
    for a in axes:
        applied = sum(1 for t in summaries[a]["tasks"] for d in t.get("decisions", [])
                      if d["accepted"])
        rig.check(applied == updates[a] and applied >= 2,
                  f"axis {a}: {applied} updates applied, ffrig-session's guard {updates[a]}")
        index = indexes[a]
        rig.check(all(t["complete"] and t["missing"] == 0 for t in index["tasks"]) and
                  len(index["tasks"]) == tasks, f"axis {a}: every task file complete")
        for t in summaries[a]["tasks"]:
            rig.check(t["loop_allocations"] == 0,
                      f"axis {a} task {t['task']}: no heap call in the loop")
