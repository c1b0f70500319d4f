"""ffrig-study's Fig. 4-6 for any basis: one parameter, and the own stage's three with a theta0
entry of 0 (which made the plotting fail while the study still claimed fig4-6). A small study
(m = 4, 2 updates, 2 methods) runs and draws them (in C++: PNG files of the reference rendering's
size, not blank); the reference rendering, study_plots.py, then draws them again in this process
to read their labels. A drawing that fails, in C++ or in Python, is named and exits 3, and the
study does not say it wrote the figures."""
import os
import struct
import subprocess

import matplotlib.image
import numpy as np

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


def png_size(path):
    """(width, height) from a PNG's signature and IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", path
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("config,expected", [
    (MASS_ONLY, [("a", "[N s$^{2}$/m]")]),
    (OWN_STAGE, [("v", "[N s/m]"), ("a", "[kg]"), ("j", " kg s]")]),  # theta_j: [10^p kg s]
], ids=["mass_only", "own_stage_vaj"])
def test_study_figures_for_any_basis(tmp_path, saved_figures, config, expected):
    p, out = run_study(tmp_path, config)
    assert p.returncode == 0, p.stderr
    assert "fig4-6 PNG" in outputs_line(p)
    drawn = {}
    for name in study_plots.FIGURES:
        drawn[name] = png_size(out / name)
        pixels = matplotlib.image.imread(out / name)[..., :3]
        white = np.all(pixels > 0.99, axis=-1).mean()
        assert 0.5 < white < 0.97, (name, white)  # a page with a figure on it
        assert np.any(np.abs(pixels[..., 0] - pixels[..., 2]) > 0.3), name  # in colour
    assert study_plots.draw(str(out), parallel=False)  # in this process, to be recorded
    for name, fig in saved_figures.items():  # the reference rendering's size
        w, h = fig.get_size_inches() * fig.dpi
        assert drawn[name] == (round(w), round(h)), name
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
    p, out = run_study(tmp_path, MASS_ONLY, "--plots", "python", "--python", "/bin/false")
    assert p.returncode == 3
    assert "fig4-6" not in outputs_line(p)
    assert "plotting failed" in p.stderr and "fig4_theta.png" in p.stderr
    assert not (out / "fig4_theta.png").exists()


def test_a_figure_that_cannot_be_written_is_named_and_not_claimed(tmp_path):
    taken = tmp_path / "out" / "fig5_worst_case_error.png"  # a folder in the figure's place
    taken.mkdir(parents=True)
    (taken / "keep").write_text("x")
    p, out = run_study(tmp_path, MASS_ONLY)
    assert p.returncode == 3, p.stderr
    assert "fig4-6" not in outputs_line(p)
    assert "plotting failed" in p.stderr and "not written: fig5_worst_case_error.png" in p.stderr
    assert (out / "theta.csv").exists()  # the data files are there


def test_no_plotting_device_is_named_and_no_figure_claimed(tmp_path, monkeypatch):
    monkeypatch.setenv("PLPLOT_DRV_DIR", str(tmp_path / "no-drivers"))
    p, out = run_study(tmp_path, MASS_ONLY)
    assert p.returncode == 3, p.stderr
    assert "fig4-6" not in outputs_line(p)
    assert "memcairo" in p.stderr and "fig4_theta.png" in p.stderr
    assert not (out / "fig4_theta.png").exists()
