"""The steps the importer's integration tests share: the tuner's update of a task file (its JSON,
every field but the source, which names the file) and ffrig-import run with a config."""
import os

import rig

TUNER = os.path.join(rig.BIN, "ffrig-tuner")
IMPORT = os.path.join(rig.BIN, "ffrig-import")


def tuner_update(config, log):
    """`ffrig-tuner --config CONFIG --log LOG`'s last update (fails the test if it exits != 0)."""
    r = rig.run([TUNER, "--config", config, "--log", log])
    if r.returncode != 0:
        print(r.stderr)
        rig.fail(f"ffrig-tuner --log {log} exited {r.returncode}")
    u = rig.json_lines(r.stdout)[-1]
    u.pop("source")
    return u


def ffrig_import(config, *args):
    """`ffrig-import --config CONFIG ARGS...`, the completed process (its exit code unchecked)."""
    return rig.run([IMPORT, "--config", config] + list(args))
