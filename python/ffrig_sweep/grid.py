"""The sweep's grid: `--grid key=v1,v2,...` axes, their product as cells, each cell's folder name
and the `--set` overrides it runs with. Values stay as the user wrote them (the folder says
`noise.lambda=2.5e-8`, not 2.5e-08), and each goes to the study as TOML, as `--set` takes it."""
import itertools
import re

from .errors import SweepError

KEY = re.compile(r"[A-Za-z0-9_-]+(\.[A-Za-z0-9_-]+)+")
MAX_VALUES = 10000   # per axis: a bound before anything is built from the list
MAX_CELLS = 100000


def split_values(text):
    """'1e-8,2.5e-8' -> ['1e-8', '2.5e-8']; commas inside [...], {...} or quotes do not split
    (a TOML array or string is one value)."""
    out, depth, quote, cur = [], 0, None, ""
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append(cur.strip())
            cur = ""
            continue
        cur += ch
    out.append(cur.strip())
    return out


class Axis:
    """One --grid axis: a config key (section.key) and its values, as written."""

    def __init__(self, key, values):
        self.key, self.values = key, values

    def to_dict(self):
        return {"key": self.key, "values": list(self.values)}


def parse_axis(spec):
    """'noise.lambda=1e-8,2.5e-8' -> Axis; SweepError naming the axis if it is not of that form."""
    where = f"--grid {spec!r}"
    key, eq, values = spec.partition("=")
    key = key.strip()
    if not eq or not KEY.fullmatch(key):
        raise SweepError(f"{where}: expected section.key=value1,value2,... (e.g. "
                         f"noise.lambda=1e-8,2.5e-8)")
    vals = split_values(values)
    if len(vals) > MAX_VALUES:
        raise SweepError(f"{where}: {len(vals)} values, at most {MAX_VALUES}")
    for v in vals:
        if not v:
            raise SweepError(f"{where}: an empty value")
        if "/" in v or "\0" in v or v in (".", ".."):
            raise SweepError(f"{where}: value {v!r} cannot be a folder name (no '/')")
    if len(set(vals)) != len(vals):
        raise SweepError(f"{where}: a value is given twice")
    return Axis(key, vals)


def check_axes(axes):
    keys = [a.key for a in axes]
    if not axes:
        raise SweepError("no --grid axis: give at least one, e.g. --grid noise.lambda=1e-8,1e-7")
    for k in keys:
        if keys.count(k) > 1:
            raise SweepError(f"--grid {k} is given twice: one axis per key")
    n = 1
    for a in axes:
        n *= len(a.values)
    if n > MAX_CELLS:
        raise SweepError(f"the grid has {n} cells, at most {MAX_CELLS}")


class Cell:
    """One point of the grid: its values {key: value as written}, folder name and overrides."""

    def __init__(self, index, values):
        self.index, self.values = index, values
        self.name = ",".join(f"{k}={v}" for k, v in values.items())
        self.overrides = [f"{k}={v}" for k, v in values.items()]


def cells(axes):
    """The product of the axes, the first axis slowest (the order the table lists them in)."""
    check_axes(axes)
    keys = [a.key for a in axes]
    return [Cell(i, dict(zip(keys, combo)))
            for i, combo in enumerate(itertools.product(*(a.values for a in axes)))]
