"""What a session's report says about its updates, on the console: every warning the updates
carried and every update that failed (both also in session.json, counted), before the last line.
The exit code follows the report's "ok": tuned with no failed update (or a frozen evaluation
that ran)."""
from .errors import say

SHOWN = 20  # lines of each list on the console; session.json has them all


def say_listed(items, heading, line, key):
    """Says heading(count), then the first SHOWN items one line each; the rest are in
    session.json under key."""
    if not items:
        return
    say(f"rig: {heading(len(items))}:")
    for item in items[:SHOWN]:
        say(f"  {line(item)}")
    if len(items) > SHOWN:
        say(f"  ... {len(items) - SHOWN} more in session.json (\"{key}\")")


def say_feedback(settings):
    """The loop's checks at start (ffrig-config: modulus, gain and phase margins, max|S|,
    max|T|, and a warning past conventional limits), one line each, as `rig demo` and `rig up`
    print them before the processes start."""
    for line in settings["feedback"]["lines"]:
        say(f"rig: {line}")


def say_warnings_and_failures(report):
    say_listed(report.get("warnings", []),
               lambda n: f"{n} warning{'s' if n != 1 else ''} from the updates",
               lambda w: f"task {w['task']} ({w['method']}): {w['warning']}", "warnings")
    say_listed(report.get("failed_updates", []),
               lambda n: f"{n} update{'s' if n != 1 else ''} failed",
               lambda f: f"task {f['task']}: {f['reason']}", "failed_updates")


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
