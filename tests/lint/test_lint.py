"""scripts/test.sh fails on a misformatted C++ file and on a Python lint error, and
scripts/lint.sh names each offending file and line; the unit-name check (test_names.py) fails on
a new library source without a test named after it. The checks run on a scratch git checkout
(the real scripts/test.sh, scripts/lint.sh, .clang-format and .flake8; a set-up that builds
nothing; ctest and mkdocs shims on PATH), so the real tree is neither built nor changed.

  python3 test_lint.py [CHECKOUT]    (default: this test's checkout)
"""
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(HERE, "..", "..")
failures = 0

GOOD_CPP = "int answer() { return 42; }\n"
BAD_CPP = "int answer() { return 42; }\nint  twice(int x){return 2*x;}\n"  # line 2
GOOD_PY = 'import os\n\n\ndef here():\n    return os.getcwd()\n'
BAD_PY = 'import os\nimport sys\n\n\ndef here():\n    return os.getcwd()\n'  # line 2: F401
# A script without .py whose first line names python (scripts/rig is one).
BAD_SCRIPT = '#!/usr/bin/env python3\nx=1\n'  # line 2: E225
SHIM = '#!/bin/sh\necho "$(basename "$0") $*" >> "$SHIM_LOG"\nexit 0\n'
SETUP = '#!/bin/sh\nmkdir -p build\n'


def check(ok, what):
    global failures
    print(("ok      " if ok else "FAILED  ") + what, flush=True)
    failures += 0 if ok else 1


def write(path, text, mode=0o644):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, mode)


def checkout(tmp, files):
    """A git checkout with the real test and lint scripts and settings, and `files` tracked."""
    repo = os.path.join(tmp, "repo")
    for name in ["scripts/test.sh", "scripts/lint.sh", ".clang-format", ".flake8"]:
        os.makedirs(os.path.dirname(os.path.join(repo, name)), exist_ok=True)
        shutil.copy(os.path.join(TOP, name), os.path.join(repo, name))
    write(os.path.join(repo, "scripts", "setup.sh"), SETUP, 0o755)
    for name, text in files.items():
        write(os.path.join(repo, name), text)
    git = ["git", "-C", repo, "-c", "user.name=t", "-c", "user.email=t@localhost"]
    subprocess.run(git + ["init", "-q"], check=True)
    subprocess.run(git + ["add", "-A"], check=True)
    subprocess.run(git + ["commit", "-q", "-m", "scratch"], check=True)
    return repo


def test_sh(files, untracked=None):
    """scripts/test.sh of a scratch checkout holding `files`: (exit code, output, shim calls)."""
    with tempfile.TemporaryDirectory() as tmp:
        repo = checkout(tmp, files)
        for name, text in (untracked or {}).items():
            write(os.path.join(repo, name), text)
        bin_dir = os.path.join(tmp, "bin")
        for name in ["ctest", "mkdocs"]:
            write(os.path.join(bin_dir, name), SHIM, 0o755)
        log = os.path.join(tmp, "shim.log")
        env = dict(os.environ, PATH=bin_dir + ":" + os.environ["PATH"], SHIM_LOG=log,
                   FFRIG_SKIP_SANITIZE="1", FFRIG_SKIP_FUZZ="1")
        p = subprocess.run(["bash", os.path.join(repo, "scripts", "test.sh")], env=env,
                           capture_output=True, text=True, timeout=120)
        calls = open(log).read().splitlines() if os.path.exists(log) else []
        return p.returncode, p.stdout + p.stderr, calls


