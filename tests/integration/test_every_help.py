"""Issue 29: every program in build/bin and every scripts/rig subcommand answers --help with its
usage on stdout and exit 0 (ffrig-lcm-pingpong --help crashed: it took --help for a mode and
read past argv). No bus, no root."""
import os
import re
import stat
import subprocess

import lab
import rig

BIN = os.path.join(lab.BUILD, "bin")
# The rig's programs; the GoogleTest binaries that share build/bin are tests, not programs.
programs = sorted(f for f in os.listdir(BIN)
                  if os.path.isfile(os.path.join(BIN, f)) and not f.endswith("_tests") and
                  os.stat(os.path.join(BIN, f)).st_mode & stat.S_IXUSR)
rig.check(len(programs) >= 12 and "ffrig-lcm-pingpong" in programs,
          f"build/bin holds the rig's programs ({programs})")
for name in programs:
    p = subprocess.run([os.path.join(BIN, name), "--help"], capture_output=True, text=True,
                       timeout=60, env=lab.env())
    rig.check(p.returncode == 0,
              f"{name} --help exits 0 ({p.returncode}: {p.stderr.strip()[:300]})")
    # Google Benchmark's programs (ffrig-bench-*) answer with their flags instead of "usage".
    usage = r"^usage:" if not name.startswith("ffrig-bench-") else r"--benchmark_filter"
    rig.check(re.search(usage, p.stdout, re.IGNORECASE | re.MULTILINE) is not None,
              f"{name} --help prints its usage on stdout ({p.stdout[:200]!r})")

# The launcher: its own --help names every command, and each command's --help works.
commands = ["demo", "up", "down", "status", "spy", "replay", "tune", "compare", "view", "report"]
p = lab.run_rig(lab.env(), "--help")
rig.check(p.returncode == 0 and p.stdout.startswith("usage: scripts/rig"),
          f"scripts/rig --help ({p.stderr.strip()})")
for c in commands:
    rig.check(f"scripts/rig {c}" in p.stdout, f"scripts/rig --help lists {c}")
    q = lab.run_rig(lab.env(), c, "--help")
    rig.check(q.returncode == 0 and q.stdout.startswith(f"usage: scripts/rig {c}"),
              f"scripts/rig {c} --help exits 0 with its usage ({q.returncode}: "
              f"{q.stderr.strip()[:300]})")
print("PASS")
