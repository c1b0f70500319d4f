"""Shared by the figure tests: the scripts' folder on the path, and a recorder of every matplotlib
Figure saved, so that a test reads the labels the figure really has."""
import os
import sys

import pytest

SOURCE = os.environ.get("FFRIG_SOURCE_DIR",
                        os.path.dirname(os.path.dirname(os.path.dirname(
                               os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))

# The own stage of README's walk-through (examples/own_stage/): a 5 kg mass with viscous friction
# 20 N s/m at Ts = 0.25 ms, PID + lead, a v/a/j basis with theta0 = [20, 5, 0].
OWN_STAGE = """
[rig]
Ts = 2.5e-4
samples = 6000
[basis]
functions = [
  { name = "v", difference = 1 },
  { name = "a", difference = 2 },
  { name = "j", difference = 3 },
]
[plant]
form = "exact"
theta0 = [20.0, 5.0, 0.0]
[feedback]
num = [0.0, 878378.5224813683, -1731679.1983034026, 853443.1065845719]
den = [1.0, -1.827739600912906, 0.827739600912906]
[noise]
model = "white"
lambda = 1e-7
[reference]
start_time = 0.05
dwell = 0.2
moves = [0.05, -0.05]
v_max = 0.25
a_max = 5.0
j_max = 500.0
[tuning]
theta_init = [15.0, 4.0, 0.0]
[limits]
min_step = [1.0, 0.25, 0.01]
"""

# One parameter, the mass alone, on the same stage without friction; its basis function as
# coefficients ((1 - q^-1)^2 / Ts^2) with a unit of its own (kg written as N s^2/m).
MASS_ONLY = (OWN_STAGE
             .replace('  { name = "v", difference = 1 },\n', "")
             .replace('  { name = "j", difference = 3 },\n', "")
             .replace('{ name = "a", difference = 2 }',
                      '{ name = "a", coefficients = [1.6e7, -3.2e7, 1.6e7], unit = "N s^2/m" }')
             .replace("theta0 = [20.0, 5.0, 0.0]", "theta0 = [5.0]")
             .replace("theta_init = [15.0, 4.0, 0.0]", "theta_init = [4.0]")
             .replace("min_step = [1.0, 0.25, 0.01]", "min_step = [0.25]"))


@pytest.fixture
def saved_figures(monkeypatch):
    """{file name: Figure} of every figure saved while the test runs (saved for real as well)."""
    from matplotlib.figure import Figure

    saved = {}
    original = Figure.savefig

    def record(self, fname, *args, **kwargs):
        saved[os.path.basename(str(fname))] = self
        return original(self, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    return saved


def labels(fig):
    """Every axis label and title text of a figure, for asserting on."""
    out = []
    for ax in fig.axes:
        out += [ax.get_xlabel(), ax.get_ylabel(), ax.get_title()]
    return [t for t in out if t]
