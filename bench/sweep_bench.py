"""ffrig-sweep's cost (issue 28), one invocation: the study alone (ffrig.run_study at m = 1000,
one thread, its files written, as a cell runs it) against the same cells through the engine
(ffrig.sweep: a local Dask cluster, one task a cell), RUNS times each, medians; the engine's
overhead per cell; the same grid on 1 and on 2 workers (scaling); and from these the estimate for
a 500-cell grid on a 64-core cluster.
  PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 bench/sweep_bench.py [RUNS]
      [--cells K] [--realizations M]"""
import argparse
import math
import os
import shutil
import statistics
import tempfile
import time

import ffrig


def fresh(work, name):
    path = os.path.join(work, name)
    shutil.rmtree(path, ignore_errors=True)
    return path


def study_alone(work, lambdas, m):
    """The cells' studies one after the other in this process (what the tasks run)."""
    t0 = time.perf_counter()
    for lam in lambdas:
        c = ffrig.Config.load(None, overrides=[f"noise.lambda={lam}"])
        ffrig.run_study(c, realizations=m, threads=1, out=fresh(work, "alone"))
    return time.perf_counter() - t0


def engine(work, lambdas, m, workers):
    r = ffrig.sweep(fresh(work, f"sweep{workers}"), [f"noise.lambda={','.join(lambdas)}"],
                    realizations=m, workers=workers, plots=False, quiet=True)
    assert len(r["ran"]) == len(lambdas)
    # The cells' own wall times (sweep_cell.json: Config.load, run_study, its files), one a cell.
    in_task = {row["cell"]: row["seconds"] for row in r["rows"]}
    return dict(r["timing"], in_task=sum(in_task.values()))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("runs", nargs="?", type=int, default=3)
    parser.add_argument("--cells", type=int, default=4)
    parser.add_argument("--realizations", type=int, default=1000)
    args = parser.parse_args()
    m, k = args.realizations, args.cells
    lambdas = [f"{1 + i}e-8" for i in range(k)]
    work = tempfile.mkdtemp(prefix="ffrig-sweep-bench-")
    alone, one, two = [], [], []
    for _ in range(args.runs):   # interleaved: a change of the machine's load hits all three
        alone.append(study_alone(work, lambdas, m))
        one.append(engine(work, lambdas, m, 1))
        two.append(engine(work, lambdas, m, 2))
    med = statistics.median
    t_alone = med(alone) / k
    t_cell = med(t["cells"] for t in one) / k
    start = med(t["start"] for t in one)
    t_one, t_two = med(t["cells"] for t in one), med(t["cells"] for t in two)
    print(f"sweep bench: {k} cells of m = {m} (noise.lambda {lambdas[0]}..{lambdas[-1]}), "
          f"{args.runs} runs each, medians, on {os.cpu_count()} cores")
    print(f"study alone: {t_alone:.2f} s a cell (ffrig.run_study, 1 thread, files written)")
    print(f"engine, 1 worker: {t_cell:.2f} s a cell (submitted to done), cluster start "
          f"{start:.2f} s once")
    t_task = med(t["in_task"] for t in one) / k
    print(f"  of which in the task: {t_task:.2f} s a cell ({t_task / t_alone:.3f}x the study "
          f"alone), dispatch and result: {t_cell - t_task:.2f} s")
    print(f"overhead per cell: {t_cell / t_alone:.3f}x the study alone "
          f"({100 * (t_cell / t_alone - 1):+.1f} %, {t_cell - t_alone:+.3f} s)")
    print(f"scaling 1 -> 2 workers: {t_one / t_two:.2f}x ({t_one:.2f} s -> {t_two:.2f} s for "
          f"the {k} cells)")
    cores, cells = 64, 500
    waves = math.ceil(cells / cores)
    est = start + waves * t_cell
    print(f"500 cells on 64 cores (one worker a core, each as fast as here): {waves} waves x "
          f"{t_cell:.2f} s + start {start:.1f} s = {est:.0f} s, against {cells * t_alone:.0f} s "
          f"for the studies one after the other ({cells * t_alone / est:.0f}x)")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":   # Dask's workers are spawned processes: they import this file
    main()
