#!/usr/bin/python3
"""The coverage and Table I table of a rational study (issue 25), for docs/rational.md.

    /usr/bin/python3 scripts/rational_coverage.py STUDY_OUT_DIR

reads STUDY_OUT_DIR/summary.json and theta.csv (written by ffrig-study) and prints Markdown: per
method and update, how many updates were refused, the coverage of each parameter's data-based
95 % interval (over the applied updates) and the Monte Carlo std over the theory's (Table I, where
it applies; over the applied updates too: a refused update leaves theta where it was).
"""
import csv
import json
import math
import os
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = summary["names"]
    theta0 = summary["theta0"]
    rows = {}
    with open(os.path.join(out, "theta.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if r["failed"] == "0" and int(r["updates"]) > 0:
                rows.setdefault((r["method"], int(r["iteration"])), []).append(r)
    m_all = summary["study"]["realizations"]["count"]
    head = " | ".join(f"θ_{n}" for n in names)
    print(f"| method | update | refused | coverage {head} | MC std / theory {head} |")
    print("|---|---|---|" + "---|" * (2 * len(names)))
    for method, stats in summary["methods"].items():
        for it in stats["iterations"]:
            k = it["iteration"]
            applied = rows.get((method, k), [])
            if it["updates"] == 0 or not applied:
                continue
            m = len(applied)
            cov, ratio = [], []
            for i, n in enumerate(names):
                t = [float(r["theta_" + n]) for r in applied]
                sd = [float(r["data_std_" + n]) for r in applied]
                inside = sum(1 for a, s in zip(t, sd) if a - 1.959963984540054 * s <= theta0[i]
                             <= a + 1.959963984540054 * s)
                cov.append(f"{inside / m:.3f}")
                theory = it.get("theory_std")
                if theory and m > 1:
                    mean = sum(t) / m
                    std = math.sqrt(sum((a - mean) ** 2 for a in t) / (m - 1))
                    ratio.append(f"{std / theory[i]:.3f}")
                else:
                    ratio.append("n/a")
            print(f"| {method} | {k} | {it['failures']} | " + " | ".join(cov) + " | "
                  + " | ".join(ratio) + " |")
    print(f"\nm = {m_all} realizations, N = {summary['study']['samples']}; coverage and std over"
          " the applied updates (m minus the refused ones)")


if __name__ == "__main__":
    main()
