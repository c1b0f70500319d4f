"""One cell of the sweep: ffrig.run_study with the cell's overrides, written into
OUT/cells/<name>/ atomically (into a partial folder, renamed when complete), so that a worker
killed mid-cell leaves nothing that passes for a cell, and a retried cell is written once.

This is the Dask task; it runs in a worker process (any host that sees OUT)."""
import json
import os
import shutil
import signal
import socket
import time
import uuid

from .errors import SweepError

CELL_FILE = "sweep_cell.json"   # written last: a folder with it is a complete cell
PARTIAL_PREFIX = ".partial-"
# Test-only: FFRIG_TEST_SWEEP_KILL_AT=<cell name> makes the worker that runs that cell kill
# itself (SIGKILL) when the study's files are in its partial folder but the folder is not yet
# renamed (the worst moment), once per OUT (a marker file remembers it), so the retry completes.
KILL_ENV = "FFRIG_TEST_SWEEP_KILL_AT"
KILL_MARKER = ".test-killed-worker"


def cell_dir(out, name):
    return os.path.join(out, "cells", name)


def settings_of(job):
    """What makes a cell's numbers, besides its overrides: a written cell is reused only if these
    match."""
    return {k: job[k] for k in ("config", "fixed_overrides", "methods", "realizations",
                                "iterations", "count_tasks", "loop", "samples", "seed")}


def read_cell(out, name):
    """The cell's record (sweep_cell.json) if the cell is written, else None."""
    path = os.path.join(cell_dir(out, name), CELL_FILE)
    if not os.path.isfile(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise SweepError(f"{path}: unreadable ({e}); remove the folder to run the cell again")


def check_written(out, name, job):
    """The written cell's record, None if not written; SweepError if it was written by a sweep
    with other settings (its numbers would not belong in this table)."""
    rec = read_cell(out, name)
    if rec is None:
        return None
    theirs, ours = rec.get("settings", {}), settings_of(job)
    differ = sorted(k for k in ours if theirs.get(k) != ours[k])
    if differ:
        raise SweepError(f"{cell_dir(out, name)} was written with other settings ("
                         f"{', '.join(f'{k}: {theirs.get(k)!r}, now {ours[k]!r}' for k in differ)}"
                         f"): use another --out, or remove the folder")
    return rec


def _test_kill_hook(out, name):
    if os.environ.get(KILL_ENV) != name:
        return
    try:
        fd = os.open(os.path.join(out, KILL_MARKER), os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.close(fd)
    os.kill(os.getpid(), signal.SIGKILL)


def _worker_name():
    """The Dask worker's address (tcp://HOST:PORT: which host ran the cell), else host:pid."""
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def run_cell(job):
    """Runs one cell unless it is written; returns {"cell", "ran", "seconds", "worker"}."""
    out, name = job["out"], job["cell"]
    if check_written(out, name, job) is not None:
        return {"cell": name, "ran": False}
    import ffrig   # in the worker: the module beside this package

    partial = os.path.join(out, "cells", f"{PARTIAL_PREFIX}{name}-{uuid.uuid4().hex}")
    overrides = job["fixed_overrides"] + job["overrides"]
    t0 = time.perf_counter()
    config = ffrig.Config.load(job["config"], overrides=overrides)
    kwargs = {k: job[k] for k in ("realizations", "iterations", "count_tasks", "loop",
                                  "samples", "seed") if job[k] is not None}
    # As ffrig-study: a rational basis (Cff = B/A) is not affine in theta, its tasks are
    # simulated sample by sample.
    if config.to_dict().get("basis", {}).get("denominator"):
        kwargs["loop"] = "simulated"
    if job["lockstep"] is not None:
        kwargs["lockstep"] = job["lockstep"]
    ffrig.run_study(config, methods=job["methods"], threads=job["threads"], out=partial, **kwargs)
    seconds = time.perf_counter() - t0
    record = {"cell": name, "values": job["values"], "overrides": job["overrides"],
              "settings": settings_of(job), "seconds": seconds,
              "worker": _worker_name()}
    with open(os.path.join(partial, CELL_FILE), "w") as f:
        json.dump(record, f, indent=1)
    _test_kill_hook(out, name)
    try:
        os.rename(partial, cell_dir(out, name))
    except OSError:
        # Another attempt of this cell (a retry whose first worker was only slow) got there
        # first: its folder stands, this one goes; the cell is counted once.
        if read_cell(out, name) is None:
            raise
        shutil.rmtree(partial, ignore_errors=True)
        return {"cell": name, "ran": False}
    return {"cell": name, "ran": True, "seconds": seconds, "worker": record["worker"]}


def remove_partials(out):
    """Partial folders left by killed workers (one sweep per OUT at a time)."""
    cells = os.path.join(out, "cells")
    if not os.path.isdir(cells):
        return
    for entry in os.listdir(cells):
        if entry.startswith(PARTIAL_PREFIX):
            shutil.rmtree(os.path.join(cells, entry), ignore_errors=True)
