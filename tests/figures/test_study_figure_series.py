"""ffrig-study's C++ Fig. 4-6 show what the reference rendering, scripts/study_plots.py, plots from
the same output folder: series by series (every realization's theta, the band, the mean, theta0,
the thinned e(t) and cumulative spectra), limits, labels and titles. A small study runs (m = 4,
2 updates, 2 methods, the own stage's v/a/j basis with a theta0 entry of 0); study_figure_series
prints the C++ figures' data for its folder, and study_plots.py draws the same folder here with
every matplotlib figure recorded (conftest.saved_figures)."""
import json
import os
import subprocess

import numpy as np
import pytest

from conftest import MASS_ONLY, OWN_STAGE
import study_plots

BIN = os.environ.get("FFRIG_BIN", "build/bin")
SERIES = os.environ.get("FFRIG_FIGURE_SERIES",
                        os.path.join("build", "tests", "figures", "study_figure_series"))


def nan_equal(a, b, rel=1e-12):
    a = np.array([np.nan if v is None else v for v in a], dtype=float)
    b = np.asarray(b, dtype=float)
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    np.testing.assert_allclose(a[ok], b[ok], rtol=rel, atol=0)


@pytest.fixture(params=[OWN_STAGE, MASS_ONLY], ids=["own_stage_vaj", "mass_only"])
def study(request, tmp_path):
    cfg = tmp_path / "stage.toml"
    cfg.write_text(request.param)
    out = tmp_path / "out"
    p = subprocess.run([os.path.join(BIN, "ffrig-study"), "--config", str(cfg), "--methods",
                        "m1,prop", "--realizations", "4", "--tasks", "2", "--threads", "1",
                        "--out", str(out), "--no-plots"], capture_output=True, text=True,
                       timeout=200)
    assert p.returncode == 0, p.stderr
    s = subprocess.run([SERIES, str(out)], capture_output=True, text=True, timeout=200)
    assert s.returncode == 0, s.stderr
    return out, json.loads(s.stdout)


def test_the_cpp_figures_show_what_study_plots_plots(study, saved_figures):
    out, cpp = study
    assert study_plots.draw(str(out), parallel=False)
    ref4 = saved_figures["fig4_theta.png"]
    f4 = cpp["fig4"]
    w, h = ref4.get_size_inches() * ref4.dpi
    assert (f4["width_px"], f4["height_px"]) == (round(w), round(h))
    assert f4["title"] == ref4._suptitle.get_text()
    k = len(f4["column_titles"])
    axes = ref4.axes
    for r, row in enumerate(f4["panels"]):
        assert f4["y_labels"][r] == axes[r * k].get_ylabel()
        for c, panel in enumerate(row):
            ax = axes[r * k + c]
            if r == 0:
                assert f4["column_titles"][c] == ax.get_title()
            if r == len(f4["panels"]) - 1:
                assert f4["x_label"] == ax.get_xlabel()
            np.testing.assert_allclose(f4["y_limits"][r], ax.get_ylim(), rtol=1e-12)
            [runs] = ax.collections
            segs = runs.get_segments()
            assert len(segs) == len(panel["runs"]) == 4  # every realization
            for mine, theirs in zip(panel["runs"], segs):
                nan_equal(mine, theirs[:, 1])
            assert panel["alpha"] == pytest.approx(runs.get_alpha())
            [band] = ax.patches
            xy = band.get_xy()  # closed: the first vertex again at the end, unless it is there
            if len(xy) == len(panel["band"]["x"]) + 1:
                xy = xy[:-1]
            nan_equal(panel["band"]["x"], xy[:, 0])
            nan_equal(panel["band"]["y"], xy[:, 1])
            mean, theta0 = ax.lines
            nan_equal(panel["mean"]["x"], mean.get_xdata())
            nan_equal(panel["mean"]["y"], mean.get_ydata())
            assert panel["theta0"] == pytest.approx(theta0.get_ydata()[0], rel=1e-15)

    for name, key in [("fig5_worst_case_error.png", "fig5"),
                      ("fig6_cumulative_spectrum.png", "fig6")]:
        ref, mine = saved_figures[name], cpp[key]
        w, h = ref.get_size_inches() * ref.dpi
        assert (mine["width_px"], mine["height_px"]) == (round(w), round(h))
        assert mine["title"] == ref._suptitle.get_text()
        ax0 = ref.axes[0]
        pos = ax0.get_position()
        assert mine["panel_width_px"] == pytest.approx(pos.width * w, rel=1e-9)
        assert mine["y_label"] == ax0.get_ylabel()
        assert mine["legend"] == [t.get_text() for t in ax0.get_legend().get_texts()]
        assert len(mine["panels"]) == len(ref.axes) == 2
        for panel, ax in zip(mine["panels"], ref.axes):
            assert panel["title"] == ax.get_title()
            assert mine["x_label"] == ax.get_xlabel()
            np.testing.assert_allclose(mine["x_limits"], ax.get_xlim(), rtol=1e-12)
            for line, theirs in zip(panel["lines"], ax.lines):
                # The same samples kept (thinned by the same pixel columns); the spectra by two
                # FFTs, which agree to rounding.
                nan_equal(line["x"], theirs.get_xdata())
                nan_equal(line["y"], theirs.get_ydata(), rel=1e-12 if key == "fig5" else 1e-9)
