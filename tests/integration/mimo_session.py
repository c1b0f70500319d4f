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
