"""The rig's JSON files, read as their schemas (schemas/*.schema.json) say: index.json (the
logger's), controller.json (the controller's summary), session.json (ffrig-report's). Every reader
of those files in the launcher and the benches goes through here, so that a file that does not
hold what its schema says is named with what is wrong and where, not half-read."""
import json
import os

from . import layout
from .errors import RigError

KINDS = ("index", "controller", "session")
STATUS_COMPLETE, STATUS_PLANT_SILENT, STATUS_SHUTDOWN = 0, 1, 2  # task_end_t.lcm (test_records.py)
STATUS_NO_TASK_END = -1  # controller.json only; index.json says "no task end", session.json null

_validators = {}


class RecordError(RigError):
    """A file that is not what its schema says (or not JSON)."""


def schema_path(kind):
    return os.path.join(layout.SCHEMAS, f"{kind}.schema.json")


def validator(kind):
    """The Draft 2020-12 validator of schemas/KIND.schema.json (loaded once)."""
    if kind not in _validators:
        try:
            import jsonschema
        except ImportError:
            raise RigError("python3-jsonschema is missing: " + layout.SETUP_HINT) from None
        with open(schema_path(kind)) as f:
            schema = json.load(f)
        _validators[kind] = jsonschema.Draft202012Validator(schema)
    return _validators[kind]


def problems(kind, data):
    """What is wrong with `data` as a KIND file: one line per error, with its JSON path
    ("tasks/3/theta: ..."); [] if it is valid."""
    out = []

    def order(e):  # by path; an index and a key never compare
        return [(isinstance(p, str), p) for p in e.absolute_path]

    for e in sorted(validator(kind).iter_errors(data), key=order):
        where = "/".join(str(p) for p in e.absolute_path) or "(top)"
        out.append(f"{where}: {e.message}")
    return out


def check(kind, data, path):
    """`data` if it is a valid KIND file, else RecordError naming `path` and the first errors."""
    found = problems(kind, data)
    if found:
        more = f" (and {len(found) - 3} more)" if len(found) > 3 else ""
        raise RecordError(f"{path}: not a valid {kind}.json ({schema_path(kind)}): "
                          + "; ".join(found[:3]) + more)
    return data


def load(kind, path):
    """The KIND file at `path`, checked against its schema. OSError if it cannot be read;
    RecordError if it is not JSON or not what the schema says."""
    with open(path) as f:
        text = f.read()
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise RecordError(f"{path}: not JSON: {e}") from None
    return check(kind, data, path)


def load_in(folder, kind):
    """FOLDER/KIND.json (index.json, controller.json, session.json), checked."""
    return load(kind, os.path.join(folder, f"{kind}.json"))


def task_status(entry):
    """An index, controller or session task entry's status in words."""
    s = entry.get("status")
    return {STATUS_COMPLETE: "complete", STATUS_PLANT_SILENT: "stopped: plant silent",
            STATUS_SHUTDOWN: "stopped: shutdown"}.get(s, "no task end")
