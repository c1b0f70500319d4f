"""The module's own contract: config from a file or a dict, arrays in and out without copies
where the core keeps the data, and bad input raising the C++ error's type and message."""
import numpy as np
import pytest

import ffrig


@pytest.fixture(scope="module")
def task(config):
    s = ffrig.Session(config)
    s.run_next_task()
    return s.last_task


def test_config_from_dict_is_the_file(config):
    paper = ffrig.Config.load()
    empty = ffrig.Config.from_dict({})  # every key optional: the paper's setup
    for c in (empty, ffrig.Config.from_dict(paper.to_dict())):
        assert c.toml == ffrig.Config.from_toml(c.toml).toml
        assert np.array_equal(c.theta0, paper.theta0) and c.samples == paper.samples
        assert c.method == paper.method and c.names == paper.names
    changed = paper.updated({"tuning": {"method": "m1", "theta_init": np.array([20.0, 2e-5])},
                             "rig": {"samples": 3000}})
    assert changed.method == "m1" and changed.samples == 3000
    assert np.array_equal(changed.theta_init, [20.0, 2e-5])
    assert paper.method == "prop"  # updated() leaves the original as it was
    assert config.tasks == 4


def test_config_values_and_keys_come_from_the_loaders_table():
    paper = ffrig.Config.load()
    values = paper.values
    assert values["rig"]["Ts"] == paper.Ts and values["rig"]["samples"] == paper.samples
    assert values["tuning"]["method"] == "prop" and values["tuning"]["stop_level"] == 0.05
    assert [f["unit"] for f in values["basis"]["functions"]] == paper.units == ["kg", "kg s^2"]
    assert paper.basis.units == paper.units
    keys = ffrig.config_keys()
    # Every key of the table has its value in effect (or none that applies), and the reverse.
    listed = {(k["section"], k["key"]) for k in keys}
    assert {(s, k) for s, section in values.items() for k in section} <= listed
    ts = next(k for k in keys if k["section"] == "rig" and k["key"] == "Ts")
    assert ts["unit"] == "s" and ts["default"] == 5e-4 and ts["type"] == "number"
    own = ffrig.Config.from_dict({"basis": {"functions": [
        {"name": "a", "difference": 2, "unit": "N s^2/m"}, {"name": "s", "difference": 4}]}})
    assert own.units == ["N s^2/m", "kg s^2"]


def test_model_objects(config):
    ref = ffrig.Reference(config)
    assert ref.r.shape == (config.samples,) and ref.r[0] == ref.at(0.0)[0]
    assert abs(ref.final_position - ref.r[-1]) == 0.0
    basis = config.basis
    assert len(basis) == 2 and basis.names == config.names
    psi_r = basis.apply(ref.r)
    assert psi_r.shape == (config.samples, 2)
    # psi_a = (1 - 2q^-1 + q^-2) / Ts^2 applied to r: a second difference, by hand.
    k = 1000
    assert psi_r[k, 0] == pytest.approx((ref.r[k] - 2 * ref.r[k - 1] + ref.r[k - 2]) / config.Ts**2,
                                        rel=1e-12)
    # Cfb as the paper prints it (Sect. VI).
    assert np.allclose(config.feedback.den, [1, -2.736, 2.49, -0.7537], rtol=0, atol=1e-12)
    assert np.allclose(config.feedback.num, [0, 7.444e4, -1.47e5, 7.259e4], rtol=1e-12)
    plant = ffrig.Plant(config)
    p = plant.transfer_function
    # P = 1 / (Psi theta0): a double pole at z = 1 (the rigid body).
    assert np.sum(np.abs(p.poles() - 1.0) < 1e-6) == 2
    plant.begin_task(0)
    y = plant.respond_signal(np.zeros(100))
    assert y.shape == (100,) and np.all(np.isfinite(y))


