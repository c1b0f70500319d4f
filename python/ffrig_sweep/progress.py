"""Cells done, rate and ETA on one terminal line (as ffrig-study's realizations bar); silent
when stderr is not a terminal, unless asked for."""
import sys
import time


class ProgressBar:
    WIDTH = 30

    def __init__(self, total, enabled=None, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.done, self.start = total, 0, time.monotonic()

    def step(self, retried=0):
        self.done += 1
        if not self.enabled:
            return
        t = time.monotonic() - self.start
        rate = self.done / t if t > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        filled = self.WIDTH * self.done // max(self.total, 1)
        note = f"  ({retried} retried)" if retried else ""
        self.stream.write(f"\r[{'#' * filled}{' ' * (self.WIDTH - filled)}] {self.done}/"
                          f"{self.total} cells  {rate * 60:.1f}/min  ETA {eta:.0f} s{note} ")
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()
