"""scripts/setup.sh on a machine that lacks packages, without touching this machine's packages:
the install step runs with shims on PATH for dpkg-query (which answers like the real one: exit 1
and "no packages found matching P" on stderr for a package it has never heard of, a status line
for one that was removed), apt-get and sudo (which record their arguments), id (root or not) and
cmake (records the build step). Asserted: exactly the missing packages are installed, the build
goes on after the install, a failing apt-get is named with what it was installing, and each
step says what it does, shows its progress and keeps its full output in the log it names.

  python3 test_setup_shims.py [SETUP_SH]    (default: the checkout's scripts/setup.sh)
"""
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SETUP = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else \
    os.path.join(HERE, "..", "..", "scripts", "setup.sh")
failures = 0


def check(ok, what):
    global failures
    print(("ok      " if ok else "FAILED  ") + what, flush=True)
    failures += 0 if ok else 1


DPKG_QUERY = r'''#!/usr/bin/env python3
# dpkg-query -W -f=FORMAT PKG...: installed packages print a status line; $MISSING_NEVER are
# unknown to dpkg (stderr line, exit 1); $MISSING_REMOVED were removed (config files remain).
import os, sys
never = os.environ.get("MISSING_NEVER", "").split()
removed = os.environ.get("MISSING_REMOVED", "").split()
pkgs = [a for a in sys.argv[1:] if not a.startswith("-")]
rc = 0
for p in pkgs:
    if p in never:
        print(f"dpkg-query: no packages found matching {p}", file=sys.stderr)
        rc = 1
    elif p in removed:
        print(f"{p} deinstall ok config-files")
    else:
        print(f"{p} install ok installed")
sys.exit(rc)
'''
RECORDER = '''#!/bin/sh
echo "$(basename "$0") $*" >> "$SHIM_LOG"
if [ "$(basename "$0")" = apt-get ] && [ "$1" = install ]; then
  # As apt-get prints it: the count with dependencies, then dpkg's line for each package.
  pkgs=$(for a in "$@"; do case "$a" in -*|install) ;; *) echo "$a";; esac; done)
  echo "0 upgraded, $(echo "$pkgs" | wc -l) newly installed, 0 to remove and 0 not upgraded."
  for p in $pkgs; do echo "Setting up $p (1.0-1) ..."; done
  exit "${APT_INSTALL_RC:-0}"
fi
if [ "$(basename "$0")" = cmake ] && [ "$1" = --build ] && [ -n "$BUILD_LINES" ]; then
  # CMake's Makefile output: a percentage line per object, then the end.
  i=1
  while [ $i -le "$BUILD_LINES" ]; do
    echo "[$(printf '%3d' $((i * 100 / BUILD_LINES)))%] Building CXX object obj$i.o"; i=$((i + 1))
  done
  echo "[100%] Built target all"
  exit "${BUILD_RC:-0}"
fi
exit 0
'''
SUDO = '''#!/bin/sh
echo "sudo $*" >> "$SHIM_LOG"
exec "$@"
'''
ID = '''#!/bin/sh
[ "$1" = -u ] && { echo "${SHIM_UID:-0}"; exit 0; }
exec /usr/bin/id "$@"
'''


def setup_tree(tmp):
    """A copy of setup.sh in a checkout of its own, and the shims."""
    repo = os.path.join(tmp, "repo")
    os.makedirs(os.path.join(repo, "scripts"))
    shutil.copy(SETUP, os.path.join(repo, "scripts", "setup.sh"))
    bin_dir = os.path.join(tmp, "bin")
    os.makedirs(bin_dir)
    for name, text in [("dpkg-query", DPKG_QUERY), ("apt-get", RECORDER), ("cmake", RECORDER),
                       ("sudo", SUDO), ("id", ID)]:
        path = os.path.join(bin_dir, name)
        with open(path, "w") as f:
            f.write(text)
        os.chmod(path, 0o755)
    return repo, bin_dir


def run_setup(never="", removed="", uid="0", apt_rc="0", build_lines="", build_rc="0",
              logs=None):
    """setup.sh with the shims; `logs`, if given, gets the text of the logs setup wrote."""
    with tempfile.TemporaryDirectory() as tmp:
        repo, bin_dir = setup_tree(tmp)
        log = os.path.join(tmp, "shim.log")
        env = dict(os.environ, PATH=bin_dir + ":" + os.environ["PATH"], SHIM_LOG=log,
                   MISSING_NEVER=never, MISSING_REMOVED=removed, SHIM_UID=uid,
                   APT_INSTALL_RC=apt_rc, BUILD_LINES=build_lines, BUILD_RC=build_rc)
        env.pop("FFRIG_SKIP_INSTALL", None)
        env.pop("FFRIG_CMAKE_ARGS", None)
        p = subprocess.run(["bash", os.path.join(repo, "scripts", "setup.sh")], env=env,
                           capture_output=True, text=True, timeout=60)
        calls = open(log).read().splitlines() if os.path.exists(log) else []
        if logs is not None:
            for name in ("setup-packages.log", "build.log", "configure.log"):
                path = os.path.join(repo, "build", name)
                if os.path.exists(path):
                    logs[name] = open(path).read()
        return p, calls


