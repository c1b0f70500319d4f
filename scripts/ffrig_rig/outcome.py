"""What a session's report says about its updates, on the console: every warning the updates
carried and every update that failed (both also in session.json, counted), before the last line.
The exit code follows the report's "ok": tuned with no failed update (or a frozen evaluation
that ran)."""
from .errors import say

SHOWN = 20  # lines of each list on the console; session.json has them all


def say_warnings_and_failures(report):
    warnings = report.get("warnings", [])
    if warnings:
        say(f"rig: {len(warnings)} warning{'s' if len(warnings) != 1 else ''} from the updates:")
        for w in warnings[:SHOWN]:
            say(f"  task {w['task']} ({w['method']}): {w['warning']}")
        if len(warnings) > SHOWN:
            say(f"  ... {len(warnings) - SHOWN} more in session.json (\"warnings\")")
    failed = report.get("failed_updates", [])
    if failed:
        say(f"rig: {len(failed)} update{'s' if len(failed) != 1 else ''} failed:")
        for f in failed[:SHOWN]:
            say(f"  task {f['task']}: {f['reason']}")
        if len(failed) > SHOWN:
            say(f"  ... {len(failed) - SHOWN} more in session.json (\"failed_updates\")")


def session_ok(report):
    """Exit 0 only for this: every update applied that came, and at least one did."""
    return report.get("ok", report.get("tuned", False))


def session_state(report):
    """"complete" only for a session that ran every task and tuned with no failed update."""
    if not report["complete"]:
        return "stopped early"
    if report.get("updates_failed") or not report.get("tuned", True):
        return "ran every task, but updates failed" if report.get("updates_failed") else \
            "ran every task, but tuned nothing"
    return "complete"
