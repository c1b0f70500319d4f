"""ffrig-export round trips: a session folder's final theta and a tuner JSON's last update as JSON
(parsed back), a C header (compiled as C99 with -Werror and run: the printed hex floats are the
values bit for bit) and .mat (read back with SciPy's loadmat), names and units from the basis;
a rational basis (examples/two_mass/stage.toml): the numerator's and the denominator's
coefficients B, A in JSON, the C header (a filter run in C equals one run here) and .mat; and
the refusals: a session that tuned nothing, names that are not the basis's, a non-finite
theta, a bad C name."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import jsonschema
import numpy as np
import scipy.io

BIN = os.environ["FFRIG_BIN"]
SOURCE = os.environ["FFRIG_SOURCE_DIR"]
EXPORT = os.path.join(BIN, "ffrig-export")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def write_session(folder, outcome, applied, final_theta, decided=(), tasks=0, method="prop"):
    """FOLDER/session.json as ffrig-report writes it (checked against its schema): `tasks` tasks
    without a task end, an accepted decision for each task in `decided`."""
    rows = [{"task": j, "theta": final_theta, "theta_hex": " ".join(x.hex() for x in final_theta),
             "status": None, "usable": False, "reason": "no task end logged",
             "log": None, "log_error": None, "rms_e": None, "max_abs_e": None,
             "decisions": ([{"from_task": j, "accepted": True, "reason": ""}]
                           if j in decided else []),
             "theta_after": final_theta if j in decided else None} for j in range(tasks)]
    s = {"outcome": outcome, "tuned": applied > 0, "ok": applied > 0, "updates_failed": 0,
         "failed_updates": [], "warnings_count": 0, "warnings": [], "frozen": False,
         "evaluated": False, "evaluation_rms_e": None, "evaluation_max_abs_e": None,
         "updates_applied": applied, "updates_refused": 0, "complete": True, "stop_reason": "",
         "session": folder, "config": os.path.join(folder, "rig.toml"), "method": method,
         "clock": "lockstep", "seed": 1, "theta_names": [], "theta0": [],
         "final_theta": final_theta,
         "final_theta_hex": " ".join(x.hex() for x in final_theta), "relative_error": [],
         "theta0_in_last_ci95": False, "converged": False, "converged_after": -1,
         "tasks_planned": tasks, "tasks": rows, "problems": []}
    with open(os.path.join(SOURCE, "schemas", "session.schema.json")) as f:
        jsonschema.validate(s, json.load(f))
    with open(os.path.join(folder, "session.json"), "w") as f:
        json.dump(s, f)


def run(*args):
    return subprocess.run([EXPORT, *map(str, args)], capture_output=True, text=True)


work = tempfile.mkdtemp(prefix="ffrig-theta-export-")
session = os.path.join(work, "session")
os.makedirs(session)
shutil.copy(os.path.join(SOURCE, "config", "paper.toml"), os.path.join(session, "rig.toml"))
# Values whose decimal forms need all 17 digits, so that a lossy format would show.
theta = [22.000001182000001, 1 / 3 * 1e-4]
write_session(session, "complete: 3 tasks, 2 updates applied, converged", 2, theta,
              decided=(0, 1), tasks=3)

# JSON
p = run(session, "--format", "json")
check(p.returncode == 0, f"json export exits 0 ({p.stdout.strip()} {p.stderr.strip()})")
with open(os.path.join(session, "theta.json")) as f:
    j = json.load(f)
check(j["theta"] == theta, f"theta.json holds theta exactly ({j['theta']})")
check([float.fromhex(h) for h in j["theta_hex"]] == theta, "and as hex floats")
check(j["names"] == ["a", "s"] and j["units"] == ["kg", "kg s^2"],
      f"names and units from the basis ({j['names']}, {j['units']})")
check(j["method"] == "prop" and "task 1" in j["origin"],
      f"method and the update it is from ({j['method']}, {j['origin']})")
check(np.allclose(j["psi"][0], [4e6, -8e6, 4e6], rtol=1e-15, atol=0) and j["Ts"] == 5e-4,
      f"psi_a = (1 - q^-1)^2 / Ts^2 ({j['psi'][0]}), Ts")

# C header: compile with the C compiler as C99, run, compare the printed bits.
header = os.path.join(work, "theta.h")
p = run(session, "--format", "c", "--out", header, "--c-name", "stage_ff")
check(p.returncode == 0, f"C export exits 0 ({p.stderr.strip()})")
prog = os.path.join(work, "use_theta.c")
with open(prog, "w") as f:
    f.write("""#include <stdio.h>
