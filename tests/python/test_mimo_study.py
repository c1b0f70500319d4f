"""ffrig.run_study on a multi-axis config (issue 26): the study ffrig-study runs on it, bit for
bit, its summary the structure of summary.json (an entry per theta parameter by name)."""
import csv
import json
import os

from conftest import SOURCE, program, run

import ffrig

GANTRY = os.path.join(SOURCE, "examples", "gantry", "gantry.toml")
METHODS = ["m1", "m2", "prop"]


def hexes(xs):
    return [float(x).hex() for x in xs]


def test_mimo_study_equals_ffrig_study(tmp_path):
    study = ffrig.run_study(GANTRY, methods=METHODS, realizations=3, iterations=2, threads=1,
                            out=str(tmp_path / "py"))
    names = ["v[x,x]", "a[x,x]", "a[x,y]", "a[y,x]", "v[y,y]", "a[y,y]"]
    assert study["names"] == names
    assert study["axes"] == ["x", "y"]
    assert study["theta"].shape == (3, 3, 3, 6)
    run([program("ffrig-study"), "--config", GANTRY, "--methods", ",".join(METHODS),
         "--realizations", "3", "--tasks", "2", "--threads", "2",
         "--no-plots", "--out", str(tmp_path / "cpp")])
    with open(tmp_path / "cpp" / "theta.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * 3 * 3
    for row in rows:
        mi, ri, ii = METHODS.index(row["method"]), int(row["realization"]), int(row["iteration"])
        assert hexes(study["theta"][mi, ri, ii]) == hexes(float(row[f"theta_{n}"]) for n in names)
    for name in ("theta.csv", "summary.json", "report.md", "reference.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cpp" / name).read_bytes(), name
    with open(tmp_path / "cpp" / "summary.json") as f:
        assert study["summary"] == json.load(f)
    s = study["summary"]["methods"]
    # Table I's analogue per entry where it applies, the reason where not.
    assert isinstance(s["prop"]["iterations"][1]["entries"]["a[x,y]"]["theory_std"], float)
    assert "second-task" in s["m2"]["iterations"][1]["entries"]["a[x,y]"]["theory_std"]
    for m in METHODS:
        for it in s[m]["iterations"][1:]:
            for e in it["entries"].values():
                assert 0.0 <= e["coverage"] <= 1.0
