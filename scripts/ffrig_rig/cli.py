"""scripts/rig: the lab workflow around ffrig's four processes.

  scripts/rig demo      install + build if needed, run a tuning session, write a session folder
  scripts/rig up        start the process set in the background (status, spy, replay join it)
  scripts/rig status    who is alive, with their heartbeats
  scripts/rig down      stop what `up` started
  scripts/rig spy       lcm-spy on the rig's bus, every channel decoded
  scripts/rig replay    play a logged task (or session folder) into the rig's bus
  scripts/rig tune      re-tune a logged task offline and print the update
  scripts/rig compare   every instrument on the same logged task, side by side
  scripts/rig view      serve a finished session's live page (ffrig-view) from its files
  scripts/rig report    session.json and the figures of a session folder, again

The bus: by default the processes run in a private network namespace (`--netns`, default
"ffrig") with multicast routed to its loopback, so nothing on the host needs setting up and
nothing leaves it; spy, replay and status join that namespace. `--host-bus` runs on the host's
own network instead (adding the multicast route on lo if it is missing, and removing it again on
down). `--hosts` puts every process on its own "host": namespaces joined by a bridge (itself in a
namespace of its own), bus with ttl=1. Needs root (or sudo) for the namespaces; without either,
`demo` and `up` say so and offer `--host-bus` (no root needed where the host has a multicast route).

`scripts/rig COMMAND --help` describes each command.
"""
import argparse
import os
import sys

from . import layout
from .demo import cmd_demo
from .errors import Interrupted, RigError
from .lifecycle import cmd_down, cmd_status, cmd_up
from .offline import cmd_compare, cmd_tune
from .report import cmd_report
from .tools import cmd_replay, cmd_spy
from . import view


# The instruments are the table's (core/include/ffrig/instrument_table.hpp), never listed here.
METHOD_HELP = ("instrument, a name of the instrument table (build/bin/ffrig-session --list-methods "
               "lists them; default: the config's [tuning] method)")