def lint_sh(*paths, cwd=None):
    p = subprocess.run(["bash", os.path.join(TOP, "scripts", "lint.sh"), *paths], cwd=cwd,
                       capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


clean = {"src/good.cpp": GOOD_CPP, "tools/good.py": GOOD_PY}

# 1. A clean checkout: test.sh runs the tests and passes.
rc, out, calls = test_sh(clean)
check(rc == 0 and "test.sh: passed" in out, f"a clean checkout passes (exit {rc}): {out[-600:]}")
check("lint: 1 C++ files (clang-format), 1 Python files (flake8): clean" in out,
      "lint counts the tracked C++ and Python files and says they are clean")
check(any(c.startswith("ctest") for c in calls), "the tests run")

# 2. A misformatted C++ file: test.sh fails and the file and line are named.
rc, out, calls = test_sh(dict(clean, **{"src/bad.cpp": BAD_CPP}))
check(rc != 0 and "test.sh: FAILED" in out, f"a misformatted C++ file fails test.sh (exit {rc})")
check("src/bad.cpp:2:" in out and "code should be clang-formatted" in out,
      f"the misformatted file and line are named: {out[-800:]}")
check("src/good.cpp" not in out, "the formatted file is not named")
check(any(c.startswith("ctest") for c in calls), "the tests still run (one pass shows all)")

# 3. A Python lint error, in a .py file and in a python script without .py: test.sh fails.
rc, out, calls = test_sh(dict(clean, **{"tools/bad.py": BAD_PY, "tools/run": BAD_SCRIPT}))
check(rc != 0 and "test.sh: FAILED" in out, f"a Python lint error fails test.sh (exit {rc})")
check("tools/bad.py:2:1: F401 'sys' imported but unused" in out,
      f"the Python file, line and finding are named: {out[-800:]}")
check("tools/run:2:2: E225" in out, "a script whose first line names python is linted too")

# 4. Only tracked files count: a scratch file in the checkout is not the project's.
rc, out, calls = test_sh(clean, untracked={"scratch.cpp": BAD_CPP, "scratch.py": BAD_PY})
check(rc == 0, f"untracked files are not checked (exit {rc}): {out[-400:]}")

# 5. lint.sh alone on given files, relative to the caller's folder, with the checkout's settings.
with tempfile.TemporaryDirectory() as tmp:
    write(os.path.join(tmp, "bad.cpp"), BAD_CPP)
    write(os.path.join(tmp, "good.cpp"), GOOD_CPP)
    # 101 characters: over the line length of .flake8 (100, the C++ column limit).
    write(os.path.join(tmp, "long.py"), "x = '" + "a" * 95 + "'\n")
    rc, out = lint_sh("bad.cpp", "good.cpp", "long.py", cwd=tmp)
    check(rc == 1 and os.path.join(tmp, "bad.cpp") + ":2:" in out,
          f"lint.sh FILE...: names the misformatted file's line (exit {rc}): {out}")
    check(os.path.join(tmp, "long.py") + ":1:101: E501" in out,
          "a line of 101 characters is too long (.flake8: 100)")
    rc, out = lint_sh("good.cpp", cwd=tmp)
    check(rc == 0, f"lint.sh on a formatted file exits 0 (exit {rc}): {out}")
    rc, out = lint_sh("missing.cpp", cwd=tmp)
    check(rc == 2 and "missing.cpp: no such file" in out, f"a missing file is named ({out})")

# 6. The unit-name check (test_names.py) on a scratch checkout with the same sources and test
# names (empty files): it passes, and a new source without a test fails it, by name.
names_py = os.path.join(TOP, "tests", "lint", "test_names.py")
listed = subprocess.run(["git", "-C", TOP, "ls-files"], capture_output=True, text=True,
                        check=True).stdout.split()
kept = [p for p in listed if p.startswith("tests/") or "/src/" in p]
with tempfile.TemporaryDirectory() as tmp:
    repo = checkout(tmp, {p: "" for p in kept})
    p = subprocess.run([sys.executable, names_py, repo], capture_output=True, text=True)
    check(p.returncode == 0, f"test_names: the checkout's sources pass ({p.stdout.strip()})")
    write(os.path.join(repo, "core", "src", "brand_new.cpp"), "")
    subprocess.run(["git", "-C", repo, "add", "-A"], check=True)
    p = subprocess.run([sys.executable, names_py, repo], capture_output=True, text=True)
    check(p.returncode == 1 and "core/src/brand_new.cpp: no test named after it" in p.stdout,
          f"test_names: a new source without a test fails, named ({p.stdout.strip()})")
    write(os.path.join(repo, "tests", "unit", "brand_new_test.cpp"), "")
    # An allowed source that gets a test of its own: the entry must go.
    write(os.path.join(repo, "tests", "unit", "model_set_analysis_test.cpp"), "")
    subprocess.run(["git", "-C", repo, "add", "-A"], check=True)
    p = subprocess.run([sys.executable, names_py, repo], capture_output=True, text=True)
    check(p.returncode == 1 and "brand_new" not in p.stdout
          and "core/src/model_set_analysis.cpp has a test named after it now" in p.stdout,
          f"test_names: an ALLOWED entry with its own test is stale ({p.stdout.strip()})")

print(f"lint: {'all checks passed' if not failures else f'{failures} checks failed'}")
sys.exit(1 if failures else 0)
