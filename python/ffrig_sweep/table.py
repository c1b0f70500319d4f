"""The sweep's result table, from the cells' own files (summary.json and sweep_cell.json), so a
resumed sweep and a fresh one give the same table: one row per cell, method and parameter, at
the study's last iteration (Table I's)."""
import csv
import json
import math
import os

from .cells import CELL_FILE, cell_dir

FIELDS = ["std", "theory_std", "std_over_theory", "mean", "bias", "bias_z", "coverage",
          "data_std_mean", "failures"]


def _num(v):
    return float("nan") if v is None else v


def cell_rows(out, cell):
    """The rows of one written cell."""
    d = cell_dir(out, cell.name)
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(d, CELL_FILE)) as f:
        record = json.load(f)
    names, theta0 = summary["names"], summary["theta0"]
    count = summary["study"]["realizations"]["count"]
    rows = []
    for method, ms in summary["methods"].items():
        last = ms["iterations"][-1]
        theory = last.get("theory_std")
        for k, name in enumerate(names):
            std = last["std"][k]
            th = theory[k] if theory else None
            row = {"cell": cell.name, **cell.values, "method": method, "parameter": name,
                   "iteration": last["iteration"], "realizations": count,
                   "std": std, "theory_std": _num(th),
                   "std_over_theory": std / th if th else float("nan"),
                   "mean": last["mean"][k], "bias": last["mean"][k] - theta0[k],
                   "bias_z": last["bias_z"][k], "coverage": last["coverage"][k],
                   "data_std_mean": last["data_std_mean"][k], "failures": last["failures"],
                   "seconds": record["seconds"]}
            rows.append(row)
    return rows


def table(out, cells):
    rows = []
    for c in cells:
        rows += cell_rows(out, c)
    return rows


def columns(axes):
    return (["cell"] + [a.key for a in axes] + ["method", "parameter", "iteration",
                                                "realizations"] + FIELDS + ["seconds"])


def _text(v):
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)   # repr: shortest round-trip form
    return str(v)


def write_table(out, axes, rows, spec):
    """OUT/results.csv and OUT/results.json (the same rows; JSON also holds the sweep's spec),
    each written to a temporary name and renamed."""
    cols = columns(axes)
    tmp = os.path.join(out, ".results.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for r in rows:
            w.writerow([_text(r[c]) for c in cols])
    os.replace(tmp, os.path.join(out, "results.csv"))
    tmp = os.path.join(out, ".results.json.tmp")
    clean = [{c: (None if isinstance(r[c], float) and math.isnan(r[c]) else r[c]) for c in cols}
             for r in rows]
    with open(tmp, "w") as f:
        json.dump({"sweep": spec, "columns": cols, "rows": clean}, f, indent=1)
    os.replace(tmp, os.path.join(out, "results.json"))
