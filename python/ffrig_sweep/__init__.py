"""ffrig_sweep: grids of ffrig's study on Dask distributed (ffrig-sweep, ffrig.sweep)."""
from .engine import sweep
from .errors import SweepError

__all__ = ["sweep", "SweepError"]
