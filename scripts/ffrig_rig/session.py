"""A session folder and its config. rig.toml is the --config file with the command line's
overrides applied, written by ffrig-config (which checks it as every process does); every process
then reads that one file, and so do replay, tune and compare later. rig.origins.json says where
each of its values came from (the user's file and line, or the --set), so that a process's error
in rig.toml is shown at the user's line (origins.py). Nothing here knows a config
default: what the session runs with is asked of ffrig-config (--json)."""
import datetime
import json
import os
import secrets
import subprocess

from . import layout
from .errors import RigError, say
from .origins import Origins


def toml_str(s):
    """A TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(s)


def ffrig_config(config, overrides, form, origins=None):
    """ffrig-config --config CONFIG --set ... --toml|--json: the text, or RigError with its
    message (which names the file or the override at fault). `origins`: with --toml, where
    ffrig-config writes the origin of each value of the text (origins.py)."""
    cmd = [layout.program("ffrig-config"), "--config", config, f"--{form}"]
    for o in overrides:
        cmd += ["--set", o]
    if origins:
        cmd += ["--origins", origins]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RigError(p.stderr.strip().removeprefix("ffrig-config: ") or
                       f"ffrig-config exited {p.returncode}")
    return p.stdout


def settings(config, overrides=()):
    """The values in effect (defaults included) for CONFIG with OVERRIDES."""
    if not os.path.isfile(config):
        raise RigError(f"--config {config}: no such file")
    return json.loads(ffrig_config(os.path.abspath(config), list(overrides), "json"))


def ensure_key(path):
    """The bus key at `path`: created (by ffrig-key, mode 0600, in a 0700 folder) if missing;
    refused if its group or others may read or write it."""
    if not os.path.exists(path):
        os.makedirs(os.path.dirname(os.path.abspath(path)), mode=0o700, exist_ok=True)
        p = subprocess.run([layout.program("ffrig-key"), "new", path], capture_output=True,
                           text=True)
        if p.returncode != 0 and not os.path.exists(path):
            raise RigError(f"cannot create the bus key {path}: {p.stderr.strip()}")
        if p.returncode == 0:
            say(f"rig: created the bus key {path} (mode 0600; copy it to the other hosts of the "
                "lab)")
    mode = os.stat(path).st_mode & 0o777
    if mode & 0o077:
        raise RigError(f"the bus key {path} has mode {mode:04o}: only its owner may read it "
                       f"(chmod 600 {path})")
    return path


def command_line_overrides(args):
    """The --set overrides the session options stand for, then the user's own --set."""
    out = []
    if args.tasks is not None:
        out.append(f"rig.tasks={args.tasks}")
    if args.seed is not None:
        out.append(f"rig.seed={args.seed}")
    if args.method is not None:
        out.append(f"tuning.method={toml_str(args.method)}")
    if args.realtime:
        out.append(f"controller.clock={toml_str('realtime')}")
    return out + list(args.set or [])


class Session:
    """A session folder: rig.toml (the config every process reads), the logger's task files,
    session.lcmlog and index.json, controller.json (its summary), each process's .out/.err,
    session.json, servo.csv and the figures."""

    def __init__(self, args, label):
        if args.session:
            self.dir = os.path.abspath(args.session)
        else:
            stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
            self.dir = os.path.join(layout.ROOT, "sessions", f"{stamp}-{label}")
        if os.path.exists(self.dir) and not os.path.isdir(self.dir):
            raise RigError(f"--session {self.dir}: is a file, not a folder; give a folder")
        try:
            # Task files of an earlier session in the same folder would mix with this one's
            # (the index, replay and re-tuning read the folder): refuse rather than overwrite.
            if os.path.isdir(self.dir) and os.listdir(self.dir):
                raise RigError(f"session folder {self.dir} already holds files (an earlier "
                               "session?); remove it or choose another with --session")
            os.makedirs(self.dir, exist_ok=True)
            probe = os.path.join(self.dir, ".rig-write-test")
            open(probe, "w").close()
            os.remove(probe)
        except OSError as e:
            raise RigError(f"--session {self.dir}: cannot write a session there: "
                           f"{e.strerror or e}")
        self.config = os.path.join(self.dir, "rig.toml")
        self.settings = {}
        self.origins = Origins(self.config, None, 0)

    def file(self, name):
        return os.path.join(self.dir, name)

    def write_config(self, args, bus):
        """rig.toml: --config with the command line's overrides and the session's own (its
        folder, bus, key and a new session id: messages of another session are refused)."""
        src = os.path.abspath(args.config)
        if not os.path.isfile(src):
            raise RigError(f"--config {args.config}: no such file")
        user = command_line_overrides(args)
        configured_key = settings(src, user)["lcm"]["key_file"]
        key = ensure_key(os.path.abspath(configured_key or args.key_file))
        session = [f"controller.summary={toml_str(self.file('controller.json'))}",
                   f"logger.dir={toml_str(self.dir)}",
                   f"lcm.url={toml_str(bus.url)}",
                   f"lcm.key_file={toml_str(key)}",
                   f"lcm.session_id={toml_str(secrets.token_hex(8))}"]
        text = ffrig_config(src, user + session, "toml", self.file("rig.origins.json"))
        header = [f"# Session config written by scripts/rig (ffrig-config) from {src}"] + \
            [f"#   --set {o}" for o in user]
        with open(self.config, "w") as f:
            f.write("".join(line + "\n" for line in header))
            f.write(text)
        self.origins = Origins(self.config, self.file("rig.origins.json"), len(header))
        self.settings = settings(self.config)
