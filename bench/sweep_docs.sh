#!/usr/bin/env bash
# The numbers and the figure of docs/_incoming/sweep.md, from one run each: a sweep of the
# noise level (4 cells x every instrument, m = 200, 2 local workers) with its table condensed
# (std of each theta over lambda, and over Table I's theory, per method), and bench/sweep_bench.py
# (the engine's overhead per cell at m = 1000, 1 -> 2 workers, the 64-core estimate).
#   bench/sweep_docs.sh [BUILD]     (default build/; writes docs/_incoming/sweep/)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
OUT=docs/_incoming/sweep
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$OUT"
export PYTHONPATH="$BUILD/lib/python3/dist-packages" MPLBACKEND=Agg
"$BUILD/bin/ffrig-sweep" --grid noise.lambda=1e-8,2.5e-8,5e-8,1e-7 --realizations 200 \
  --workers 2 --out "$WORK/lambda" >"$OUT/sweep_lambda.txt"
cp "$WORK/lambda/fig_noise.lambda.png" "$OUT/sweep_lambda.png"
/usr/bin/python3 - "$WORK/lambda/results.csv" >>"$OUT/sweep_lambda.txt" <<'PY'
import csv
import sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("method parameter  std/lambda at lambda = " +
      "  ".join(dict.fromkeys(r["noise.lambda"] for r in rows)) +
      "   std/theory, coverage (same order)")
for key in dict.fromkeys((r["method"], r["parameter"]) for r in rows):
    sel = [r for r in rows if (r["method"], r["parameter"]) == key]
    per = "  ".join(f"{float(r['std']) / float(r['noise.lambda']):.4g}" for r in sel)
    th = "  ".join(f"{float(r['std_over_theory']):.3f}" for r in sel)
    cov = "  ".join(f"{float(r['coverage']):.3f}" for r in sel)
    print(f"{key[0]:6} {key[1]:9}  {per}   {th}   {cov}")
PY
/usr/bin/python3 bench/sweep_bench.py 3 >"$OUT/sweep_bench.txt" 2>&1
echo "sweep_docs: wrote $OUT/sweep_lambda.txt, sweep_lambda.png, sweep_bench.txt"
