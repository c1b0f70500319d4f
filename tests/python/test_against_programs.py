"""The bindings give the C++ programs' numbers bit for bit: an update from arrays equals
ffrig-tuner --log on the same task file, a session equals ffrig-session (and the in-process
engine's exact hex output), a study equals ffrig-study's theta.csv."""
import csv
import json
import os
import re

import numpy as np
import pytest

import ffrig
from conftest import TEST_BIN, program, run


def hexes(v):
    return [float(x).hex() for x in v]


def tasks_of(config, method, n):
    """The first n tasks of an in-process session with `method`, as Task objects."""
    s = ffrig.Session(config, method=method)
    out = []
    for _ in range(n):
        s.run_next_task()
        out.append(s.last_task)
    return out


@pytest.mark.parametrize("method", ffrig.methods())
def test_update_from_arrays_equals_tuner_log(method, config, config_file, tmp_path):
    pair = ffrig.tasks_per_update(method) == 2
    tasks = tasks_of(config, method, 2 if pair else 1)
    paths = []
    for t in tasks:
        paths.append(str(tmp_path / f"task_{t.task:04d}.lcmlog"))
        ffrig.write_task_log(paths[-1], t, config)
    cmd = [program("ffrig-tuner"), "--config", config_file, "--method", method, "--insecure"]
    for p in paths:
        cmd += ["--log", p]
    tuner = json.loads(run(cmd))

    # The task log read back through the binding of the rig's reader: the same arrays, exactly.
    logged = [ffrig.read_task_log(p, config, insecure=True) for p in paths]
    for a, b in zip(tasks, logged):
        assert b.task == a.task and hexes(b.theta) == hexes(a.theta)
        for signal in "rye":
            assert np.array_equal(getattr(a, signal), getattr(b, signal)), signal

    t = logged[0]
    kw = (dict(second_y=logged[1].y, second_e=logged[1].e, second_task=logged[1].task)
          if pair else {})
    u = ffrig.estimate_update(t.r, t.y, t.e, t.theta, method=method, config=config,
                              task=t.task, **kw)
    assert u.method == method
    assert hexes(u.theta_next) == hexes(tuner["theta_next"])
    assert hexes(u.theta_prev) == hexes(tuner["theta_prev"])
    assert hexes(u.delta) == hexes(tuner["delta"])
    assert hexes(u.std) == hexes(tuner["std"])
    assert hexes(u.ci95.ravel()) == hexes(np.ravel(tuner["ci95"]))
    assert float(u.cond).hex() == float(tuner["cond"]).hex()
    assert float(u.residual_rms).hex() == float(tuner["residual_rms"]).hex()
    assert u.steps == tuner["bootstrap_steps"] and u.samples == tuner["samples"]
    assert u.warnings == tuner["warnings"]
    # The same from the Task objects (estimate_task), and the covariance behind std.
    v = ffrig.estimate_task(t, logged[1] if pair else None, method=method, config=config)
    assert hexes(v.theta_next) == hexes(u.theta_next)
    assert np.array_equal(np.sqrt(np.diag(u.covariance)), u.std)


def test_session_equals_ffrig_session_and_engine(config, config_file):
    for method in ("prop", "m2"):
        result = ffrig.Session(config, method=method).run()
        n = config.tasks
        assert result["theta"].shape == (n, 2) and result["e"].shape == (n, config.samples)
        # ffrig-session prints theta with 9 significant digits: the same text.
        out = run([program("ffrig-session"), "--config", config_file, "--method", method])
        printed = re.findall(r"^task +(\d+)  theta = \[([^\]]*)\]  rms\(e\) = (\S+) m", out, re.M)
        assert len(printed) == n
        for j, (task, theta, rms) in enumerate(printed):
            assert int(task) == result["task"][j]
            assert theta == ", ".join(f"{x:.9g}" for x in result["theta"][j])
            assert rms == f"{result['rms_e'][j]:.3e}"
        # The in-process engine's exact output (hex floats, the integration tests' reference).
        engine = os.path.join(TEST_BIN, "inprocess_thetas")
        if not os.access(engine, os.X_OK):
            pytest.fail(f"{engine} is not built")
        exact = json.loads(run([engine, config_file, method]))
        for j, t in enumerate(exact["tasks"]):
            assert hexes(result["theta"][j]) == hexes(map(float.fromhex, t["theta_hex"].split()))
            assert bool(result["accepted"][j]) == t["accepted"]
        assert hexes(result["final_theta"]) == hexes(map(float.fromhex,
                                                         exact["final_theta_hex"].split()))


def test_study_equals_ffrig_study(config, config_file, tmp_path):
    methods = ["m1", "m2", "prop"]
    study = ffrig.run_study(config, methods=methods, realizations=3, iterations=2, threads=1,
                            out=str(tmp_path / "py"))
    assert study["theta"].shape == (3, 3, 3, 2)
    run([program("ffrig-study"), "--config", config_file, "--methods", ",".join(methods),
         "--realizations", "3", "--tasks", "2", "--threads", "2", "--no-plots",
         "--out", str(tmp_path / "cpp")])
    with open(tmp_path / "cpp" / "theta.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * 3 * 3
    for row in rows:
        mi, ri, ii = methods.index(row["method"]), int(row["realization"]), int(row["iteration"])
        got = study["theta"][mi, ri, ii]
        want = [float(row[f"theta_{n}"]) for n in study["names"]]
        assert hexes(got) == hexes(want), row
        assert study["updates"][mi, ri, ii] == int(row["updates"])
    # The files the binding wrote are ffrig-study's, byte for byte.
    for name in ("theta.csv", "summary.json", "report.md"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cpp" / name).read_bytes(), name
    s = study["summary"]
    with open(tmp_path / "cpp" / "summary.json") as f:
        js = json.load(f)
    for m in methods:
        for it_py, it_js in zip(s["methods"][m]["iterations"], js["methods"][m]["iterations"]):
            assert hexes(it_py["mean"]) == hexes(it_js["mean"])
            assert hexes(it_py["std"]) == hexes(it_js["std"])
