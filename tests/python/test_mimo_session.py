"""ffrig.Session on a multi-axis config (issue 26): the gantry of examples/gantry tuned from
Python gives ffrig-session's numbers, every axis at lambda; one axis of [[axes]] is the one-axis
session."""
import os
import re

import numpy as np

import ffrig
from conftest import SOURCE, program, run

GANTRY = os.path.join(SOURCE, "examples", "gantry", "gantry.toml")
ONE_AXIS = os.path.join(SOURCE, "tests", "gantry", "one_axis.toml")


def test_gantry_session_from_python_is_ffrig_session():
    s = ffrig.Session(GANTRY)
    assert s.axes == ["x", "y"]
    assert s.theta_names == ["v[x,x]", "a[x,x]", "a[x,y]", "a[y,x]", "v[y,y]", "a[y,y]"]
    r = s.run(3)
    assert r["rms_e"].shape == (3, 2) and r["e"].shape == (3, 2, 3000)
    assert r["accepted"].shape == (3, 2) and r["accepted"].all()
    # Every axis's last rms(e) within 1.25 lambda; the first, from theta_init, far above it.
    ratio = r["rms_e"] / r["lambda"]
    assert (ratio[-1] <= 1.25).all() and (ratio[0] > 100).all(), ratio
    assert np.abs(r["final_theta"] / r["theta0"] - 1).max() < 1e-3
    assert isinstance(r["outcomes"][0], ffrig.MimoTaskOutcome)
    assert len(r["outcomes"][0].lambda_hat) == 2
    # ffrig-session's theta of every task, to its 9 printed digits.
    out = run([program("ffrig-session"), "--config", GANTRY, "--tasks", "3"])
    printed = [line for line in out.splitlines() if line.startswith("task ")]
    for j, line in enumerate(printed):
        theta = [float(v) for v in re.findall(r"= ([-0-9.e+]+)", line.split("theta = ")[1])]
        assert np.allclose(theta, r["theta"][j], rtol=1e-8, atol=0), (line, r["theta"][j])


def test_run_next_task_and_the_guard_per_axis():
    s = ffrig.Session(GANTRY)
    t = s.run_next_task()
    assert t.accepted == [True, True] and t.reasons == ["", ""]
    assert t.rms_e.shape == (2,) and t.update is not None
    assert np.array_equal(s.theta, t.theta_after)
    d = s.last_task
    assert len(d["e"]) == 2 and d["e"][1].shape == (3000,)


def test_one_axis_of_axes_is_the_one_axis_session():
    a = ffrig.Session(ONE_AXIS).run(3)
    b = ffrig.Session(os.path.join(SOURCE, "config", "paper.toml")).run(3)
    assert np.array_equal(a["theta"], b["theta"]) and np.array_equal(a["e"], b["e"])
