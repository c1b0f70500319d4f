#!/usr/bin/python3
"""Condenses an ffrig-sweep results.csv over one axis for docs/sweep.md: per method and
parameter, the std over lambda in every cell, then std over Table I's theory, then the coverage
of the 95 % interval (each in the order of the cells).
    scripts/sweep_table.py OUT/results.csv AXIS"""
import csv
import sys


def main(path, axis):
    rows = list(csv.DictReader(open(path)))
    cells = "  ".join(dict.fromkeys(r[axis] for r in rows))
    print(f"method parameter  std/lambda at {axis} = {cells}   std/theory, coverage (same order)")
    for key in dict.fromkeys((r["method"], r["parameter"]) for r in rows):
        sel = [r for r in rows if (r["method"], r["parameter"]) == key]
        per = "  ".join(f"{float(r['std']) / float(r[axis]):.4g}" for r in sel)
        th = "  ".join(f"{float(r['std_over_theory']):.3f}" for r in sel)
        cov = "  ".join(f"{float(r['coverage']):.3f}" for r in sel)
        print(f"{key[0]:6} {key[1]:9}  {per}   {th}   {cov}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
