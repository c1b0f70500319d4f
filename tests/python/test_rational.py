"""Issue 25: the module takes a rational config (examples/two_mass/stage.toml, Cff = B / A): the
names run over the numerator, then the denominator; ffrig.Session tunes it to the noise floor
with the in-process engine's theta sequence bit for bit (tests/integration/inprocess_thetas, the
engine of ffrig-session); its dict form is the file; an update from its arrays is ffrig-tuner's
on its task log, bit for bit; run_study takes it (tasks simulated) and writes ffrig-study's files
byte for byte."""
import json
import os

import numpy as np

import ffrig
from conftest import BIN, SOURCE, TEST_BIN, run

STAGE = os.path.join(SOURCE, "examples", "two_mass", "stage.toml")
LAMBDA = 2e-8


def test_session_tunes_the_rational_two_mass_stage(tmp_path):
    c = ffrig.Config.load(STAGE).updated({"rig": {"tasks": 3}})
    assert c.names == ["a", "j", "s", "d1", "d2"] and c.theta0.shape == (5,)
    out = ffrig.Session(c).run()
    assert out["theta"].shape == (3, 5) and out["accepted"].all()
    assert out["rms_e"][-1] <= 1.25 * LAMBDA, out["rms_e"]
    cfg = tmp_path / "rig.toml"
    cfg.write_text(c.toml)
    expected = json.loads(run([os.path.join(TEST_BIN, "inprocess_thetas"), str(cfg)]))
    for row, e in zip(out["theta"], expected["tasks"]):
        assert list(row) == [float.fromhex(h) for h in e["theta_hex"].split()]
    assert list(out["final_theta"]) == [float.fromhex(h)
                                        for h in expected["final_theta_hex"].split()]


def test_rational_config_round_trips_as_a_dict():
    c = ffrig.Config.load(STAGE)
    d = ffrig.Config.from_dict(c.to_dict())
    assert d.names == c.names and np.array_equal(d.theta0, c.theta0)
    assert np.array_equal(d.theta_init, c.theta_init)


def hexes(v):
    return [float(x).hex() for x in v]


def test_rational_update_from_arrays_equals_the_tuner_on_its_task_log(tmp_path):
    # One task of the stage through write_task_log, ffrig-tuner --log and estimate_update: the
    # same five-parameter update, bit for bit.
    c = ffrig.Config.load(STAGE).updated({"rig": {"tasks": 1}})
    cfg = tmp_path / "rig.toml"
    cfg.write_text(c.toml)
    s = ffrig.Session(c)
    s.run_next_task()
    t = s.last_task
    log = str(tmp_path / "task_0000.lcmlog")
    ffrig.write_task_log(log, t, c)
    tuner = json.loads(run([os.path.join(BIN, "ffrig-tuner"), "--config", str(cfg), "--log", log,
                            "--insecure"]))
    u = ffrig.estimate_update(t.r, t.y, t.e, t.theta, config=c, task=t.task)
    assert len(u.theta_next) == 5
    assert hexes(u.theta_next) == hexes(tuner["theta_next"])
    assert hexes(u.std) == hexes(tuner["std"])
    assert hexes(ffrig.estimate_task(t, config=c).theta_next) == hexes(u.theta_next)


def test_run_study_takes_a_rational_config_as_ffrig_study_does(tmp_path):
    # B/A is not affine in theta: run_study simulates the tasks (as ffrig-study says it does),
    # and writes ffrig-study's files byte for byte.
    c = ffrig.Config.load(STAGE)
    cfg = tmp_path / "rig.toml"
    cfg.write_text(c.toml)
    methods = ["m1", "prop"]
    study = ffrig.run_study(c, methods=methods, realizations=2, iterations=2, threads=1,
                            out=str(tmp_path / "py"))
    assert study["names"] == ["a", "j", "s", "d1", "d2"]
    assert study["theta"].shape == (2, 2, 3, 5)
    assert np.isfinite(study["theta"]).all()
    out = run([os.path.join(BIN, "ffrig-study"), "--config", str(cfg), "--methods",
               ",".join(methods), "--realizations", "2", "--tasks", "2", "--threads", "1",
               "--no-plots", "--out", str(tmp_path / "cpp")])
    assert "--loop simulated" in out
    for name in ("theta.csv", "summary.json", "report.md"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cpp" / name).read_bytes(), name
