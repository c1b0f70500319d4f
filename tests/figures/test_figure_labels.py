"""figure_labels: names and units as the programs write them, limits and labels."""
import figure_labels as fl


def test_units_are_the_programs_by_position(tmp_path):
    # summary.json "names"/"units", session.json "theta_names"/"theta_units" (C++ Basis::units).
    assert fl.units_by_name(["v", "k", "i"], ["N s/m", "N s/m", "A"]) == {
        "v": "N s/m", "k": "N s/m", "i": "A"}
    # An output that predates the units claims none.
    assert fl.units_by_name(["a", "s"], None) == {"a": "", "s": ""}
    assert fl.units_by_name(["a", "s"], ["kg"]) == {"a": "kg", "s": ""}


def test_basis_names_from_config(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[basis]\nfunctions = [\n { name = "v", difference = 1 },\n'
                   ' { name = "k", coefficients = [2.0, -2.0] },\n'
                   ' { name = "i", coefficients = [1.0], unit = "A" },\n]\n')
    assert fl.basis_names(str(cfg)) == ["v", "k", "i"]


def test_limits_never_empty():
    lo, hi = fl.padded_limits([0.0, 0.0], 0.0)
    assert lo < 0.0 < hi
    lo, hi = fl.padded_limits([], 3e-5)
    assert lo < 3e-5 < hi
    lo, hi = fl.padded_limits([1.0, 2.0, 3.0], 2.0)
    assert lo < 1.0 and hi > 3.0


def test_scale_power_and_label():
    assert fl.scale_power(2.9e-5, 3.1e-5) == -5
    assert fl.scale_power(21.9, 22.1) == 0
    assert fl.scale_power(0.0, 0.0) == 0
    assert fl.axis_label("x", "kg s^2", -5) == "x [10$^{-5}$ kg s$^{2}$]"
    assert fl.axis_label("x", "") == "x"


def test_unit_powers_become_superscripts():
    assert fl.axis_label("x", "N s^2/m") == "x [N s$^{2}$/m]"
    assert fl.axis_label("x", "kg s^-1") == "x [kg s$^{-1}$]"
