#!/usr/bin/python3
"""The coverage and Table I table of a rational study (issue 25), for docs/rational.md.

    /usr/bin/python3 scripts/rational_coverage.py STUDY_OUT_DIR

reads STUDY_OUT_DIR/summary.json, theta.csv and refused.csv (written by ffrig-study) and prints
Markdown: per method and update, how many updates the guard or [limits] refused and how many
failed without an estimate, the coverage of each parameter's data-based 95 % interval and the
Monte Carlo std over the theory's (Table I, where it applies). Both are summary.json's own, over
the applied updates (ffrig-study's "applied"); the last column is the coverage with the refused
updates counted too, at the theta^{j+1} and interval they proposed (theta.csv and refused.csv),
the smallest and largest over the parameters.
"""
import csv
import json
import os
import sys

Z95 = 1.959963984540054


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = summary["names"]
    theta0 = summary["theta0"]
    estimates = {}
    with open(os.path.join(out, "theta.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if r["failed"] == "0" and int(r["updates"]) > 0:
                estimates.setdefault((r["method"], int(r["iteration"])), []).append(r)
    refused = os.path.join(out, "refused.csv")
    if os.path.exists(refused):
        with open(refused, newline="") as f:
            for r in csv.DictReader(f):
                estimates.setdefault((r["method"], int(r["iteration"])), []).append(r)
    m_all = summary["study"]["realizations"]["count"]
    head = " | ".join(f"θ_{n}" for n in names)
    print(f"| method | update | refused | failed | coverage {head} | MC std / theory {head} "
          "| coverage with the refused |")
    print("|---|---|---|---|" + "---|" * (2 * len(names)) + "---|")
    for method, stats in summary["methods"].items():
        for it in stats["iterations"]:
            k = it["iteration"]
            if it["updates"] == 0:
                continue
            refused = it.get("refused", 0)
            failed = it["failures"] - refused
            cov = [f"{c:.3f}" if c is not None else "-" for c in it["coverage"]]
            theory = it.get("theory_std")
            ratio = ([f"{s / t:.3f}" for s, t in zip(it["std"], theory)] if theory
                     else ["n/a"] * len(names))
            rows = estimates.get((method, k), [])
            only = []
            for i, n in enumerate(names):
                inside = sum(1 for r in rows
                             if abs(float(r["theta_" + n]) - theta0[i])
                             <= Z95 * float(r["data_std_" + n]))
                if rows:
                    only.append(inside / len(rows))
            span = f"{min(only):.3f}-{max(only):.3f}" if only else "-"
            print(f"| {method} | {k} | {refused} | {failed} | " + " | ".join(cov) + " | "
                  + " | ".join(ratio) + f" | {span} |")
    print(f"\nm = {m_all} realizations, N = {summary['study']['samples']}; coverage and std over"
          " the applied updates (m minus the refused and failed ones); the last column adds the"
          " refused ones at the θ they proposed")


if __name__ == "__main__":
    main()
