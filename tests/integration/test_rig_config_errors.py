"""Issue 17, item 1: every config mistake under `scripts/rig demo` reaches the console with the
parser's own message, naming the user's own file and the line of the mistake (not the session's
copy, not "ffrig-status did not get ready"), exit 1, before any process or namespace starts. The
user's file is the 3-parameter mass stage (examples/own_stage/stage.toml) with one line changed.
And when a process fails at start anyway, its stderr reaches the console, naming the process, with
a place in the session's rig.toml shown at the user's line (ffrig-config --origins)."""
import os
import re
import subprocess
import sys

import lab
import rig

STAGE = os.path.join(rig.SOURCE, "examples", "own_stage", "stage.toml")
with open(STAGE) as f:
    stage_lines = f.read().splitlines()

work = rig.Workdir("config-errors")
env = lab.env()
netns = f"ffr17c-cfg-{os.getpid()}"


def line_of(prefix):
    """1-based line of the stage file's line that starts with `prefix`."""
    for i, line in enumerate(stage_lines):
        if line.startswith(prefix):
            return i + 1
    rig.fail(f"{STAGE} has no line starting {prefix!r}")


def with_line(name, prefix, replacement):
    """The stage file with the line starting `prefix` replaced: (path, its line number)."""
    n = line_of(prefix)
    lines = list(stage_lines)
    lines[n - 1] = replacement
    return work.config("\n".join(lines) + "\n", name), n


def demo(config, *extra):
    session = work.file("session-" + os.path.basename(config))
    p = lab.run_rig(env, "demo", "--no-build", "--netns", netns, "--session", session,
                    "--config", config, *extra, timeout=60)
    return p, session


num = line_of("num = ")
negated = "num = [0.0, -878378.5224813683, 1731679.1983034026, -853443.1065845719]"
mistakes = [
    # (what, file name, line replaced, its replacement, what the message says)
    ("an unstable closed loop (Cfb of the wrong sign)", "unstable.toml", "num = ", negated,
     "the closed loop P/(1+P Cfb) is unstable"),
    ("a Cfb that is not strictly proper", "proper.toml", "num = ",
     "num = [1.0, 878378.5224813683, -1731679.1983034026, 853443.1065845719]",
     "Cfb must be strictly proper"),
    ("a reference longer than the task", "long_reference.toml", "moves = ",
     "moves = [0.05, -0.05, 0.05, -0.05, 0.05, -0.05]", "but a task of 6000 samples"),
    ("theta_init of the wrong length", "theta_init.toml", "theta_init = ",
     "theta_init = [15.0, 4.0]", "theta_init has 2 entries, the basis 3"),
    ("a typo: vmax", "vmax.toml", "v_max = ", "vmax = 0.25", "unknown key 'vmax'"),
    ("theta0 of the wrong length", "theta0.toml", "theta0 = ", "theta0 = [20.0, 5.0]",
     "theta0 has 2 entries, the basis 3"),
    ("a negative v_max", "v_max.toml", "v_max = ", "v_max = -0.25", "v_max = -0.25 must be"),
]
for what, name, prefix, replacement, says in mistakes:
    config, line = with_line(name, prefix, replacement)
    p, session = demo(config)
    err = p.stderr.strip()
    rig.check(p.returncode == 1, f"{what}: exit 1 ({p.returncode})")
    rig.check(re.search(re.escape(config) + f":{line}:\\d+: ", err) is not None and says in err,
              f"{what}: the console names {name}:{line} and says {says!r} ({err})")
    rig.check("did not get ready" not in p.stdout + err and "rig.toml" not in err,
              f"{what}: no launcher symptom and no session copy in its place")
    rig.check(not os.path.exists(os.path.join(session, "session.lcmlog")), f"{what}: nothing ran")
lab.check_clean(netns, work.path)

# A mistake in a --set is named by the --set.
p, _ = demo(STAGE, "--set", "tuning.theta_init=[1.0]")
rig.check(p.returncode == 1 and "--set tuning.theta_init=[1.0]" in p.stderr and
          "theta_init has 1 entries, the basis 3" in p.stderr,
          f"a bad --set is named by the --set ({p.stderr.strip()})")

# A process that fails at start: its stderr, passed through and naming it, with the place in the
# session's rig.toml shown at the user's own line. The session's copy is written as scripts/rig
# writes it (session.py, ffrig-config --origins), then changed where the user's line
# 'samples = 6000' landed (to 6 samples), and the real ffrig-plant is run on it.
sys.path.insert(0, os.path.join(rig.SOURCE, "scripts"))
os.environ["FFRIG_BUILD_DIR"] = lab.BUILD
from ffrig_rig import processes, session as session_mod  # noqa: E402


class Args:
    config = STAGE
    session = work.file("copy-session")
    tasks = seed = method = None
    realtime = False
    set = ["rig.tasks=2"]
    key_file = work.key()


class NoBus:
    url = "udpm://239.255.76.67:7667?ttl=0"


s = session_mod.Session(Args, "test")
s.write_config(Args, NoBus)
with open(s.config) as f:
    copy = f.read().splitlines()
at = [i for i, line in enumerate(copy) if re.match(r"\s*samples = 6000$", line)]
rig.check(len(at) == 1, f"the session's rig.toml has one samples line ({at})")
copy[at[0]] = copy[at[0]].replace("6000", "6", 1)
with open(s.config, "w") as f:
    f.write("\n".join(copy) + "\n")
with open(s.file("plant.err"), "w") as err:
    proc = subprocess.Popen([os.path.join(rig.BIN, "ffrig-plant"), "--config", s.config],
                            stdout=subprocess.DEVNULL, stderr=err)
    proc.wait(timeout=20)
message = str(processes.died(s, "plant", proc, "failed at start"))
print(message)
user_line = line_of("samples = ")
rig.check(message.startswith("ffrig-plant failed at start (exit 2); its stderr:"),
          "the console names the process and how it ended")
rig.check(f"{STAGE}:{user_line}:" in message and f"{s.config}:{at[0] + 1}:" in message and
          "[rig] samples must be >= 10" in message,
          f"its message is passed through, at the user's line {user_line} (and the copy's)")
print("PASS")