def session_options(p):
    p.add_argument("--method", metavar="METHOD",
                   help=METHOD_HELP)
    p.add_argument("--tasks", type=int, help="tasks in the session (default: [rig] tasks)")
    p.add_argument("--config", default=layout.DEFAULT_CONFIG, help="rig configuration (TOML)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="change one config key for this session, the value in TOML (strings in "
                   "quotes: --set 'noise.model=\"white\"'); repeatable; checked as the file is")
    p.add_argument("--realtime", action="store_true",
                   help="realtime clock (a tick every Ts) instead of lockstep")
    p.add_argument("--seed", type=int, help="noise seed (default: [rig] seed)")
    p.add_argument("--session", help="session folder (default sessions/<date>-<time>-<method>)")
    p.add_argument("--hosts", action="store_true",
                   help="every process on its own host: namespaces joined by a bridge, ttl=1")
    p.add_argument("--no-build", action="store_true", help="do not run scripts/setup.sh first")
    p.add_argument("--key-file", default=layout.KEY_FILE,
                   help="the bus key, created if missing, unless the config's [lcm] key_file "
                   "names one (default ~/.config/ffrig/bus.key, or $FFRIG_KEY_FILE)")


def bus_options(p):
    p.add_argument("--netns", default=os.environ.get("FFRIG_NETNS", "ffrig"),
                   help="name of the rig's network namespace (default ffrig, or $FFRIG_NETNS)")
    p.add_argument("--host-bus", action="store_true",
                   help="run on the host's network, ttl=0 (adds the multicast route on lo if "
                   "missing, which needs root); the way to run without root or sudo")


def main(argv):
    top = argparse.ArgumentParser(prog="scripts/rig", description=__doc__,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("demo", help="run a tuning session end to end",
                       description="Installs and builds if needed (scripts/setup.sh), starts "
                       "ffrig-plant, -logger, -tuner --watch and -controller on a private bus, "
                       "prints a line per task (theta, rms and max |e|, the update with its 95%% "
                       "interval, what the controller did), writes the session folder (task "
                       "logs, session.lcmlog, index.json, session.json and servo.csv by "
                       "ffrig-report, theta.png, error.png, error_rms.png, each process's output) "
                       "and stops everything it started, also on Ctrl-C or when a process dies. "
                       "The last line is the report's outcome, with the count of failed updates "
                       "and warnings (each also listed above it); exit 0 when the session tuned "
                       "and no update failed.")
    session_options(p)
    bus_options(p)
    p.add_argument("--evaluate-on", type=lambda v: [f for f in v.split(",") if f], default=[],
                   metavar="B.toml[,C.toml]",
                   help="after tuning, run one task on each file's [reference] with the final "
                   "theta frozen ([controller] frozen: not tuned on), each a session in a "
                   "subfolder evaluate-NAME; prints rms and max |e| and adds \"evaluations\" to "
                   "session.json (e.g. study/references/B_short_slow.toml)")
    p.add_argument("--tuner", choices=["watch", "live"], default="watch",
                   help="tuner source: task files from the logger (every axis's, on a "
                   "multi-axis stage), or the servo samples on the bus (each axis's)")
    view.add_options(p)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("up", help="start the process set in the background",
                       description="Starts the rig's processes in the background (output in "
                       "the session folder); the controller runs its session and exits, the "
                       "others stay until `scripts/rig down`.")
    session_options(p)
    bus_options(p)
    p.add_argument("--without", action="append", choices=layout.PROCESSES,
                   help="do not start this process (repeatable), e.g. --without controller to "
                   "replay logs into the tuner, --without plant for a real stage")
    p.add_argument("--tuner", choices=["watch", "live"], default="watch",
                   help="tuner source: task files from the logger, or servo samples on the bus")
    view.add_options(p)
    p.set_defaults(func=cmd_up)

    p = sub.add_parser("down", help="stop what `up` started and remove its namespaces")
    bus_options(p)
    p.set_defaults(func=cmd_down)

    p = sub.add_parser("status", help="who is alive, with their heartbeats",
                       description="The processes `up` started, the last logged task, and what "
                       "ffrig-status hears on the bus: each process's heartbeat (state, task, "
                       "messages per second, losses, decode errors), the channel rates, theta in "
                       "use, the last task end (overruns, resends) and decision. A controller "
                       "that ran its session to the end and exited shows as finished. Exit 1 "
                       "when a process is silent that should not be. A multi-axis rig: the "
                       "plant and the tuner (heard on every axis's bus) and a line per axis "
                       "(its bus, its controller's and logger's heartbeats, late ticks, theta "
                       "of its row by name, its last logged task); --json one object with "
                       "\"axes\".")
    bus_options(p)
    p.add_argument("--wait", type=float, default=1.6, help="[s] how long to listen")
    p.add_argument("--json", action="store_true", help="the bus part as JSON")
    p.set_defaults(func=cmd_status)

    p = sub.add_parser("spy", help="lcm-spy on the rig's bus, every channel decoded",
                       description="Opens lcm-spy (Debian's lcm.jar) on the rig's bus with "
                       "build/lcmtypes/ffrig_lcmtypes.jar on its classpath. --check/--screenshot "
                       "run it headless (Xvfb when there is no $DISPLAY): after the given time "
                       "it lists each channel with the type lcm-spy decoded it as, saves a "
                       "picture of its window, and exits 0 only if every FFRIG_ channel decoded.")
    bus_options(p)
    p.add_argument("--check", type=float, metavar="SECONDS",
                   help="headless: watch this long, list the decoded channels, exit 0/1")
    p.add_argument("--screenshot", metavar="FILE.png", help="headless: save the window here")
    p.add_argument("--xvfb", action="store_true", help="use a private Xvfb even with $DISPLAY")
    p.add_argument("--channel", metavar="NAME",
                   help="spy on the port this channel travels on: FFRIG_PLANT_U, FFRIG_PLANT_Y "
                   "and FFRIG_SERVO_BLK each have their own ([lcm] url port + 1, 2, 3); a "
                   "multi-axis plant's answers to every axis, FFRIG_STAGE_Y, are on axis 0's "
                   "bus at port + 2")
    p.add_argument("--axis", metavar="NAME",
                   help="a multi-axis rig: spy on this axis's bus ([lcm] url port + 4 a, a the "
                   "axis's place in [[axes]]); with --channel, that channel's port on it")
    p.set_defaults(func=cmd_spy)

    p = sub.add_parser("replay", help="play a logged task or session into the rig's bus",
                       description="lcm-logplayer on the rig's bus. By default only the task "
                       "channels (those ffrig-tuner --live reads in the channel table, "
                       "`ffrig-status --channels`) are played: a task file also holds "
                       "FFRIG_PLANT_U, which a running plant would answer. E.g. `scripts/rig up "
                       "--without controller --without plant --tuner live` and replay a task "
                       "into the live tuner.")
    bus_options(p)
    p.add_argument("log", help="task_NNNN.lcmlog, or a session folder (every task in order; a "
                   "multi-axis session folder: each axis's task files onto its own bus, the "
                   "axes of a task together)")
    p.add_argument("--speed", type=float, default=1.0, help="playback speed multiplier")
    p.add_argument("--all-channels", action="store_true", help="play every logged channel")
    p.add_argument("--as-is", action="store_true",
                   help="play the file as it is, not re-signed for the rig's session (the rig "
                   "refuses what another session logged)")
    p.set_defaults(func=cmd_replay)

    p = sub.add_parser("tune", help="re-tune a logged task offline and print the update",
                       description="ffrig-tuner --log on a logged task with any instrument. The "
                       "config is the session folder's rig.toml unless --config. m2 needs two "
                       "tasks with the same theta: give two files, or one and the partner is "
                       "taken from the folder's index.json.")
    p.add_argument("log", nargs="+", help="task_NNNN.lcmlog (m2: one or two)")
    p.add_argument("--method", metavar="METHOD",
                   help=METHOD_HELP)
    p.add_argument("--config", help="rig configuration (default: the session's rig.toml)")
    p.add_argument("--json", action="store_true", help="print the tuner's JSON")
    p.set_defaults(func=cmd_tune)

    p = sub.add_parser("compare", help="every instrument on the same logged task",
                       description="every instrument of the table on one logged task, side by side "
                       "(m2 with a second task of the same theta: given, or found in the "
                       "folder's index.json, else it says so).")
    p.add_argument("log", nargs="+", help="task_NNNN.lcmlog [second task for m2]")
    p.add_argument("--config", help="rig configuration (default: the session's rig.toml)")
    p.add_argument("--json", action="store_true", help="also print every update as JSON")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("view", help="serve a finished session's page (ffrig-view)",
                       description="ffrig-view on a session folder's files (session.lcmlog, the "
                       "task logs): the page `--view` showed live, with every task, on the "
                       "host's 127.0.0.1:PORT; prints the URL with its token; Ctrl-C ends it. A "
                       "multi-axis session: a page per axis (PORT, PORT + 1, ...), a URL each.")
    p.add_argument("session_dir", metavar="SESSION_DIR", help="a session folder")
    view.add_options(p)
    p.set_defaults(func=view.cmd_view)

    p = sub.add_parser("report", help="session.json and the figures of a session folder",
                       description="ffrig-report on a session folder (session.json, servo.csv, "
                       "loop.csv) and the figures the demo draws: theta.png, error.png, "
                       "error_rms.png and loop.png; for a multi-axis session a panel per axis and "
                       "per entry of Cff, and each axis's NAME/loop.png. Prints the outcome and "
                       "the files written.")
    p.add_argument("session_dir", metavar="SESSION_DIR", help="a session folder")
    p.set_defaults(func=cmd_report)

    args = top.parse_args(argv)
    if getattr(args, "tasks", None) is not None and args.tasks < 1:
        top.error("--tasks must be at least 1")
    try:
        return args.func(args)
    except RigError as e:
        print(f"rig: {e}", file=sys.stderr, flush=True)
        return 1
    except Interrupted:
        return 130
    except KeyboardInterrupt:
        return 130
