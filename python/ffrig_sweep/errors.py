"""The sweep's one error type: bad input (a grid, an option, a folder that belongs to another
sweep), named in one line."""


class SweepError(Exception):
    """Bad input to the sweep; the message names what and where."""


class CellsFailed(SweepError):
    """Some cells raised (each named on stderr); the others are written."""
