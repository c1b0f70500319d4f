"""Every command line of the docs runs: takes each fenced `sh` block of README.md and of every page
of mkdocs.yml's navigation, in that order, and runs it as a bash script (`set -e`; background
jobs stopped at the block's end; shell variables a block sets are kept for the page's later
blocks) in a private network namespace, in a scratch folder that links the checkout's folders
the commands name, with HOME inside it. A block preceded by `<!-- docs: not run (why) -->` is
skipped (docs/testing.md). Placeholders: `sessions/X` is a session of 4 tasks (`prop`) and
`sessions/M2` one of `m2` (tasks 2 and 3 ran with the same θ), both run first by `scripts/rig
demo`; a bare `rig.toml` is sessions/X's config, `/opt/ffrig` a folder in the scratch folder.

  python3 run_doc_commands.py [PAGE...]     (default: README.md and every page of the nav)
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import yaml

ROOT = os.path.realpath(os.environ.get(
    "FFRIG_SOURCE_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")))
IN_NETNS = os.path.join(ROOT, "tests", "integration", "in_netns.sh")
LINKED = ["build", "scripts", "config", "examples", "study", "tests", "bench", "python", "docs",
          "lcmtypes", "mkdocs.yml", "CHANGELOG.md", "README.md"]
NOT_RUN = re.compile(r"<!--\s*docs:\s*not run\b")

# Command lines that fail because of a program bug another branch fixes: a line holding the
# text on the left is skipped, with its reason on the right (the bug and the branch that fixes
# it). Remove each entry after merging that branch (the test says which entries no longer match
# any line). Empty: every line of the docs is expected to run.
KNOWN_FAILING = {
}


def nav_pages():
    with open(os.path.join(ROOT, "mkdocs.yml")) as f:
        nav = yaml.safe_load(f)["nav"]
    pages = []

    def walk(items):
        for item in items:
            for value in (item.values() if isinstance(item, dict) else [item]):
                if isinstance(value, list):
                    walk(value)
                else:
                    pages.append(os.path.join("docs", value))
    walk(nav)
    return ["README.md"] + pages


def shell_blocks(path):
    """(line number, text, not_run reason or None) of each ```sh block of a page."""
    lines = open(os.path.join(ROOT, path)).read().split("\n")
    blocks = []
    i = 0
    while i < len(lines):
        m = re.match(r"^(\s*)```(sh|bash|shell)\s*$", lines[i])
        if not m:
            i += 1
            continue
        indent = len(m.group(1))
        start = i
        prev = next((lines[j] for j in range(i - 1, -1, -1) if lines[j].strip()), "")
        reason = prev.strip() if NOT_RUN.search(prev) else None
        body = []
        i += 1
        while i < len(lines) and not re.match(r"^\s*```\s*$", lines[i]):
            body.append(lines[i][indent:] if lines[i][:indent].strip() == "" else lines[i])
            i += 1
        blocks.append((start + 1, "\n".join(body), reason))
        i += 1
    return blocks


def fill_placeholders(text, fixtures, scratch):
    text = re.sub(r"sessions/X\b", fixtures["prop"], text)
    text = re.sub(r"sessions/M2\b", fixtures["m2"], text)
    text = re.sub(r"(?<![\w/.-])rig\.toml\b", os.path.join(fixtures["prop"], "rig.toml"), text)
    return text.replace("/opt/ffrig", os.path.join(scratch, "opt", "ffrig"))


def commands(text):
    """The block's command lines, continuation lines joined."""
    out, cur = [], ""
    for line in text.split("\n"):
        cur += line
        if cur.endswith("\\"):
            cur = cur[:-1] + " "
            continue
        out.append(cur)
        cur = ""
    if cur:
        out.append(cur)
    return out


