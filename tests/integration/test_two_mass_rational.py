"""Issue 25: a two-mass stage (tests/two_mass/rig_stage.toml: 8 kg motor, 4 kg load, 90 Hz
anti-resonance, driven and measured at the motor) tuned with the rational basis B/A through
`scripts/rig demo` converges: rms(e) of the last task within 1.25 lambda, every parameter of the
final theta within its 95 % interval (the last update's std) of theta0, and the rig's theta
sequence is ffrig-session's on the session's rig.toml, bit for bit. The polynomial basis on the
same stage, beside it: its last rms(e) stays far above lambda (the number the docs report)."""
import json
import os
import re

import lab
import rig

STAGE = os.path.join(rig.SOURCE, "tests", "two_mass", "rig_stage.toml")
LAMBDA = 3e-8
TASKS = 5
work = rig.Workdir("two-mass-rational")
env = lab.env()
netns = f"ffr25-two-mass-{os.getpid()}"

session = work.file("session")
p = lab.run_rig(env, "demo", "--no-build", "--config", STAGE, "--tasks", TASKS, "--netns", netns,
                "--session", session, timeout=200)
print(p.stdout + p.stderr)
with open(os.path.join(session, "session.json")) as f:
    report = json.load(f)
rig.check(p.returncode == 0 and report["ok"], f"scripts/rig demo exited 0 ({p.returncode})")
rig.check(report["theta_names"] == ["a", "j", "s", "d1", "d2"],
          f"session.json names the numerator, then the denominator ({report['theta_names']})")
rig.check_converged_to_theta0(report, LAMBDA)
lab.check_clean(netns, session)

# The same theta sequence as the in-process engine (ffrig-session's) on the rig's own config,
# bit for bit.
rig.check_session_equals_inprocess(session, TASKS)

session_bin = os.path.join(rig.BIN, "ffrig-session")

# The polynomial basis on the same stage: far from lambda (the docs report the number).
poly = rig.run([session_bin, "--config", STAGE, "--tasks", str(TASKS), "--set",
                "basis.denominator=[]", "--set", "plant.theta0=[12.0, 0.0, 0.0]", "--set",
                "tuning.theta_init=[10.0, 0.0, 0.0]", "--set", "limits.min_step=[1.0, 1e-3, 1e-4]"],
               200)
rms = [float(v) for v in re.findall(r"^task\s+\d+ .*rms\(e\) = ([0-9.e+-]+) m", poly.stdout, re.M)]
print(poly.stdout)
rig.check(len(rms) == TASKS and rms[-1] > 4 * LAMBDA,
          f"the polynomial basis ends at {rms[-1] if rms else None} m, above 4 lambda")
print("PASS")
