"""The round trip: a task logged by the real rig, exported to CSV, .mat v5 and .mat v7.3 and
imported back, gives the same update bit for bit (ffrig-tuner --log on the original against
the imported file: every field of the JSON but the source). Then recordings made by other
tools: SciPy's savemat (v5, compressed and not, other variable names, 1-D row vectors, no e)
and h5py writing MATLAB's v7.3 layout (an HDF5 file behind a 512-byte MAT header). The imported
file also replays into a live tuner (lcm-logplayer, --live) with the same update, and
`scripts/rig tune` takes it. Runs in its own network namespace (in_netns.sh); needs the Debian
python3 (numpy, scipy, h5py)."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.environ.get("FFRIG_SOURCE_DIR", "."), "tests", "integration"))
import import_steps  # noqa: E402
import rig  # noqa: E402

import numpy as np  # noqa: E402
import scipy.io  # noqa: E402

work = rig.Workdir("import-round-trip")
config, logged = rig.logged_task(work)


def update(log):
    return import_steps.tuner_update(config, log)


def run_import(*args):
    r = import_steps.ffrig_import(config, *args)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        rig.fail(f"ffrig-import {' '.join(args)} exited {r.returncode}")
    return r


original = update(logged)
theta = ",".join(repr(v) for v in original["theta_prev"])  # shortest round-trip text: exact
rig.check(original["theta_next"] != original["theta_prev"], "the logged task gives an update")


def same_update(imported, what):
    u = update(imported)
    differs = [k for k in original if u.get(k) != original[k]]
    rig.check(not differs and u.keys() == original.keys(),
              f"{what}: the update is bit-identical to the logged task's "
              f"(theta_next {u['theta_next']})"
              f"{' differs in ' + ', '.join(differs) if differs else ''}")


# Export the logged task and import it back, in each format.
for fmt, name in [("csv", "rec.csv"), ("mat", "rec5.mat"), ("mat73", "rec73.mat")]:
    exported = work.file(name)
    run_import(logged, "--export", fmt, "--out", exported)
    with open(exported, "rb") as f:
        head = f.read(20)
    if fmt != "csv":
        version = b"MATLAB 7.3" if fmt == "mat73" else b"MATLAB 5.0"
        rig.check(head.startswith(version), f"{name} is a {version.decode()} file")
    imported = work.file(f"imported_{fmt}.lcmlog")
    run_import(exported, "--out", imported, "--theta", theta)
    same_update(imported, f"export {fmt} -> import")

# A recording from another tool: SciPy's savemat, with the lab's own names and no e.
table = np.loadtxt(work.file("rec.csv"), delimiter=",", skiprows=1)  # exact: shortest repr
rig.check(table.shape == (3000, 5), "the CSV export holds 3000 rows of t, r, y, e, u")
t, r, y = table[:, 0], table[:, 1], table[:, 2]
for compress in (False, True):
    mat = work.file(f"scipy_{int(compress)}.mat")
    scipy.io.savemat(mat, {"time": t, "ref": r, "pos": y, "note": "recorded by SciPy"},
                     do_compression=compress)
    imported = work.file(f"imported_scipy_{int(compress)}.lcmlog")
    run_import(mat, "--out", imported, "--theta", theta, "--t-name", "time", "--r-name", "ref",
               "--y-name", "pos")
    same_update(imported, f"SciPy savemat (compression {compress}), e = r - y")

# MATLAB's v7.3 layout written by h5py: 512-byte user block with the MAT header, each variable
# an HDF5 dataset stored transposed (an N x 1 column is 1 x N in HDF5), with MATLAB_class.
try:
    import h5py
except ImportError:
    h5py = None
if h5py is None:
    rig.fail("h5py is missing (Debian python3-h5py; scripts/setup.sh installs it)")
v73 = work.file("h5py.mat")
with h5py.File(v73, "w", userblock_size=512) as f:
    for name, values in (("t", t), ("r", r), ("y", y), ("e", table[:, 3])):
        d = f.create_dataset(name, data=values.reshape(1, -1))
        # MATLAB's attribute exactly: a 6-byte null-terminated string (h5py's default S6 is
        # null-padded; HDF5's conversion to the terminated type would cut it to "doubl").
        tid = h5py.h5t.C_S1.copy()
        tid.set_size(6)
        tid.set_strpad(h5py.h5t.STR_NULLTERM)
        a = h5py.h5a.create(d.id, b"MATLAB_class", tid, h5py.h5s.create(h5py.h5s.SCALAR))
        a.write(np.array(b"double", dtype="S6"), mtype=tid)
header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: h5py, HDF5 schema 1.00 ."
with open(v73, "r+b") as f:
    f.write(header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02" + b"IM")
imported_v73 = work.file("imported_h5py.lcmlog")
run_import(v73, "--out", imported_v73, "--theta", theta)
same_update(imported_v73, "h5py's MATLAB v7.3 file")

# The imported file replays into a live tuner like a logged one (signed for the config's session).
live = rig.start(work, "ffrig-tuner", "--config", config, "--live", "--once")
live.wait_for("live on", 5, stream="err")
player = rig.run(["lcm-logplayer", "--speed=4", "--regexp=FFRIG_(TASK_START|SERVO|TASK_END)",
                  f"--lcm-url={rig.URL}", imported_v73])
rig.check(player.returncode == 0, "lcm-logplayer played the imported file")
rig.check(live.wait(15) == 0, "--live computed an update from the replay and exited 0")
replayed = rig.json_lines(live.out())[0]
for key in ("theta_next", "delta", "std", "cond"):
    rig.check(replayed[key] == original[key], f"--live {key} == the logged task's")

# scripts/rig tune takes an imported file as it takes a logged one.
p = subprocess.run([os.path.join(rig.SOURCE, "scripts", "rig"), "tune", imported_v73, "--method",
                    "prop", "--config", config, "--json"], capture_output=True, text=True)
rig.check(p.returncode == 0, f"scripts/rig tune on the imported file exits 0 {p.stderr.strip()}")
tuned = json.loads([line for line in p.stdout.splitlines() if line.startswith("{")][-1])
rig.check(tuned["theta_next"] == original["theta_next"], "scripts/rig tune gives the same theta")
print("ok: round trip done", flush=True)
