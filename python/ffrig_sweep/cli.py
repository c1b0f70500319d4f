"""ffrig-sweep's command line: the options of ffrig-study that shape a cell, the grid, and
where the cells run. Exit 0; 2 bad input; 1 a cell failed (the others are written)."""
import argparse
import sys

from .engine import sweep
from .errors import CellsFailed, SweepError

EPILOG = """\
Each cell is `ffrig-study --set <fixed --set> --set <its grid values>` with the same seed, m and
methods: its folder OUT/cells/<key>=<value>[,...]/ holds ffrig-study's data files, byte for byte.
Cells already written are not run again (a second run of the same command runs nothing). Results:
OUT/results.csv and OUT/results.json (one row per cell, method and parameter at the last
iteration: std, theory_std, bias, bias_z, coverage, seconds) and OUT/fig_<key>.png per numeric
axis. Example:
  ffrig-sweep --grid noise.lambda=1e-8,2.5e-8,1e-7 --realizations 1000 --workers 2 --out sw
"""


def parser():
    p = argparse.ArgumentParser(
        prog="ffrig-sweep", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="A grid of the paper's simulation study (ffrig-study) over config keys, "
                    "each cell a task on Dask distributed: a local cluster of worker processes, "
                    "or a lab's scheduler.", epilog=EPILOG)
    p.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="an axis: a config key (section.key) and its values in TOML, as --set "
                        "takes them (strings in quotes); repeat for more axes (their product)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                   help="an override for every cell (before the grid's)")
    p.add_argument("--config", help="rig configuration (TOML; default: the shipped paper.toml)")
    p.add_argument("--methods", help="comma-separated instruments (default: every one)")
    p.add_argument("--realizations", type=int, default=200, help="realizations m per cell "
                   "(default 200)")
    p.add_argument("--tasks", type=int, default=10, dest="iterations",
                   help="iterations per realization (default 10)")
    p.add_argument("--samples", type=int, help="samples N per task (default: from the config)")
    p.add_argument("--seed", type=int, help="noise seed of every cell (default: the config's)")
    p.add_argument("--count-tasks", action="store_true", help="as ffrig-study --count-tasks")
    p.add_argument("--loop", default="superposed", choices=["superposed", "simulated"],
                   help="as ffrig-study --loop (default superposed)")
    p.add_argument("--lockstep", type=int, help="as ffrig-study --lockstep")
    p.add_argument("--out", default="sweep-out", help="output folder (default sweep-out)")
    p.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    p.add_argument("--threads-per-worker", type=int, default=1,
                   help="threads of each worker and of its study (default 1)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="a running Dask scheduler (dask-scheduler) instead of a local cluster")
    p.add_argument("--wait-workers", type=int, default=0, metavar="N",
                   help="with --scheduler: wait until N workers have joined")
    p.add_argument("--timeout", type=float, default=60,
                   help="seconds to wait for the scheduler and --wait-workers (default 60)")
    p.add_argument("--no-plots", action="store_true", help="no figures")
    p.add_argument("--progress", action="store_true",
                   help="the progress bar also when stderr is not a terminal")
    return p


def main(argv=None):
    a = parser().parse_args(argv)
    for name in ("realizations", "iterations", "samples", "threads_per_worker"):
        v = getattr(a, name)
        if v is not None and v < 1:
            print(f"ffrig-sweep: --{name.replace('_', '-')} {v}: at least 1", file=sys.stderr)
            return 2
    try:
        sweep(a.out, a.grid, methods=a.methods.split(",") if a.methods else None,
              realizations=a.realizations, iterations=a.iterations, config=a.config,
              overrides=a.overrides, samples=a.samples, seed=a.seed, count_tasks=a.count_tasks,
              loop=a.loop, lockstep=a.lockstep, workers=a.workers,
              threads_per_worker=a.threads_per_worker, scheduler=a.scheduler,
              wait_workers=a.wait_workers, plots=not a.no_plots,
              progress=True if a.progress else None, timeout=a.timeout)
    except CellsFailed as e:
        print(f"ffrig-sweep: {e}", file=sys.stderr)
        return 1
    except SweepError as e:
        print(f"ffrig-sweep: {e}", file=sys.stderr)
        return 2
    return 0