def main(argv):
    pages = argv or nav_pages()
    scratch = tempfile.mkdtemp(prefix="ffrig-doc-commands-")
    failures, used_known = 0, set()
    try:
        for name in LINKED:
            os.symlink(os.path.join(ROOT, name), os.path.join(scratch, name))
        home = os.path.join(scratch, "home")
        os.makedirs(home)
        env = dict(os.environ, HOME=home, FFRIG_NO_PTH="1",
                   FFRIG_NETNS=f"fdoc{os.getpid()}",
                   PYTHONPATH=os.path.join(ROOT, "build", "lib", "python3", "dist-packages"))
        env.pop("DISPLAY", None)
        fixtures = {}
        for method in ("prop", "m2"):
            fixtures[method] = os.path.join(scratch, "sessions", f"fixture-{method}")
            p = subprocess.run([os.path.join(ROOT, "scripts", "rig"), "demo", "--no-build",
                                "--method", method, "--tasks", "4", "--session", fixtures[method]],
                               cwd=scratch, env=env, capture_output=True, text=True, timeout=600)
            if p.returncode != 0 or not os.path.exists(
                    os.path.join(fixtures[method], "task_0003.lcmlog")):
                print(f"FAILED  the fixture session (scripts/rig demo --method {method} --tasks 4) "
                      f"exited {p.returncode}:\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
                return 1
            print(f"fixture: a {method} session of 4 tasks in {fixtures[method]}")
        for page in pages:
            state = os.path.join(scratch, "state.sh")
            open(state, "w").close()
            for line_no, text, reason in shell_blocks(page):
                where = f"{page}:{line_no}"
                if reason:
                    print(f"skip    {where}: {reason}")
                    continue
                lines = []
                for cmd in commands(text):  # matched as the docs write it, then filled in
                    known = next((k for k in KNOWN_FAILING if k in cmd), None)
                    if known:
                        used_known.add(known)
                        print(f"known   {where}: skipped {cmd.strip()[:90]!r}: "
                              f"{KNOWN_FAILING[known]}")
                        lines.append(": known failing line skipped")
                    else:
                        lines.append(fill_placeholders(cmd, fixtures, scratch))
                names = sorted(set(re.findall(r"^\s*([A-Za-z_][A-Za-z0-9_]*)=", text, re.M)))
                script = "\n".join([
                    f"source {state}",
                    # At the end (or the first failing line) the block's background jobs
                    # stop; the block's own exit status stays.
                    "trap 'rc=$?; set +e; j=$(jobs -p); [ -n \"$j\" ] && kill $j 2>/dev/null;"
                    " wait 2>/dev/null; exit $rc' EXIT",
                    "set -e",
                    *lines,
                    *[f"declare -p {n} >> {state}" for n in names],
                ]) + "\n"
                path = os.path.join(scratch, "block.sh")
                with open(path, "w") as f:
                    f.write(script)
                try:
                    r = subprocess.run([IN_NETNS, "bash", path], cwd=scratch, env=env,
                                       capture_output=True, text=True, timeout=900)
                    rc, out = r.returncode, r.stdout + r.stderr
                except subprocess.TimeoutExpired as e:
                    rc, out = "timeout", str(e.stdout or "") + str(e.stderr or "")
                if rc == 0:
                    print(f"ok      {where}: {len(lines)} lines")
                else:
                    failures += 1
                    print(f"FAILED  {where}: exit {rc}; the block:\n" +
                          "\n".join("        " + ln for ln in text.split("\n")) +
                          "\n        its output (end):\n" +
                          "\n".join("        " + ln for ln in out.strip().split("\n")[-25:]))
        for k in sorted(set(KNOWN_FAILING) - used_known):
            print(f"note    KNOWN_FAILING entry matches no line any more: {k!r}")
    finally:
        subprocess.run([os.path.join(ROOT, "scripts", "rig"), "down"], cwd=scratch,
                       env=dict(os.environ, FFRIG_NETNS=f"fdoc{os.getpid()}"),
                       capture_output=True)
        shutil.rmtree(scratch, ignore_errors=True)
    print("doc commands: " + ("all ran" if not failures else f"{failures} blocks failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
