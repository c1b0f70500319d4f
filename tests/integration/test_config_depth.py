"""Config readers that cannot be crashed (issue 32, item 3): a dotted key ~31,000 levels deep
(the 62 KB file an attacker or a typo can make, `a.a.a...a = 1`), given as the --config file or
as a --set value, once crashed every program that reads a config with SIGSEGV (toml++ recurses
once per level). Each program now refuses it before toml++ parses it: the exit code is the
program's own for a configuration error (2, as every config error at start; test_startup_errors),
never a signal, and the message names the file and the line (or the --set) of the nesting. The
launcher says it in one line and exits 1. Deep arrays and deep inline tables the same."""
import os
import subprocess

import lab
import rig

work = rig.Workdir("config-depth")
config = rig.rig_config(work, tasks=1, samples=3000)
depth = 31000
deep_key = "a" + ".a" * (depth - 1) + " = 1\n"
cases = {
    "dotted key": ("# line 1 is a comment\n" + deep_key, 2),
    "nested arrays": ("x = " + "[" * depth + "]" * depth + "\n", 1),
    "inline tables": ("y = " + "{ z = " * depth + "1" + " }" * depth + "\n", 1),
}
bin_ = lambda name: os.path.join(rig.BIN, name)  # noqa: E731


def program_args(program, path):
    """The command line of `program` reading the config `path` (each reads it first)."""
    return {
        "ffrig-plant": [bin_("ffrig-plant"), "--config", path],
        "ffrig-controller": [bin_("ffrig-controller"), "--config", path],
        "ffrig-logger": [bin_("ffrig-logger"), "--config", path],
        "ffrig-tuner": [bin_("ffrig-tuner"), "--config", path, "--log", work.file("none.lcmlog")],
        "ffrig-status": [bin_("ffrig-status"), "--config", path],
        "ffrig-config": [bin_("ffrig-config"), "--config", path, "--json"],
        "ffrig-session": [bin_("ffrig-session"), "--config", path],
        "ffrig-study": [bin_("ffrig-study"), "--config", path, "--out", work.file("study")],
    }[program]


PROGRAMS = ["ffrig-plant", "ffrig-controller", "ffrig-logger", "ffrig-tuner", "ffrig-status",
            "ffrig-config", "ffrig-session", "ffrig-study"]


def refused(what, args, where):
    r = subprocess.run(args, capture_output=True, text=True, timeout=20)
    err = r.stderr.strip()
    rig.check(r.returncode == 2 and where in err and "nested deeper than" in err,
              f"{what}: exit {r.returncode}, names {where!r}: {err[:200]!r}")


for name, (text, line) in cases.items():
    path = work.file(name.replace(" ", "_") + ".toml")
    with open(path, "w") as f:
        f.write(text)
    for program in PROGRAMS:
        refused(f"{program} --config ({name})", program_args(program, path), f"{path}:{line}")

# As a --set value, on a good config: the --set is named instead of a file.
for program in ("ffrig-config", "ffrig-session", "ffrig-plant"):
    args = program_args(program, config) + ["--set", "rig." + deep_key.strip()]
    refused(f"{program} --set (dotted key)", args, "--set")

# The launcher: one line, exit 1, no traceback, nothing started.
path = work.file("dotted_key.toml")
session = work.file("session-deep")
r = lab.run_rig(lab.env(), "demo", "--no-build", "--netns", f"ffr32-depth-{os.getpid()}",
                "--session", session, "--config", path, timeout=60)
err = r.stderr.strip()
rig.check(r.returncode == 1 and "nested deeper than" in err and "Traceback" not in err
          and len(err.splitlines()) <= 2, f"scripts/rig demo: exit {r.returncode}: {err[:300]!r}")
rig.check(not os.path.exists(os.path.join(session, "session.lcmlog")), "scripts/rig: nothing ran")
print("PASS")
