"""Where things are. Two layouts: a source checkout (scripts/ffrig_rig beside scripts/rig, under
the folder with CMakeLists.txt): the programs in build/bin, set up by scripts/setup.sh, sessions
under the checkout. Installed (PREFIX/share/ffrig/ffrig_rig, the launcher PREFIX/bin/ffrig-rig, by
`cmake --install` or the Debian package): the programs in PREFIX/bin, the data in
PREFIX/share/ffrig, no set-up, sessions under the working directory."""
import os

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
else:
    ROOT = os.path.dirname(_PARENT)
    BUILD = os.environ.get("FFRIG_BUILD_DIR", os.path.join(ROOT, "build"))
    BIN = os.path.join(BUILD, "bin")
    TYPES_JAR = os.path.join(BUILD, "lcmtypes", "ffrig_lcmtypes.jar")
    SPYCHECK_JAR = os.path.join(BUILD, "lab", "ffrig_spycheck.jar")
    DEFAULT_CONFIG = os.path.join(ROOT, "config", "paper.toml")
SETUP_HINT = "reinstall ffrig" if INSTALLED else "run scripts/setup.sh"
STATE_DIR = os.environ.get("FFRIG_STATE_DIR", "/tmp/ffrig-rig")
# The bus key every process signs and checks messages with (README, "Security").
KEY_FILE = os.environ.get("FFRIG_KEY_FILE", os.path.expanduser("~/.config/ffrig/bus.key"))
PROCESSES = ["plant", "logger", "tuner", "controller"]  # start order
TASK_CHANNELS = "FFRIG_(TASK_START|SERVO|TASK_END)"
PROGRAMS = ["ffrig-plant", "ffrig-controller", "ffrig-logger", "ffrig-tuner", "ffrig-status",
            "ffrig-report", "ffrig-config", "ffrig-key"]


def program(name):
    return os.path.join(BIN, name)
