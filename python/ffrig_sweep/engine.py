"""ffrig.sweep / ffrig-sweep: the grid's cells as Dask tasks (one task a cell, each the C++
study through ffrig.run_study), on a local cluster of worker processes or a lab's scheduler,
then the result table and figures from the cells' folders."""
import logging
import os
import sys
import time

from . import cells as cellmod
from . import figures, grid, table
from .errors import CellsFailed, SweepError
from .progress import ProgressBar


def _say(quiet, text):
    if not quiet:
        print(f"ffrig-sweep: {text}", flush=True)


def _client(workers, threads_per_worker, scheduler, wait_workers, timeout):
    from distributed import Client, LocalCluster
    if scheduler:
        if not scheduler.startswith(("tcp://", "tls://", "inproc://")):
            raise SweepError(f"--scheduler {scheduler!r}: expected tcp://HOST:PORT")
        client = Client(scheduler, timeout=timeout)
        if wait_workers:
            client.wait_for_workers(wait_workers, timeout=timeout)
        return client, None
    if workers < 1:
        raise SweepError(f"--workers {workers}: at least 1")
    # Processes, not threads: one study per process (each single-threaded by default), and a
    # killed worker takes only its own cell. Loopback only, no dashboard; the scheduler's HTTP
    # routes (health) on a free port, so that sweeps side by side do not contend for 8787.
    cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker,
                           processes=True, host="127.0.0.1", dashboard_address=None,
                           scheduler_kwargs={"dashboard": False, "dashboard_address": ":0"},
                           memory_limit=0, silence_logs=logging.CRITICAL)
    return Client(cluster), cluster


def sweep(out, grid_axes, methods=None, realizations=200, iterations=10, config=None,
          overrides=(), samples=None, seed=None, count_tasks=False, loop="superposed",
          lockstep=None, workers=None, threads_per_worker=1, scheduler=None, wait_workers=0,
          plots=True, progress=None, quiet=False, timeout=60):
    """Runs the grid's cells not yet in out/cells/ on Dask and writes the table and figures.

    grid_axes: ["noise.lambda=1e-8,2.5e-8", "rig.samples=2000,6000"] (values in TOML, as
    --set takes them; each cell's folder is out/cells/<key>=<value>[,...] with the values as
    written). methods: instrument names (default every one). overrides: --set overrides for
    every cell. Each cell gets the config's seed (or `seed`): a cell's numbers are those of
    `ffrig-study --set <its overrides>`, whatever else the grid holds. workers: local worker
    processes (default: the cores); scheduler: tcp://HOST:PORT of a running scheduler instead
    (wait_workers: wait until that many workers joined). Returns {"rows": the table, "ran":
    cells run now, "already_written": cells found written, "figures": paths, "timing": wall
    seconds of the cluster's start, of the cells (submitted to all done) and in total}."""
    import ffrig
    axes = [a if isinstance(a, grid.Axis) else grid.parse_axis(a) for a in grid_axes]
    all_cells = grid.cells(axes)
    if loop not in ("superposed", "simulated"):
        raise SweepError(f"loop must be superposed or simulated, got {loop!r}")
    out = os.path.abspath(str(out))
    config = os.path.abspath(str(config)) if config else ffrig.default_config_path()
    if not os.path.isfile(config):
        raise SweepError(f"--config {config}: no such file")
    methods = list(methods) if methods else None   # None: every instrument, as ffrig-study
    # Every cell's config is read here first, so a bad value fails before the cluster starts.
    for c in all_cells:
        try:
            ffrig.Config.load(config, overrides=list(overrides) + c.overrides)
        except ffrig.Error as e:
            raise SweepError(f"cell {c.name}: {e}") from None
    os.makedirs(os.path.join(out, "cells"), exist_ok=True)
    cellmod.remove_partials(out)
    base = {"out": out, "config": config, "fixed_overrides": list(overrides), "methods": methods,
            "realizations": realizations, "iterations": iterations, "count_tasks": count_tasks,
            "loop": loop, "samples": samples, "seed": seed, "lockstep": lockstep,
            "threads": threads_per_worker}
    jobs = [dict(base, cell=c.name, values=c.values, overrides=c.overrides) for c in all_cells]
    todo = [j for j in jobs if cellmod.check_written(out, j["cell"], j) is None]
    written = [j["cell"] for j in jobs if j not in todo]
    _say(quiet, f"{len(all_cells)} cells ({len(written)} already written, {len(todo)} to run), "
                f"methods {','.join(methods or ['all'])}, m = {realizations}, out {out}")
    ran, t0, timing = [], time.monotonic(), {}
    if todo:
        workers = workers or os.cpu_count() or 1
        client, cluster = _client(workers, threads_per_worker, scheduler, wait_workers, timeout)
        started = time.monotonic()
        try:
            n = len(client.scheduler_info()["workers"])
            where = f"scheduler {scheduler}" if scheduler else "a local cluster"
            _say(quiet, f"running on {where}: {n} workers")
            _run(client, todo, False if quiet else progress)
            timing["cells"] = time.monotonic() - started
            timing["start"] = started - t0
            # Run now: the cells written now (a task Dask ran again after its worker died with
            # the result, finds its cell written and writes nothing: counted once).
            ran = [j["cell"] for j in todo if cellmod.read_cell(out, j["cell"]) is not None]
            cellmod.remove_partials(out)   # of killed workers; no task is running now
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    rows = table.table(out, all_cells)
    spec = {k: v for k, v in base.items() if k not in ("out", "threads")}
    spec["grid"] = [a.to_dict() for a in axes]
    table.write_table(out, axes, rows, spec)
    paths = []
    if plots:
        import json
        with open(os.path.join(cellmod.cell_dir(out, all_cells[0].name), "summary.json")) as f:
            paths = figures.draw(out, axes, rows, json.load(f))
    _say(quiet, f"{len(ran)} cells run in {time.monotonic() - t0:.1f} s; results.csv, "
                f"results.json{''.join(', ' + os.path.basename(p) for p in paths)} in {out}")
    timing["total"] = time.monotonic() - t0
    return {"rows": rows, "ran": ran, "already_written": written, "figures": paths,
            "timing": timing}


def _run(client, jobs, show):
    """Submits every job and waits; a task whose worker died is retried by the scheduler
    (distributed's allowed-failures), an exception in one fails the sweep after the others."""
    from distributed import as_completed
    futures = [client.submit(cellmod.run_cell, j, key=f"ffrig-cell-{j['cell']}", pure=False)
               for j in jobs]
    bar = ProgressBar(len(futures), enabled=show)
    errors = []
    for fut in as_completed(futures):
        try:
            fut.result()
        except Exception as e:  # noqa: BLE001 - reported with the cell it came from
            errors.append(f"{fut.key}: {type(e).__name__}: {e}")
        bar.step()
    if errors:
        for e in errors:
            print(f"ffrig-sweep: {e}", file=sys.stderr)
        raise CellsFailed(f"{len(errors)} of {len(jobs)} cells failed (above); the others "
                          f"are written, a second run runs only the failed ones")
