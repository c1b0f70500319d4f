#!/usr/bin/env python3
"""rms(e) per task against lambda, per method, from ffrig-session runs: the table the two-mass
walk-through shows (docs/two-mass.md).

  examples/two_mass/measure.py --config examples/two_mass/stage.toml --methods ls,m1,m2,prop,opt

Runs `ffrig-session --config FILE --method M` for each method (build/bin unless --bin) and prints
a Markdown table: rms(e) of each task in m and, for the last task, rms(e) / lambda with the
number of updates applied. lambda is the config's [noise] lambda (read with ffrig-config).
"""
import argparse
import os
import re
import subprocess
import sys

TASK = re.compile(r"^task\s+(\d+)\s+theta = .*rms\(e\) = ([0-9.eE+-]+) m")


def session(binary, config, method, extra):
    out = subprocess.run([binary, "--config", config, "--method", method] + extra,
                         capture_output=True, text=True, check=False)
    if out.returncode not in (0, 1):  # 1: ran, but tuning did not converge / updates failed
        sys.exit(f"measure: {binary} --method {method} failed ({out.returncode}): {out.stderr}")
    rms = [float(m.group(2)) for m in map(TASK.match, out.stdout.splitlines()) if m]
    applied = len(re.findall(r"\bapplied\b", out.stdout))
    refused = len(re.findall(r"^\s+no update:", out.stdout, re.M))
    refused += len(re.findall(r"\brejected:", out.stdout))
    return rms, applied, refused


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", required=True)
    p.add_argument("--methods", default="ls,m1,m2,prop,opt")
    p.add_argument("--bin", default=os.path.join(root, "build", "bin"))
    p.add_argument("--lambda", dest="lam", type=float, required=True,
                   help="[noise] lambda of the config [m]")
    p.add_argument("--set", action="append", default=[], help="passed on to ffrig-session")
    a = p.parse_args()
    extra = [x for s in a.set for x in ("--set", s)]
    rows = []
    for method in a.methods.split(","):
        rms, applied, refused = session(os.path.join(a.bin, "ffrig-session"), a.config, method,
                                        extra)
        rows.append((method, rms, applied, refused))
    tasks = max(len(r[1]) for r in rows)
    print("| method | " + " | ".join(f"task {k}" for k in range(tasks)) +
          " | last / λ | updates applied | not applied |")
    print("|---" * (tasks + 4) + "|")
    for method, rms, applied, refused in rows:
        cells = [f"{v:.3e}" for v in rms] + [""] * (tasks - len(rms))
        last = f"{rms[-1] / a.lam:.3g}" if rms else "-"
        print(f"| {method} | " + " | ".join(cells) + f" | {last} | {applied} | {refused} |")
    print(f"\nrms(e) [m] per task; λ = {a.lam:g} m")


if __name__ == "__main__":
    main()