#include "theta.h"
#include "theta.h" /* the guard: a second include adds nothing */
int main(void) {
  int i;
  printf("%.17g\\n", stage_ff_Ts);
  for (i = 0; i < STAGE_FF_COUNT; ++i)
    printf("%s %s %a\\n", stage_ff_names[i], stage_ff_units[i], stage_ff[i]);
  return 0;
}
""")
cc = shutil.which("cc") or shutil.which("gcc")
exe = os.path.join(work, "use_theta")
p = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-o", exe, prog],
                   capture_output=True, text=True, cwd=work)
check(p.returncode == 0, f"the header compiles as C99 with -Wall -Wextra -pedantic -Werror "
      f"({p.stderr.strip()})")
if p.returncode == 0:
    out = subprocess.run([exe], capture_output=True, text=True).stdout.split("\n")
    check(float(out[0]) == 5e-4, f"Ts ({out[0]})")
    rows = [line.split(" ") for line in out[1:] if line]
    check([r[0] for r in rows] == ["a", "s"], f"names ({rows})")
    check([r[1:-1] for r in rows] == [["kg"], ["kg", "s^2"]], "units")
    check([float.fromhex(r[-1]) for r in rows] == theta, "the C values are theta bit for bit")
with open(header) as f:
    text = f.read()
check("#ifndef STAGE_FF_H" in text and "theta_a [kg]" in text and "theta_s [kg s^2]" in text,
      "a guard, and each value's name and unit in a comment")

# .mat (v5) through libmatio, read back with SciPy.
mat = os.path.join(work, "theta.mat")
p = run(session, "--format", "mat", "--out", mat)
check(p.returncode == 0, f"mat export exits 0 ({p.stderr.strip()})")
m = scipy.io.loadmat(mat)
check(m["theta"].shape == (2, 1) and list(m["theta"][:, 0]) == theta,
      f"theta (2 x 1) bit for bit ({m['theta'].ravel()})")
check(m["theta_a"][0, 0] == theta[0] and m["theta_s"][0, 0] == theta[1], "theta_a, theta_s")
check([str(c[0][0]) for c in m["names"]] == ["a", "s"], f"names cell ({m['names'].ravel()})")
check([str(c[0][0]) for c in m["units"]] == ["kg", "kg s^2"], "units cell")
check(float(m["Ts"][0, 0]) == 5e-4 and str(m["method"][0]) == "prop", "Ts and method")

# A tuner JSON (ffrig-tuner --json-out: one update per line); the last line counts.
tuner = os.path.join(work, "updates.json")
with open(tuner, "w") as f:
    for k, t in enumerate([[20.0, 2e-5], [21.5, 2.9e-5]]):
        f.write(json.dumps({"task": k, "method": "m1", "names": ["a", "s"],
                            "theta_next": t}) + "\n")
p = run(tuner, "--config", os.path.join(session, "rig.toml"))
check(p.returncode == 0, f"tuner JSON export exits 0 ({p.stderr.strip()})")
with open(os.path.join(work, "theta.json")) as f:
    j = json.load(f)
check(j["theta"] == [21.5, 2.9e-5] and j["method"] == "m1" and "task 1" in j["origin"],
      f"the last update's theta_next ({j['theta']}, {j['origin']})")

# A rational basis: Cff = B / A with A monic; B and A carried in every format.
rational = os.path.join(work, "rational")
os.makedirs(rational)
shutil.copy(os.path.join(SOURCE, "examples", "two_mass", "stage.toml"),
            os.path.join(rational, "rig.toml"))
theta_r = [0.16970389621504559, 1.3504606972289248e-05, 1.7911041284609238e-07,
           2.7009213944578494e-06, 5.970347094869747e-08]
write_session(rational, "complete", 1, theta_r, decided=(0,), tasks=1)
p = run(rational, "--format", "json")
check(p.returncode == 0, f"rational json export exits 0 ({p.stderr.strip()})")
with open(os.path.join(rational, "theta.json")) as f:
    j = json.load(f)
Ts = 2.5e-4


def d(n):  # delta^n in q^-1
    return np.polynomial.polynomial.polypow([1.0, -1.0], n) / Ts**n


b = theta_r[0] * d(2)
b = np.pad(b, (0, 5 - len(b))) + np.pad(theta_r[1] * d(3), (0, 1)) + theta_r[2] * d(4)
a = np.pad(theta_r[3] * (d(1) - [1 / Ts, 0]), (0, 1)) + theta_r[4] * (d(2) - [1 / Ts**2, 0, 0])
a[0] += 1.0
check(j["names"] == ["a", "j", "s", "d1", "d2"] and j["numerator_count"] == 3 and
      j["units"][3:] == ["s", "s^2"], f"names, numerator_count, units ({j['names']}, {j['units']})")
check(np.allclose(j["numerator"], b, rtol=1e-12, atol=0) and len(j["denominator"]) == 3 and
      j["denominator"][0] == 1.0 and np.allclose(j["denominator"], a, rtol=1e-12, atol=0),
      f"B = sum theta_b psi ({j['numerator']}) "
      f"and monic A = 1 + sum theta_a phi ({j['denominator']})")
header_r = os.path.join(work, "rational.h")
p = run(rational, "--format", "c", "--out", header_r, "--c-name", "ff")
prog = os.path.join(work, "use_rational.c")
with open(prog, "w") as f:
    f.write("""#include <stdio.h>
