"""Axis labels and tick formats shared by ffrig's figures (the study's, the flexibility study's
and the rig demo's), for any basis.

theta's unit per basis function is not derived here: the loaded basis carries it (C++
BasisFunction::unit, from the config's `unit = "..."` or psi's zeros at q = 1), and the programs
write it beside the names (summary.json "units", session.json "theta_units").

Only the standard library is imported here (tomllib), so that a caller can import this module
before matplotlib.
"""
import math
import os
import re
import tomllib


def _default_basis_functions():
    """[basis] functions of the shipped default config (paper.toml), which an absent key keeps."""
    here = os.path.dirname(os.path.abspath(__file__))
    for path in (os.path.join(here, "paper.toml"),                        # share/ffrig/
                 os.path.join(here, os.pardir, "config", "paper.toml")):  # the source tree
        if os.path.exists(path):
            with open(path, "rb") as f:
                return tomllib.load(f).get("basis", {}).get("functions", [])
    return []


def _basis_functions(config_path):
    functions = None
    if config_path and os.path.exists(config_path):
        with open(config_path, "rb") as f:
            functions = tomllib.load(f).get("basis", {}).get("functions")
    if functions is None:
        functions = _default_basis_functions()
    return [fn for fn in functions if isinstance(fn, dict) and "name" in fn]


def basis_names(config_path):
    """The parameter names of the config's basis, in order (theta_i multiplies the i-th)."""
    return [fn["name"] for fn in _basis_functions(config_path)]


def units_by_name(names, units):
    """{name: unit} from a program's names and units lists (summary.json "names" and "units",
    session.json "theta_names" and "theta_units"); a name without a unit gets "" (none claimed:
    an output that predates the units)."""
    units = units if isinstance(units, list) else []
    return {n: (units[i] if i < len(units) and isinstance(units[i], str) else "")
            for i, n in enumerate(names)}


def _tex_unit(unit):
    """'kg s^2', 'N s^2/m' -> mathtext superscripts for the powers; the rest as written."""
    return re.sub(r"\^(-?\d+)", r"$^{\1}$", unit)


def theta_symbol(name):
    """theta_<name> as mathtext (theta with the name as subscript), plain text if unusual."""
    if name.replace("_", "").isalnum() and name.isascii():
        return r"$\theta_\mathrm{" + name.replace("_", r"\_") + "}$"
    return "theta_" + name


def axis_label(what, unit, power=0):
    """'what [10^power unit]', e.g. theta_s [10^-5 kg s^2]; the scale written into the unit, so
    that no offset or multiplier text floats over the axis."""
    scale = f"10$^{{{power}}}$ " if power else ""
    u = _tex_unit(unit) if unit else ""
    if not scale and not u:
        return what
    return f"{what} [{scale}{u}]".replace(" ]", "]")


def scale_power(lo, hi):
    """The power of ten the tick labels of [lo, hi] are written in: 0 for magnitudes from 1e-2 to
    1e4, else the decade of the larger end (so 3.0001e-5 reads 3.0001 on a 10^-5 axis)."""
    big = max(abs(lo), abs(hi))
    if not math.isfinite(big) or big == 0.0:
        return 0
    p = math.floor(math.log10(big))
    return 0 if -2 <= p <= 4 else p


def plain_ticks(axis, power=0):
    """Tick labels without offset notation ('+2e1', '1e-5+5') and, for power != 0, in units of
    10^power (the scale goes into the axis label, axis_label above)."""
    from matplotlib.ticker import ScalarFormatter

    fmt = ScalarFormatter(useOffset=False)
    fmt.set_powerlimits((power, power) if power else (-99, 99))
    axis.set_major_formatter(fmt)
    axis.get_offset_text().set_visible(False)


def padded_limits(values, anchor, rel_pad=0.6):
    """y limits around the bulk of values (0.5 to 99.5 percentile) and anchor (theta0); never
    empty, also when every value equals anchor or anchor is 0."""
    finite = sorted(v for v in values if math.isfinite(v))
    if finite:
        lo = finite[int(0.005 * (len(finite) - 1))]
        hi = finite[int(math.ceil(0.995 * (len(finite) - 1)))]
    else:
        lo = hi = anchor
    lo, hi = min(lo, anchor), max(hi, anchor)
    span = hi - lo
    if span <= 1e-12 * max(abs(lo), abs(hi)):
        span = max(abs(anchor) * 1e-6, 1e-12)
    pad = span * rel_pad
    return lo - pad, hi + pad


def length_unit(max_abs):
    """(factor, unit) to show lengths of magnitude max_abs [m] in nm, µm, mm or m."""
    for factor, unit in ((1e9, "nm"), (1e6, "µm"), (1e3, "mm")):
        if max_abs * factor < 1000.0:
            return factor, unit
    return 1.0, "m"
