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


def test_example_says_in_one_line_what_is_missing_or_wrong(tmp_path):
    """Issue 29: another python3 without NumPy (here: -S, no site packages), and a task file
    that is not one, each end in one line naming the problem, not a traceback."""
    script = os.path.join(SOURCE, "examples", "python", "tune_task_log.py")
    p = subprocess.run([sys.executable, "-S", script, "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=60, env={"PATH": "/usr/bin:/bin"})
    assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "has no module" in p.stderr, p.stderr
    bad = tmp_path / "task_0000.lcmlog"
    bad.write_bytes(b"not an LCM log")
    p = subprocess.run([sys.executable, script, str(bad), "--insecure", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.startswith("tune_task_log.py: LogFileError: "), p.stderr
