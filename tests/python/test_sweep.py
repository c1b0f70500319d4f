"""ffrig-sweep and ffrig.sweep (python/ffrig_sweep/, python/src/sweep.cpp) on a local Dask
cluster: a cell equals ffrig-study with the same --set overrides byte for byte; a worker killed
at a chosen cell (FFRIG_TEST_SWEEP_KILL_AT, the worker kills itself when it starts that cell)
changes nothing in the table; a second run runs nothing; bad input fails before any cluster.
Run in a network namespace of its own (in_netns.sh: the cluster's TCP on its loopback only)."""
import csv
import os
import subprocess

import ffrig
from conftest import program

M = 6   # realizations per cell: the tests check identity, not statistics
GRID = ["--grid", "noise.lambda=1e-8,2.5e-8", "--grid", "rig.samples=2000,2500"]
CELLS = ["noise.lambda=1e-8,rig.samples=2000", "noise.lambda=1e-8,rig.samples=2500",
         "noise.lambda=2.5e-8,rig.samples=2000", "noise.lambda=2.5e-8,rig.samples=2500"]
STUDY_FILES = ["theta.csv", "summary.json", "config.toml", "report.md", "reference.csv",
               "worst_case.csv"]


def sweep(out, *args, env=None, check=True):
    cmd = [program("ffrig-sweep"), "--out", str(out), "--realizations", str(M), "--tasks", "3",
           "--no-plots"] + list(args)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                       env=dict(os.environ, **(env or {})))
    if check:
        assert p.returncode == 0, f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout}\n{p.stderr}"
    return p


def table(out):
    """results.csv without the time each cell took (the one column that varies)."""
    with open(os.path.join(out, "results.csv")) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        del r["seconds"]
    return rows


def cell_file(out, cell, name):
    with open(os.path.join(out, "cells", cell, name), "rb") as f:
        return f.read()


def test_cell_equals_ffrig_study_byte_for_byte(tmp_path):
    sweep(tmp_path / "sw", "--grid", "noise.lambda=2.5e-8", "--set", "rig.samples=2000",
          "--workers", "1")
    study = tmp_path / "study"
    p = subprocess.run([program("ffrig-study"), "--set", "rig.samples=2000", "--set",
                        "noise.lambda=2.5e-8", "--realizations", str(M), "--tasks", "3",
                        "--no-plots", "--out", str(study)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    for name in STUDY_FILES:
        with open(study / name, "rb") as f:
            assert cell_file(tmp_path / "sw", "noise.lambda=2.5e-8", name) == f.read(), name


def test_killed_worker_changes_nothing_and_second_run_runs_nothing(tmp_path):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    sweep(whole, *GRID, "--workers", "2")
    p = sweep(killed, *GRID, "--workers", "2", env={"FFRIG_TEST_SWEEP_KILL_AT": CELLS[2]})
    assert os.path.exists(killed / ".test-killed-worker"), "the worker did not kill itself"
    assert "4 cells (0 already written, 4 to run)" in p.stdout
    assert sorted(os.listdir(killed / "cells")) == CELLS, "a partial cell folder is left"
    assert table(killed) == table(whole)
    assert len(table(whole)) == 4 * len(ffrig.methods()) * 2   # cells x methods x parameters
    for c in CELLS:
        assert cell_file(killed, c, "theta.csv") == cell_file(whole, c, "theta.csv"), c
    before = {c: os.stat(killed / "cells" / c / "summary.json").st_mtime_ns for c in CELLS}
    again = sweep(killed, *GRID, "--workers", "2")
    assert "4 cells (4 already written, 0 to run)" in again.stdout
    assert "0 cells run" in again.stdout
    assert before == {c: os.stat(killed / "cells" / c / "summary.json").st_mtime_ns
                      for c in CELLS}
    assert table(killed) == table(whole)


def test_python_sweep_is_the_same_engine(tmp_path):
    out = tmp_path / "py"
    r = ffrig.sweep(out, ["noise.lambda=1e-8,2.5e-8"], realizations=M, iterations=3,
                    overrides=["rig.samples=2000"], workers=1, plots=False, quiet=True)
    assert sorted(r["ran"]) == ["noise.lambda=1e-8", "noise.lambda=2.5e-8"]
    assert [row["noise.lambda"] for row in r["rows"][:1]] == ["1e-8"]
    cli = tmp_path / "cli"
    sweep(cli, "--grid", "noise.lambda=1e-8,2.5e-8", "--set", "rig.samples=2000",
          "--workers", "1")
    assert table(out) == table(cli)
    again = ffrig.sweep(out, ["noise.lambda=1e-8,2.5e-8"], realizations=M, iterations=3,
                        overrides=["rig.samples=2000"], plots=False, quiet=True)
    assert again["ran"] == [] and len(again["already_written"]) == 2


def test_figure_of_a_numeric_axis(tmp_path):
    out = tmp_path / "fig"
    r = ffrig.sweep(out, ["noise.lambda=1e-8,1e-7"], realizations=M, iterations=3,
                    overrides=["rig.samples=2000"], methods=["m1", "prop"], workers=1,
                    quiet=True)
    assert r["figures"] == [str(out / "fig_noise.lambda.png")]
    with open(r["figures"][0], "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_bad_input_is_named_before_a_cluster_starts(tmp_path):
    for args, says in [(["--grid", "lambda=1"], "--grid 'lambda=1': expected section.key="),
                       (["--grid", "noise.lambda=1e-8,1e-8"], "a value is given twice"),
                       (["--grid", "noise.lambda=a/b"], "cannot be a folder name"),
                       (["--grid", "noise.lambda=\"x\""], "cell noise.lambda=\"x\": "),
                       ([], "no --grid axis")]:
        p = sweep(tmp_path / "bad", *args, check=False)
        assert p.returncode == 2 and says in p.stderr, (args, p.stderr)
        assert "running on" not in p.stdout


def test_cells_written_with_other_settings_are_refused(tmp_path):
    sweep(tmp_path / "o", "--grid", "rig.samples=2000", "--workers", "1")
    p = subprocess.run([program("ffrig-sweep"), "--out", str(tmp_path / "o"), "--realizations",
                        str(M + 1), "--tasks", "3", "--no-plots", "--grid", "rig.samples=2000"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    assert f"realizations: {M}, now {M + 1}" in p.stderr and "use another --out" in p.stderr
