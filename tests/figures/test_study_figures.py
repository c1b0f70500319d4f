"""ffrig-study's Fig. 4-6 for any basis: one parameter, and the own stage's three with a theta0
entry of 0 (which made the plotting fail while the study still claimed fig4-6). A small study
(m = 4, 2 updates, 2 methods) runs; its figures are then drawn again in this process to read
their labels."""
import os
import subprocess

import pytest

from conftest import MASS_ONLY, OWN_STAGE, labels
import study_plots

FFRIG_STUDY = os.path.join(os.environ.get("FFRIG_BIN", "build/bin"), "ffrig-study")


def outputs_line(p):
    """ffrig-study's line naming what it wrote ("outputs in DIR (report.md, ...)")."""
    [line] = [x for x in p.stdout.splitlines() if x.startswith("outputs in ")]
    return line


def run_study(tmp_path, config, *extra):
    cfg = tmp_path / "stage.toml"
    cfg.write_text(config)
    out = tmp_path / "out"
    p = subprocess.run([FFRIG_STUDY, "--config", str(cfg), "--methods", "m1,prop",
                        "--realizations", "4", "--tasks", "2", "--threads", "1",
                        "--out", str(out), *extra], capture_output=True, text=True, timeout=200)
    return p, out


@pytest.mark.parametrize("config,expected", [
    (MASS_ONLY, [("a", "[N s$^{2}$/m]")]),
    (OWN_STAGE, [("v", "[N s/m]"), ("a", "[kg]"), ("j", " kg s]")]),  # theta_j: [10^p kg s]
], ids=["mass_only", "own_stage_vaj"])
def test_study_figures_for_any_basis(tmp_path, saved_figures, config, expected):
    p, out = run_study(tmp_path, config)
    assert p.returncode == 0, p.stderr
    assert "fig4-6 PNG" in outputs_line(p)
    for name in study_plots.FIGURES:
        assert (out / name).stat().st_size > 1000, name
    assert study_plots.draw(str(out), parallel=False)  # in this process, to be recorded
    fig4 = labels(saved_figures["fig4_theta.png"])
    for name, unit in expected:
        mine = [t for t in fig4 if r"\mathrm{" + name + "}" in t]
        assert len(mine) == 1 and unit in mine[0], fig4
    assert "e [nm]" in labels(saved_figures["fig5_worst_case_error.png"])
    # One y scale per parameter across the methods, and no offset text anywhere.
    ax4 = saved_figures["fig4_theta.png"].axes
    n_methods = 2
    for r in range(len(expected)):
        row = ax4[r * n_methods:(r + 1) * n_methods]
        assert len({ax.get_ylim() for ax in row}) == 1
    for fig in saved_figures.values():
        for ax in fig.axes:
            assert not ax.yaxis.get_offset_text().get_visible()


def test_a_failed_plotter_is_reported_and_no_figure_claimed(tmp_path):
    p, out = run_study(tmp_path, MASS_ONLY, "--python", "/bin/false")
    assert p.returncode == 3
    assert "fig4-6" not in outputs_line(p)
    assert "plotting failed" in p.stderr and "fig4_theta.png" in p.stderr
    assert not (out / "fig4_theta.png").exists()
