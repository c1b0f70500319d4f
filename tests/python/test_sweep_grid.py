"""ffrig_sweep's grid (python/ffrig_sweep/grid.py), no cluster: axes as written, their product
in order, folder names and overrides, and bad axes named."""
import pytest

from ffrig_sweep import SweepError, grid


def test_values_stay_as_written_and_toml_values_are_one_value():
    a = grid.parse_axis("tuning.theta_init=[16.0, 1e-5],[20.0, 2e-5]")
    assert a.values == ["[16.0, 1e-5]", "[20.0, 2e-5]"]
    assert grid.parse_axis('tuning.method="m1","pr,op"').values == ['"m1"', '"pr,op"']
    assert grid.parse_axis("noise.lambda=2.5e-8, 1e-7").values == ["2.5e-8", "1e-7"]


def test_cells_are_the_product_first_axis_slowest():
    cells = grid.cells([grid.parse_axis("noise.lambda=1e-8,2.5e-8"),
                        grid.parse_axis("rig.samples=2000,6000")])
    assert [c.name for c in cells] == [
        "noise.lambda=1e-8,rig.samples=2000", "noise.lambda=1e-8,rig.samples=6000",
        "noise.lambda=2.5e-8,rig.samples=2000", "noise.lambda=2.5e-8,rig.samples=6000"]
    assert cells[2].overrides == ["noise.lambda=2.5e-8", "rig.samples=2000"]
    assert [c.index for c in cells] == [0, 1, 2, 3]


@pytest.mark.parametrize("spec, says", [
    ("lambda=1", "expected section.key="), ("noise.lambda", "expected section.key="),
    ("noise.lambda=1,,2", "an empty value"), ("noise.lambda=1,1", "given twice"),
    ("noise.lambda=a/b", "folder name"), ("noise.lambda=..", "folder name")])
def test_bad_axes_are_named(spec, says):
    with pytest.raises(SweepError, match=says):
        grid.parse_axis(spec)


def test_an_axis_twice_and_no_axis_are_refused():
    with pytest.raises(SweepError, match="given twice"):
        grid.cells([grid.parse_axis("rig.seed=1"), grid.parse_axis("rig.seed=2")])
    with pytest.raises(SweepError, match="no --grid axis"):
        grid.cells([])
