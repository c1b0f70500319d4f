"""Where things are. Two layouts: a source checkout (scripts/ffrig_rig beside scripts/rig, under
the folder with CMakeLists.txt): the programs in build/bin, set up by scripts/setup.sh, sessions
under the checkout. Installed (PREFIX/share/ffrig/ffrig_rig, the launcher PREFIX/bin/ffrig-rig, by
`cmake --install` or the Debian package): the programs in PREFIX/bin, the data in
PREFIX/share/ffrig, no set-up, sessions under the working directory."""
import json
import os
import re
import subprocess

from .errors import RigError

PACKAGE = os.path.dirname(os.path.realpath(__file__))
_PARENT = os.path.dirname(PACKAGE)  # scripts/, or share/ffrig/
INSTALLED = not os.path.exists(os.path.join(_PARENT, "..", "CMakeLists.txt"))
if INSTALLED:
    PREFIX = os.path.dirname(os.path.dirname(_PARENT))
    ROOT = os.getcwd()
    BUILD = PREFIX
    BIN = os.path.join(PREFIX, "bin")
    TYPES_JAR = os.path.join(PREFIX, "share", "java", "ffrig_lcmtypes.jar")
    SPYCHECK_JAR = os.path.join(_PARENT, "ffrig_spycheck.jar")
    DEFAULT_CONFIG = os.path.join(_PARENT, "paper.toml")
    SCHEMAS = os.path.join(_PARENT, "schemas")
else:
    ROOT = os.path.dirname(_PARENT)
    BUILD = os.environ.get("FFRIG_BUILD_DIR", os.path.join(ROOT, "build"))
    BIN = os.path.join(BUILD, "bin")
    TYPES_JAR = os.path.join(BUILD, "lcmtypes", "ffrig_lcmtypes.jar")
    SPYCHECK_JAR = os.path.join(BUILD, "lab", "ffrig_spycheck.jar")
    DEFAULT_CONFIG = os.path.join(ROOT, "config", "paper.toml")
    SCHEMAS = os.path.join(ROOT, "schemas")
SETUP_HINT = "reinstall ffrig" if INSTALLED else "run scripts/setup.sh"
STATE_DIR = os.environ.get("FFRIG_STATE_DIR", "/tmp/ffrig-rig")
# The bus key every process signs and checks messages with (README, "Security").
KEY_FILE = os.environ.get("FFRIG_KEY_FILE", os.path.expanduser("~/.config/ffrig/bus.key"))
PROCESSES = ["plant", "logger", "tuner", "controller"]  # start order
PROGRAMS = ["ffrig-plant", "ffrig-controller", "ffrig-logger", "ffrig-tuner", "ffrig-status",
            "ffrig-report", "ffrig-config", "ffrig-key"]


def program(name):
    return os.path.join(BIN, name)


_channel_table = None


def channel_table():
    """The rig's channels, one dict per row (channel, type, publisher, subscribers, rate,
    meaning): the one channel table (rig/include/ffrig/rig/channels.hpp), as `ffrig-status
    --channels --json` prints it, read once per run of the launcher."""
    global _channel_table
    if _channel_table is None:
        status = program("ffrig-status")
        try:
            p = subprocess.run([status, "--channels", "--json"], capture_output=True, text=True,
                               timeout=30)
        except FileNotFoundError:
            raise RigError(f"{status} is missing: {SETUP_HINT}") from None
        if p.returncode != 0:
            raise RigError(f"{status} --channels --json failed: {p.stderr.strip()}")
        _channel_table = json.loads(p.stdout)
    return _channel_table


def task_channels():
    """An lcm-logplayer channel regex of the task channels: those `ffrig-tuner --live` reads in
    the channel table (task start, servo samples, task end), i.e. what a replayed task must carry
    for the live tuner; not FFRIG_PLANT_U, which a running plant would answer."""
    names = [row["channel"] for row in channel_table()
             if "ffrig-tuner --live" in row["subscribers"]]
    if not names:
        raise RigError("the channel table (ffrig-status --channels) names no channel "
                       "ffrig-tuner --live reads")
    return "(" + "|".join(re.escape(n) for n in names) + ")"
