"""Files the programs open (issue 32, item 4): a FIFO without a writer, a directory and /dev/zero
given where a file is read (ffrig-tuner --log, the config path of the processes and ffrig-config,
ffrig-import's recording, ffrig-export's source) are each refused at once, within 1 s, with
what the path is ("is a FIFO", "is a directory", "is a character device"), never as a size of
9223372036854775807 bytes, an empty file, or a hang in open(). The exit code is the program's
own for that error: 1 for a task file ffrig-tuner --log refuses and for ffrig-import/-export, 2
for a config that cannot be read (every config error at start, test_startup_errors.py)."""
import os
import subprocess
import time

import rig

work = rig.Workdir("paths-not-regular")
config = rig.rig_config(work, tasks=1, samples=3000)
fifo = work.file("task.fifo")
os.mkfifo(fifo)
folder = work.file("folder.lcmlog")
os.mkdir(folder)
kinds = [(fifo, "is a FIFO"), (folder, "is a directory"), ("/dev/zero", "is a character device")]
bin_ = lambda name: os.path.join(rig.BIN, name)  # noqa: E731


def refused(what, args, path, reason, code=1):
    t0 = time.monotonic()
    try:
        r = subprocess.run(args, capture_output=True, text=True, timeout=10)
    except subprocess.TimeoutExpired:
        rig.fail(f"{what} on {path}: still running after 10 s (blocked)")
    dt = time.monotonic() - t0
    err = r.stderr.strip()
    rig.check(r.returncode == code and dt < 1.0 and f"{path}: {reason}" in err
              and "9223372036854775807" not in err and "empty" not in err,
              f"{what} {path}: exit {r.returncode} in {dt:.2f} s: {err[:160]!r}")


for path, reason in kinds:
    refused("ffrig-tuner --log", [bin_("ffrig-tuner"), "--config", config, "--log", path], path,
            reason)
    for program in ("ffrig-tuner", "ffrig-logger", "ffrig-controller", "ffrig-plant"):
        extra = ["--log", work.file("none.lcmlog")] if program == "ffrig-tuner" else []
        refused(f"{program} --config", [bin_(program), "--config", path] + extra, path,
                f"cannot read config file: {reason}", code=2)
    refused("ffrig-config --config", [bin_("ffrig-config"), "--config", path, "--json"], path,
            f"cannot read config file: {reason}", code=2)
    refused("ffrig-config --set then the file",
            [bin_("ffrig-config"), "--config", path, "--set", "rig.tasks=2", "--toml"], path,
            f"cannot read config file: {reason}", code=2)
    refused("ffrig-import", [bin_("ffrig-import"), path, "--config", config, "--format", "csv",
                             "--theta", "22,3e-5", "--ts", "0.0005",
                             "--out", work.file("imported.lcmlog")], path, reason)
    if path != folder:  # a folder is ffrig-export's session folder, read as one
        refused("ffrig-export", [bin_("ffrig-export"), path, "--config", config, "--out",
                                 work.file("theta.json")], path, reason)
print("PASS")
