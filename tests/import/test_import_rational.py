"""ffrig-import with a rational basis Cff = B/A (issue 25): a task of the two-mass stage of
tests/integration/rational_stage.py logged by the real rig (plant, logger, controller on a
private bus), exported as a recording (CSV, .mat v5) and imported back with its five-entry
theta (numerator first, then denominator), gives the logged task's update bit for bit, and
that update is the in-process engine's (ffrig-session's) own: its theta for the next task.
The command line's refusals for a rational config: a theta of the numerator's length only, and
a theta whose A(theta) is unstable, each named (the config, the task, the key) and nothing
written. Runs in its own network namespace (in_netns.sh)."""
import os
import sys

sys.path.insert(0, os.path.join(os.environ.get("FFRIG_SOURCE_DIR", "."), "tests", "integration"))
import import_steps  # noqa: E402
import rational_stage  # noqa: E402
import rig  # noqa: E402

work = rig.Workdir("import-rational")
config = rig.rig_config(work, tasks=1,
                        controller='theta_timeout = 0.2\nwait_for = ["plant", "logger"]',
                        tuning=rational_stage.TUNING,
                        extra=rational_stage.BASIS_PLANT + rational_stage.LIMITS)
procs = rig.start_rig(work, config, tuner_args=None)
controller = rig.start(work, "ffrig-controller", "--config", config)
rig.check(controller.wait(60) == 0, "the rig logged one task of the rational stage")
rig.stop_all(procs)
logged = os.path.join(work.file("log"), "task_0000.lcmlog")


def update(log):
    return import_steps.tuner_update(config, log)


def run_import(*args):
    return import_steps.ffrig_import(config, *args)


original = update(logged)
rig.check(len(original["theta_prev"]) == 5 and original["theta_next"] != original["theta_prev"],
          f"the logged task gives an update of the five parameters ({original['theta_next']})")
# The in-process engine (ffrig-session's) on the same config: the same update.
engine = rig.inprocess_thetas(config)["tasks"][0]
rig.check(engine["accepted"] and [float.fromhex(h) for h in engine["theta_after_hex"].split()]
          == original["theta_next"],
          "the logged task's update is the in-process engine's theta for the next task")
theta = ",".join(repr(v) for v in original["theta_prev"])

for fmt, name in [("csv", "rec.csv"), ("mat", "rec5.mat")]:
    exported = work.file(name)
    r = run_import(logged, "--export", fmt, "--out", exported)
    printed = r.stdout.strip().split("--theta ")[-1].split(",")
    rig.check(r.returncode == 0 and [float(x) for x in printed] == original["theta_prev"],
              f"--export {fmt} prints the five-entry --theta ({r.stdout.strip()} "
              f"{r.stderr.strip()})")
    imported = work.file(f"imported_{fmt}.lcmlog")
    r = run_import(exported, "--out", imported, "--theta", theta)
    rig.check(r.returncode == 0, f"import of {name} exits 0 ({r.stderr.strip()})")
    u = update(imported)
    differs = [k for k in original if u.get(k) != original[k]]
    rig.check(not differs, f"{name}: the imported task's update is the logged one's bit for bit"
                           f"{' (differs in ' + ', '.join(differs) + ')' if differs else ''}")

# Refusals, nothing written.
out = work.file("refused.lcmlog")
short = ",".join(repr(v) for v in original["theta_prev"][:3])
r = run_import(work.file("rec.csv"), "--out", out, "--theta", short)
rig.check(r.returncode == 1 and "--theta has 3 entries" in r.stderr and
          "numerator (a, j, s) first, then denominator (d1, d2)" in r.stderr and
          not os.path.exists(out), f"a numerator-only theta is refused ({r.stderr.strip()})")
unstable = original["theta_prev"][:4] + [-(5e-4 ** 2)]  # A = 1 + 2 q^-1 - q^-2: root 2.414
r = run_import(work.file("rec.csv"), "--out", out, "--task", "3",
               "--theta", ",".join(repr(v) for v in unstable))
rig.check(r.returncode == 1 and "--theta (task 3): A(theta)" in r.stderr and
          f"[basis] denominator of {config}" in r.stderr and "magnitude 2.414214" in r.stderr and
          not os.path.exists(out), f"an unstable A(theta) is refused ({r.stderr.strip()})")
print("ok: rational import done", flush=True)
