"""figure_labels: theta's unit from the basis, by hand-derived cases."""
import figure_labels as fl


def test_units_of_derivative_orders():
    # theta_i psi_i r is a force [N = kg m s^-2]; psi_i r is the k-th derivative [m s^-k].
    assert [fl.unit_of_order(k) for k in range(6)] == [
        "N/m", "N s/m", "kg", "kg s", "kg s^2", "kg s^3"]


def test_zeros_at_one_counts_difference_factors():
    Ts = 2.5e-4
    assert fl.zeros_at_one([1.0, -2.0, 1.0]) == 2
    assert fl.zeros_at_one([c / Ts**4 for c in (1, -4, 6, -4, 1)]) == 4
    assert fl.zeros_at_one([1.0, -1.0, 0.0]) == 1
    assert fl.zeros_at_one([1.0, 0.5]) == 0
    assert fl.zeros_at_one([3.0]) == 0


def test_basis_units_from_config(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[basis]\nfunctions = [\n { name = "v", difference = 1 },\n'
                   ' { name = "k", coefficients = [2.0, -2.0] },\n'
                   ' { name = "i", coefficients = [1.0], unit = "A" },\n]\n')
    assert fl.basis_names(str(cfg)) == ["v", "k", "i"]
    assert fl.basis_units(str(cfg), ["v", "k", "i", "x"]) == {
        "v": "N s/m", "k": "N s/m", "i": "A", "x": ""}


def test_absent_basis_is_the_papers():
    assert fl.basis_units("/nonexistent.toml", ["a", "s"]) == {"a": "kg", "s": "kg s^2"}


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
