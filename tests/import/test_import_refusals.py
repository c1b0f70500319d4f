"""ffrig-import's command line on bad recordings: each case exits 1, writes no output file (an
older one stays as it was) and names the file, the column or variable and the row on stderr; a
good recording is imported, signed with the bus key, and the tuner takes it. Runs the program
only (no bus); the Debian python3 for numpy and scipy."""
import os
import sys

sys.path.insert(0, os.path.join(os.environ.get("FFRIG_SOURCE_DIR", "."), "tests", "integration"))
import rig  # noqa: E402

import numpy as np  # noqa: E402
import scipy.io  # noqa: E402

work = rig.Workdir("import-refusals")
config = work.config(f'[lcm]\nkey_file = "{work.key()}"\nsession_id = "{rig.SESSION_ID}"\n')
IMPORT = os.path.join(rig.BIN, "ffrig-import")
THETA = "16,1e-05"

# A made-up recording at the config's Ts: a smooth 0.1 m move and back, y one sample late.
N, TS = 3000, 5e-4
t = np.arange(N) * TS
r = 0.05 * (1 - np.cos(2 * np.pi * t / (N * TS)))
y = np.concatenate(([0.0], r[:-1]))
e = r - y


def csv(name, cols, rows=None):
    """Writes columns {name: values} as CSV; `rows` overrides cells {(row, name): text}."""
    path = work.file(name)
    names = list(cols)
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for k in range(len(cols[names[0]])):
            cells = []
            for n in names:
                cells.append(rows.get((k, n), repr(float(cols[n][k]))) if rows else
                             repr(float(cols[n][k])))
            f.write(",".join(cells) + "\n")
    return path


def refused(what, rec, expected, *extra, theta=THETA):
    out = work.file("out.lcmlog")
    if os.path.exists(out):
        os.unlink(out)
    p = rig.run([IMPORT, rec, "--out", out, "--config", config] +
                (["--theta", theta] if theta else []) + list(extra))
    rig.check(p.returncode == 1, f"{what}: exit code 1 (got {p.returncode})")
    rig.check(not os.path.exists(out) and not os.path.exists(out + ".part"),
              f"{what}: no output file")
    for text in expected:
        rig.check(text in p.stderr, f"{what}: stderr names '{text}'   [{p.stderr.strip()}]")


good = csv("good.csv", {"t": t, "r": r, "y": y, "e": e})
out = work.file("good.lcmlog")
p = rig.run([IMPORT, good, "--out", out, "--config", config, "--theta", THETA])
rig.check(p.returncode == 0 and os.path.exists(out), f"a good recording is imported: {p.stdout}")
rig.check("signed with the bus key" in p.stdout, "the task file is signed with the bus key")
tuned = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config, "--method", "m1",
                 "--log", out])
rig.check(tuned.returncode == 0, f"the tuner takes the imported file {tuned.stderr.strip()}")
before = open(out, "rb").read()

row = "row 18 (line 19)"  # data row 18, 0-based 17: the file's line 19 after the header
refused("NaN", csv("nan.csv", {"t": t, "r": r, "y": y}, {(17, "y"): "nan"}), ["nan.csv",
        "column 'y'", row, "not finite"])
refused("Inf", csv("inf.csv", {"t": t, "r": r, "y": y}, {(17, "r"): "inf"}), ["inf.csv",
        "column 'r'", row, "not finite"])
short = {(k, "y"): "" for k in range(N - 5, N)}
refused("CSV columns of different lengths", csv("short.csv", {"t": t, "r": r, "y": y}, short),
        ["short.csv", "column 'y'", f"row {N - 4} (line {N - 3})", "different lengths"])
refused("a missing column", csv("nocol.csv", {"t": t, "ref": r, "y": y}),
        ["nocol.csv", "no column 'r'", "line 1"])
t_gap = t.copy()
t_gap[1500:] += TS  # a sample lost at row 1501
refused("a non-uniform time column", csv("gap.csv", {"t": t_gap, "r": r, "y": y}),
        ["gap.csv", "column 't'", "row 1501 (line 1502)", "not uniform"])
refused("another Ts than the config's", csv("ts.csv", {"t": 2 * t, "r": r, "y": y}),
        ["ts.csv", "column 't'", "Ts is 0.001 s", "[rig] Ts = 0.0005 s"])
refused("a reference other than the config's (--reference config)", good,
        ["good.csv", "column 'r'", "row 2 (line 3)", "not the config's reference"],
        "--reference", "config")
refused("y in mm, r in m", csv("mm.csv", {"t": t, "r": r, "y": 1e3 * y}),
        ["mm.csv", "column 'y'", "row ", "about 1000 times 'r'", "--y-scale 0.001"])
e_bad = e.copy()
e_bad[17] += 1e-3
refused("e not r - y", csv("ebad.csv", {"t": t, "r": r, "y": y, "e": e_bad}),
        ["ebad.csv", "column 'e'", row, "but r - y ="])
refused("no --theta", good, ["give --theta", "a, s"], theta=None)
refused("theta of the wrong size", good, ["--theta has 3 entries", "has 2 (a, s)"],
        theta="1,2,3")

# .mat from SciPy: a NaN, variables of different lengths, a missing variable.
mat = work.file("nan.mat")
y_nan = y.copy()
y_nan[17] = np.nan
scipy.io.savemat(mat, {"t": t, "r": r, "y": y_nan})
refused(".mat NaN", mat, ["nan.mat", "variable 'y'", "row 18", "NaN is not finite"])
mat = work.file("short.mat")
scipy.io.savemat(mat, {"t": t, "r": r, "y": y[:-5]})
refused(".mat variables of different lengths", mat,
        ["short.mat", "variable 'y'", f"row {N - 4}", "different lengths"])
mat = work.file("novar.mat")
scipy.io.savemat(mat, {"t": t, "pos": y, "r": r})
refused(".mat a missing variable", mat, ["novar.mat", "no variable 'y'", "--y-name"])

# A warning, not an error: y at 3 times r's scale (odd for a servo, but no unit error).
p = rig.run([IMPORT, csv("x3.csv", {"t": t, "r": r, "y": 3 * y}), "--out", work.file("x3.lcmlog"),
             "--config", config, "--theta", THETA])
rig.check(p.returncode == 0 and "warning" in p.stderr and "rms(y) / rms(r) = 3" in p.stderr,
          f"r and y of different scales: a warning [{p.stderr.strip()}]")
rig.check(open(out, "rb").read() == before, "the earlier good output file was never touched")
print("ok: every refusal named", flush=True)
