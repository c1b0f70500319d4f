"""`scripts/rig demo --evaluate-on B.toml[,C.toml]`: after the tuning session, the session's final
theta runs one task on each file's reference, frozen (README, "Task flexibility, against ILC"):
a session of its own in a subfolder of the tuning session, with [controller] frozen = true,
[tuning] theta_init = the final theta (bit for bit) and the file's [reference], every key of it
(defaults included, as ffrig-session --evaluate-on reads the file), all passed as --set. No tuner
runs: the controller waits for the plant and the logger only."""
import argparse
import json
import os

from . import records
from .errors import RigError, say
from .session import settings, toml_str


def toml_value(v):
    """A JSON value from ffrig-config --json as TOML: floats as repr (shortest round trip)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return toml_str(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise RigError(f"cannot pass {v!r} as a --set value")


def frozen_overrides(theta, reference):
    """The --set overrides of a frozen evaluation with `theta` on `reference` (a [reference]
    table in effect, from ffrig-config --json)."""
    out = ["controller.frozen=true",
           f"tuning.theta_init={toml_value(theta)}",
           'controller.wait_for=["plant", "logger"]']
    return out + [f"reference.{k}={toml_value(v)}" for k, v in sorted(reference.items())]


def final_theta(report):
    """The tuning session's final theta, bit for bit (from its hex digits)."""
    return [float.fromhex(h) for h in report["final_theta_hex"].split()]


def evaluation_args(args, tuned_dir, tuned_report, file):
    """The args of the frozen session on `file`'s reference after the session in `tuned_dir`
    (whose report is `tuned_report`): its config is that session's rig.toml with the overrides."""
    if not os.path.isfile(file):
        raise RigError(f"--evaluate-on {file}: no such file")
    reference = settings(file)["reference"]
    name = os.path.splitext(os.path.basename(file))[0]
    ev = argparse.Namespace(**vars(args))
    ev.config = os.path.join(tuned_dir, "rig.toml")
    ev.session = os.path.join(tuned_dir, f"evaluate-{name}")
    ev.tasks, ev.seed, ev.method, ev.realtime = 1, None, None, False
    ev.set = frozen_overrides(final_theta(tuned_report), reference)
    return ev


def evaluation_row(file, folder, report):
    """session.json's line for one evaluation; says why if it did not run complete."""
    row = {"reference_file": os.path.abspath(file), "session": folder,
           "evaluated": bool(report and report.get("evaluated"))}
    if report is not None:
        task = report["tasks"][0] if report["tasks"] else {}
        row.update({"outcome": report["outcome"], "theta_hex": task.get("theta_hex"),
                    "rms_e": report["evaluation_rms_e"],
                    "max_abs_e": report["evaluation_max_abs_e"]})
    return row


def say_evaluation(row):
    if row["evaluated"]:
        say(f"rig: frozen on {os.path.basename(row['reference_file'])}: rms(e) = "
            f"{row['rms_e']:.3e} m  max|e| = {row['max_abs_e']:.3e} m  ({row['session']})")
    else:
        say(f"rig: frozen on {os.path.basename(row['reference_file'])}: NOT evaluated: "
            f"{row.get('outcome', 'no report')} ({row['session']})")


def add_to_report(session_dir, rows):
    """session.json gets "evaluations": the rows (the launcher's, not ffrig-report's: a report
    made again from the folder alone leaves them out; each evaluation has its own session.json
    in its subfolder)."""
    path = os.path.join(session_dir, "session.json")
    report = records.load("session", path)
    report["evaluations"] = rows
    records.check("session", report, path)  # the rows are the schema's "evaluation"
    with open(path + ".tmp", "w") as f:
        f.write(json.dumps(report, indent=1) + "\n")
    os.replace(path + ".tmp", path)