#include "rational.h"
int main(void) {
  double u[8] = {0}, r[8] = {0};
  int k, i;
  r[0] = 1.0; /* the impulse response of B / A */
  for (k = 0; k < 8; ++k) {
    for (i = 0; i < FF_B_LENGTH && i <= k; ++i) u[k] += ff_b[i] * r[k - i];
    for (i = 1; i < FF_A_LENGTH && i <= k; ++i) u[k] -= ff_a[i] * u[k - i];
    printf("%a\\n", u[k]);
  }
  return FF_NUMERATOR_COUNT == 3 ? 0 : 1;
}
""")
exe = os.path.join(work, "use_rational")
c = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-o", exe, prog],
                   capture_output=True, text=True, cwd=work)
check(p.returncode == 0 and c.returncode == 0, f"the rational header compiles ({c.stderr.strip()})")
if c.returncode == 0:
    q = subprocess.run([exe], capture_output=True, text=True)
    got = [float.fromhex(v) for v in q.stdout.split()]
    want = []
    for k in range(8):
        v = (j["numerator"][k] if k < len(j["numerator"]) else 0.0)
        v -= sum(j["denominator"][i] * want[k - i] for i in range(1, min(3, k + 1)))
        want.append(v)
    check(q.returncode == 0 and np.allclose(got, want, rtol=1e-12, atol=0),
          f"B / A run in C is the filter of the JSON's B and A ({got[:3]} ...)")
mat_r = os.path.join(work, "rational.mat")
p = run(rational, "--format", "mat", "--out", mat_r)
m = scipy.io.loadmat(mat_r)
check(p.returncode == 0 and int(m["numerator_count"][0, 0]) == 3 and
      list(m["numerator"][:, 0]) == j["numerator"]
      and list(m["denominator"][:, 0]) == j["denominator"],
      f".mat carries numerator_count, numerator, denominator ({p.stderr.strip()})")

# Refusals: exit 1, the reason named, nothing written.


def refused(args, words, what):
    p = run(*args)
    check(p.returncode == 1 and all(w in p.stderr for w in words),
          f"{what} is refused ({p.returncode}: {p.stderr.strip()})")


untuned = os.path.join(work, "untuned")
os.makedirs(untuned)
shutil.copy(os.path.join(session, "rig.toml"), untuned)
write_session(untuned, "0 of 2 updates applied", 0, [16.0, 1e-5])
refused([untuned], ["applied no update", "--allow-untuned"], "a session that tuned nothing")
check(not os.path.exists(os.path.join(untuned, "theta.json")), "nothing written for it")
p = run(untuned, "--allow-untuned")
check(p.returncode == 0, "--allow-untuned exports it anyway")
partial = os.path.join(work, "partial")
os.makedirs(partial)
shutil.copy(os.path.join(session, "rig.toml"), partial)
with open(os.path.join(partial, "session.json"), "w") as f:
    json.dump({"updates_applied": 1, "final_theta": [16.0, 1e-5]}, f)
refused([partial], ["session.json", "no \"outcome\""], "a session.json that is not ffrig-report's")
other = os.path.join(work, "other.json")
with open(other, "w") as f:
    f.write(json.dumps({"names": ["v", "a"], "theta_next": [1.0, 2.0]}) + "\n")
refused([other], ["names", "not the config's basis"], "names that are not the basis's")
with open(other, "w") as f:
    f.write('{"names": ["a", "s"], "theta_next": [1.0, 2.0, 3.0]}\n')
refused([other], ["3 entries", "basis"], "theta of the wrong length")
with open(other, "w") as f:
    f.write('{"names": ["a", "s"], "theta_next": [1.0, NaN]}\n')
p = run(other)
check(p.returncode == 1 and "not a JSON update" in p.stderr,
      f"NaN is not JSON ({p.stderr.strip()})")
p = run(session, "--format", "c", "--c-name", "2bad")
check(p.returncode == 1 and "not a C identifier" in p.stderr, f"a bad C name ({p.stderr.strip()})")

shutil.rmtree(work)
if failures:
    print(f"{len(failures)} checks failed")
    sys.exit(1)
print("PASS")