def installs(calls):
    """The packages of every `apt-get install` call, in order."""
    out = []
    for c in calls:
        words = c.split()
        if words[0] == "apt-get" and "install" in words:  # (sudo's own line is not counted)
            out += [w for w in words[words.index("install") + 1:] if not w.startswith("-")]
    return out


def builds(calls):
    return [c for c in calls if c.startswith("cmake ") and "--build" in c]


# 1. Three packages dpkg has never seen (header-only ones and flake8, which scripts/lint.sh
# needs) and one that was removed.
p, calls = run_setup(never="libcli11-dev nlohmann-json3-dev flake8",
                     removed="libtomlplusplus-dev")
check(p.returncode == 0, f"setup.sh exits 0 with packages missing (exit {p.returncode}; "
      f"stderr {p.stderr.strip()[-300:]!r})")
check(sorted(installs(calls)) == ["flake8", "libcli11-dev", "libtomlplusplus-dev",
                                  "nlohmann-json3-dev"],
      f"exactly the four missing packages are installed (apt-get calls: {calls})")
check(any(c.startswith("apt-get update") for c in calls), "apt-get update runs before install")
check(len(builds(calls)) == 1, f"the build goes on after the install (cmake calls: {calls})")
check(not any(c.startswith("sudo") for c in calls), "as root, no sudo")

# 2. Nothing missing: no apt-get at all, the build still runs.
p, calls = run_setup()
check(p.returncode == 0 and not any(c.startswith("apt-get") for c in calls),
      f"nothing missing: apt-get is not called (calls: {calls})")
check(len(builds(calls)) == 1, "nothing missing: the build runs")

# 3. Not root: apt-get through sudo.
p, calls = run_setup(never="libfmt-dev", uid="1000")
check(p.returncode == 0 and any(c.startswith("sudo ") and " install " in c for c in calls),
      f"not root: apt-get install goes through sudo (calls: {calls})")
check(installs(calls) == ["libfmt-dev"], "not root: exactly the missing package")

# 4. apt-get install fails: setup stops, names what it was installing, does not build.
p, calls = run_setup(never="libeigen3-dev", apt_rc="100")
check(p.returncode != 0, "a failing apt-get install fails set-up")
check("apt-get install" in p.stderr and "libeigen3-dev" in p.stderr and "100" in p.stderr,
      f"the failure names apt-get, its exit code and the package (stderr {p.stderr.strip()!r})")
check(not builds(calls), "no build after a failed install")

# 5. Set-up that talks: each step says what it does and how far it is; the whole output is in
# the logs it names.
logs = {}
p, calls = run_setup(never="libfmt-dev libcli11-dev", build_lines="40", logs=logs)
out = p.stdout.splitlines()
check(any(line.startswith("setup: installing 2 Debian packages")
          and "build/setup-packages.log" in line
          for line in out), f"the install step says what it installs and where its log is ({out})")
check("setup: packages: 1 of 2 set up" in p.stdout and "setup: packages: 2 of 2 set up" in p.stdout,
      "the install step shows its progress, package by package set up")
check("Setting up libfmt-dev" in logs.get("setup-packages.log", ""),
      "apt-get's whole output is in build/setup-packages.log")
check(any(line.startswith("setup: configuring the build") for line in out),
      "the configure step says what it does")
pcts = [line for line in out if line.startswith("setup: build ") and "%" in line]
check(any("building with" in line and "build/build.log" in line for line in out),
      f"the build step says that it builds and where its log is ({out})")
tenths = [int(line.split()[2].rstrip("%")) // 10 for line in pcts]
check(tenths == list(range(11)) and pcts[-1].startswith("setup: build 100%"),
      f"the build shows a line per tenth of the way, up to 100% ({pcts})")
check(logs.get("build.log", "").count("Building CXX object") == 40,
      "every line of the build's output is in build/build.log")
check(not any("Building CXX object" in line for line in out), "the console is not flooded")
p, calls = run_setup(build_lines="0")
check(p.returncode == 0 and "setup: build" not in p.stdout,
      f"nothing to build: no build lines ({p.stdout!r})")
p, calls = run_setup(build_lines="5", build_rc="2")
check(p.returncode != 0 and "the build (cmake --build build) failed (exit 2)" in p.stderr,
      f"a failing build is named with its exit code ({p.stderr.strip()!r})")

print(f"setup shims: {'all checks passed' if not failures else f'{failures} checks failed'}")
sys.exit(1 if failures else 0)
