"""examples/python/tune_task_log.py end to end: it makes its task logs, tunes them with every
instrument, agrees with its own NumPy eq. (4) for m1, and writes the two figures (PNG)."""
import os
import re
import subprocess
import sys

import ffrig
from conftest import SOURCE


def test_example_runs_end_to_end(tmp_path):
    script = os.path.join(SOURCE, "examples", "python", "tune_task_log.py")
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, script, "--out", str(out), "--tasks", "3"],
                       capture_output=True, text=True, timeout=240)
    print(p.stdout)
    assert p.returncode == 0, p.stderr
    for method in ffrig.methods():
        assert re.search(rf"^  {method} +theta_next = \[", p.stdout, re.M), method
    assert "m1 by NumPy" in p.stdout
    for name in ("theta.png", "error.png", "task_0000.lcmlog", "task_0001.lcmlog"):
        path = out / name
        assert path.exists() and path.stat().st_size > 1000, name
    assert (out / "theta.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
