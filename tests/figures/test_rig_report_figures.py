"""The rig demo's figures (scripts/ffrig_rig/report.py) for any basis: one parameter, three with a
theta0 entry of 0 (which made the report divide by zero), labels with the basis' names and
units (session.json's theta_units, as ffrig-report writes them from the loaded basis). The
session is made up (session.json, servo.csv and rig.toml as ffrig-report and ffrig-config write
them), so no rig runs."""
import io
import json
import contextlib

import numpy as np
import pytest

from conftest import MASS_ONLY, OWN_STAGE, labels
from ffrig_rig import report


# theta's units as ffrig-report writes them for these configs (Basis::units: MASS_ONLY's own
# unit, the own stage's from the difference orders).
UNITS = {MASS_ONLY: ["N s^2/m"], OWN_STAGE: ["N s/m", "kg", "kg s"]}


def make_session(folder, config, theta0, theta_init):
    (folder / "rig.toml").write_text(config)
    tasks, rows = [], ["task,k,t,r,y,e"]
    theta = list(theta_init)
    for j in range(3):
        nxt = [t0 + 1e-3 * (i + 1) / (j + 1) for i, t0 in enumerate(theta0)]
        tasks.append({
            "task": j, "theta": theta, "rms_e": 1e-5 / (j + 1), "max_abs_e": 4e-5 / (j + 1),
            "update": {"theta_next": nxt, "ci95": [[v - 2e-3, v + 2e-3] for v in nxt]},
        })
        theta = nxt
        for k in range(200):
            t = k * 2.5e-4
            r = 0.05 * min(1.0, t / 0.02)
            e = 1e-5 / (j + 1) * np.sin(k / 7.0)
            rows.append(f"{j},{k},{t:.6f},{r},{r - e},{e}")
    (folder / "servo.csv").write_text("\n".join(rows) + "\n")
    rep = {"method": "prop", "clock": "lockstep", "seed": 1, "theta0": theta0, "tasks": tasks,
           "theta_units": UNITS[config],
           "final_theta": theta, "relative_error": None, "complete": True,
           "theta0_in_last_ci95": True}
    (folder / "session.json").write_text(json.dumps(rep))
    return rep


@pytest.mark.parametrize("config,theta0,theta_init,symbols,units", [
    (MASS_ONLY, [5.0], [4.0], ["a"], ["[N s$^{2}$/m]"]),
    (OWN_STAGE, [20.0, 5.0, 0.0], [15.0, 4.0, 0.0], ["v", "a", "j"],
     ["[N s/m]", "[kg]", "[kg s]"]),
], ids=["mass_only", "own_stage_vaj"])
def test_figures_for_any_basis(tmp_path, saved_figures, config, theta0, theta_init, symbols,
                               units):
    rep = make_session(tmp_path, config, theta0, theta_init)
    written = report.plot(str(tmp_path), rep)
    assert written == ["theta.png", "error.png", "error_rms.png"]
    for name in written:
        assert (tmp_path / name).stat().st_size > 1000
    theta_labels = labels(saved_figures["theta.png"])
    for s, u in zip(symbols, units):
        assert any(r"\mathrm{" + s + "}" in t and u in t for t in theta_labels), theta_labels
    # No offset or multiplier text floats over any axis: the scale is in the labels.
    for fig in saved_figures.values():
        for ax in fig.axes:
            assert not ax.yaxis.get_offset_text().get_visible() or \
                ax.yaxis.get_offset_text().get_text() == ""
    error_labels = labels(saved_figures["error.png"])
    assert "r [m]" in error_labels  # the reference overlay on e(t)
    assert any(t.startswith("e [") for t in error_labels)


def test_last_lines_name_every_parameter_and_survive_a_zero_theta0(tmp_path):
    rep = make_session(tmp_path, OWN_STAGE, [20.0, 5.0, 0.0], [15.0, 4.0, 0.0])
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        report.say_report(rep, str(tmp_path), "theta.png", 1.0)
    line = out.getvalue().splitlines()[0]
    final = line.split("final theta = [")[1].split("]")[0].split(", ")
    assert len(final) == 3
    assert "abs 1.0e-03" in line  # theta_j: theta0 = 0, so the absolute error
