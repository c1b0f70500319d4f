"""Issue 25: the module takes a rational config (examples/two_mass/stage.toml, Cff = B / A): the
names run over the numerator, then the denominator; ffrig.Session tunes it to the noise floor
with the in-process engine's theta sequence bit for bit (tests/integration/inprocess_thetas, the
engine of ffrig-session); its dict form is the file."""
import json
import os

import numpy as np

import ffrig
from conftest import SOURCE, TEST_BIN, run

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