def test_arrays_are_views(task, config):
    u = ffrig.estimate_update(task.r, task.y, task.e, task.theta, method="m1", config=config)
    for a in (u.theta_next, u.delta, u.std, u.covariance, task.r, task.e):
        assert a.base is not None and not a.flags.writeable  # a view of the C++ object's memory
    assert u.covariance.shape == (2, 2) and u.ci95.shape == (2, 2)
    assert np.array_equal(u.ci95[:, 0], u.ci95_low) and np.array_equal(u.ci95[:, 1], u.ci95_high)
    assert np.array_equal(u.theta_next, u.theta_prev + u.delta)
    with pytest.raises(ValueError):
        u.theta_next[0] = 1.0
    assert u.steps == 1 and u.residual_rms > 0 and u.cond >= 1


def test_exceptions_carry_type_and_message(task, config):
    r, y, e, theta = task.r, task.y.copy(), task.e, task.theta
    y[123] = np.nan
    with pytest.raises(ffrig.NonFiniteDataError) as info:
        ffrig.estimate_update(r, y, e, theta, config=config)
    err = info.value
    assert isinstance(err, ffrig.Error) and isinstance(err, ValueError)
    assert err.cpp_type == "ffrig::NonFiniteDataError" and err.sample == 123 and "y" in err.signal
    assert "123" in str(err)

    with pytest.raises(ffrig.LengthMismatchError, match="lengths differ") as info:
        ffrig.estimate_update(r, task.y[:-1], e, theta, config=config)
    assert info.value.cpp_type == "ffrig::LengthMismatchError"

    with pytest.raises(ffrig.LengthMismatchError, match="theta has 3 entries") as info:
        ffrig.estimate_update(r, task.y, e, np.r_[theta, 1.0], config=config)

    with pytest.raises(ffrig.ConfigError, match="unknown method 'm9'"):
        ffrig.estimate_update(r, task.y, e, theta, method="m9", config=config)
    with pytest.raises(ffrig.ConfigError, match="m2"):  # m2 without its second task
        ffrig.estimate_update(r, task.y, e, theta, method="m2", config=config)
    with pytest.raises(ffrig.IllConditionedError) as info:  # nothing excites the basis
        zero = np.zeros_like(r)
        ffrig.estimate_update(zero, zero, zero, theta, method="m1", config=config)
    assert info.value.cpp_type == "ffrig::IllConditionedError"
    with pytest.raises(ffrig.LengthMismatchError, match="1-D"):
        ffrig.estimate_update(np.c_[r, r], task.y, e, theta, config=config)
    with pytest.raises(TypeError):
        ffrig.estimate_update(None, task.y, e, theta, config=config)

    with pytest.raises(ffrig.ConfigError, match=r"bogus"):
        ffrig.Config.from_dict({"tuning": {"bogus": 1}})
    with pytest.raises(ffrig.ConfigError, match="not a TOML value"):
        ffrig.Config.from_dict({"tuning": {"method": object()}})


def test_task_log_errors(tmp_path, task, config, monkeypatch):
    # No key anywhere the module looks (the user's ~/.config/ffrig/bus.key is not this test's).
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("FFRIG_KEY_FILE", raising=False)
    bad = tmp_path / "garbage.lcmlog"
    bad.write_bytes(b"not an LCM log at all")
    with pytest.raises(ffrig.LogFileError) as info:
        ffrig.read_task_log(str(bad), config, insecure=True)
    assert info.value.cpp_type == "ffrig::rig::LogFileError"
    path = str(tmp_path / "task.lcmlog")
    ffrig.write_task_log(path, task, config)
    with pytest.raises(ffrig.AuthError):  # unsigned, and no key given: refused as the tuner does
        ffrig.read_task_log(path, config)
    other = config.updated({"basis": {"functions": [{"name": "a", "difference": 2},
                                                    {"name": "j", "difference": 3}]}})
    with pytest.raises(ffrig.TaskRefused, match="basis") as info:
        ffrig.read_task_log(path, other, insecure=True)
    assert info.value.task == task.task
