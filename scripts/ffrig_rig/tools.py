"""`scripts/rig spy` and `replay`: tools that join the bus of a rig that is up."""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

from . import layout, mimo_replay, multi_axis
from .bus import Bus
from .errors import RigError, say
from .lifecycle import load_state

JAVA_JARS = ["lcm.jar", "jchart2d.jar", "jide-oss.jar", "xmlgraphics-commons.jar", "commons-io.jar"]


def java_classpath(extra=()):
    jars = []
    for j in JAVA_JARS:
        path = os.path.join("/usr/share/java", j)
        if not os.path.exists(path):
            raise RigError(f"{path} is missing (scripts/setup.sh installs liblcm-java, "
                           f"libjchart2d-java and their jars)")
        jars.append(path)
    if not os.path.exists(layout.TYPES_JAR):
        raise RigError(f"{layout.TYPES_JAR} is missing: {layout.SETUP_HINT}")
    return ":".join(jars + [layout.TYPES_JAR] + list(extra))


def free_display():
    for n in range(90, 200):
        if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not os.path.exists(f"/tmp/.X{n}-lock"):
            return n
    raise RigError("no free X display number for Xvfb")


def display_problem(prefix, env):
    """Why lcm-spy's window cannot open ("" if it can): no $DISPLAY, or one that cannot be opened
    from where spy runs (the rig's network namespace: a TCP display such as ssh -X's
    localhost:10 is not reachable from there). Asked before the JVM starts, so that the answer
    is one line, not Java's HeadlessException."""
    display = env.get("DISPLAY", "")
    if not display:
        return "$DISPLAY is not set (no X server)"
    if not shutil.which("xdpyinfo"):  # x11-utils: without it, try and let Java say
        return ""
    try:
        p = subprocess.run(prefix + ["xdpyinfo"], env=env, capture_output=True, text=True,
                           timeout=10)
    except subprocess.TimeoutExpired:
        return f"display {display} does not answer"
    if p.returncode != 0:
        return (f"cannot open display {display}" +
                (" from the rig's network namespace" if prefix else ""))
    return ""


def joined_bus(args):
    """The bus of the rig that is up (its state), or the namespace named by --netns."""
    name = "host" if args.host_bus else args.netns
    state = load_state(name, required=False)
    if state:
        bus = Bus.from_state(state["bus"])
        return bus, state
    bus = Bus(args.netns, host_bus=args.host_bus)
    if not bus.host_bus and not bus.exists():
        raise RigError(f"no rig is up in network namespace {args.netns!r}: start one with "
                       f"`scripts/rig up` (or use --host-bus for the host's network)")
    return bus, None


def channel_bus_url(url, channel):
    """The URL `channel` travels on: the per-sample channels have ports of their own (the
    channel table's bus column, `ffrig-status --channels --json`: [lcm] url's port + offset)."""
    p = subprocess.run([layout.program("ffrig-status"), "--channels", "--json"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise RigError(f"ffrig-status --channels: {p.stderr.strip()}")
    rows = {r["channel"]: r for r in json.loads(p.stdout)}
    if channel not in rows:
        raise RigError(f"--channel {channel}: not a channel of the rig ({', '.join(rows)})")
    offset = rows[channel]["port_offset"]
    m = re.fullmatch(r"udpm://([^:?]*):(\d+)(.*)", url)
    if offset == 0 or not m:
        return url
    return f"udpm://{m.group(1)}:{int(m.group(2)) + offset}{m.group(3)}"


def axis_bus(url, state, axis):
    """A multi-axis rig's axis `axis`: its bus (the URL at port + 4 a); RigError naming the axes
    there are (or that the rig has one)."""
    axes = (state or {}).get("axes") or []
    if axis not in axes:
        raise RigError(f"--axis {axis}: " + (f"the rig's axes are {', '.join(axes)}" if axes
                                             else "the rig that is up has one axis"))
    return multi_axis.axis_url(url, axes.index(axis))


def cmd_spy(args):
    bus, state = joined_bus(args)
    if args.axis:  # a multi-axis rig: the axis's own bus (its channels, unchanged)
        bus.url = axis_bus(bus.url, state, args.axis)
    if args.channel:  # a per-sample channel: its own port
        bus.url = channel_bus_url(bus.url, args.channel)
    host = "lab" if bus.hosts else "controller"
    # Debian's /usr/bin/lcm-spy runs `java -Xincgc`, an option Java 9 removed (the JVM refuses
    # to start on Java 17), and names jchart2d.jar, which liblcm-java does not depend on; so the
    # JVM is started here with the jars spy needs. jide-oss touches sun.swing internals.
    java = ["java", "-Djava.net.preferIPv4Stack=true", "-Xmx256m",
            "--add-exports", "java.desktop/sun.swing=ALL-UNNAMED",
            "--add-opens", "java.desktop/javax.swing=ALL-UNNAMED"]
    headless = args.check is not None or args.screenshot is not None
    xvfb = None
    env = dict(os.environ)
    try:
        if headless and (args.xvfb or not env.get("DISPLAY")):
            n = free_display()
            xvfb = subprocess.Popen(bus.prefix(host) + ["Xvfb", f":{n}", "-screen", "0",
                                                        "1024x700x24", "-nolisten", "tcp"],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    start_new_session=True)
            env["DISPLAY"] = f":{n}"
            deadline = time.monotonic() + 10
            while not os.path.exists(f"/tmp/.X11-unix/X{n}") and time.monotonic() < deadline:
                time.sleep(0.05)
        if not headless:
            problem = display_problem(bus.prefix(host), env)
            if problem:
                raise RigError(f"lcm-spy needs a display: {problem}; headless: `scripts/rig spy "
                               "--check 10` (lcm-spy on a private Xvfb: lists every channel and "
                               "the type it decoded; --screenshot FILE.png saves its window), or "
                               "the bus as text: `scripts/rig status`, `ffrig-status --follow`")
            cmd = bus.prefix(host) + java + ["-cp", java_classpath(), "lcm.spy.Spy",
                                             f"--lcm-url={bus.url}"]
            say(f"rig: lcm-spy on {bus.url}" + (f" in {bus.host_of(host)}" if bus.host_of(host)
                                                else ""))
            return subprocess.call(cmd, env=env)
        if not os.path.exists(layout.SPYCHECK_JAR):
            raise RigError(f"{layout.SPYCHECK_JAR} is missing: {layout.SETUP_HINT}")
        seconds = args.check if args.check is not None else 4.0
        cmd = bus.prefix(host) + java + ["-cp", java_classpath([layout.SPYCHECK_JAR]),
                                         "lcm.spy.SpyCheck", bus.url, str(seconds)]
        if args.screenshot:
            cmd += ["--screenshot", os.path.abspath(args.screenshot)]
        # What spy must decode, channel by channel: the rig's one channel table.
        cmd += [f"{row['channel']}={row['type']}" for row in layout.channel_table()]
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=seconds + 60)
        sys.stdout.write(p.stdout)
        if p.returncode not in (0, 1):
            sys.stderr.write(p.stderr)
        return p.returncode
    finally:
        if xvfb:
            os.killpg(xvfb.pid, signal.SIGTERM)
            xvfb.wait()


def task_files(path):
    """A task file, or the task files of a session folder in task order."""
    if os.path.isdir(path):
        files = sorted(f for f in os.listdir(path) if re.fullmatch(r"task_\d+\.lcmlog", f))
        if not files:
            raise RigError(f"{path}: no task_NNNN.lcmlog in this folder")
        return [os.path.join(path, f) for f in files]
    if not os.path.exists(path):
        raise RigError(f"{path}: no such file")
    return [path]


def cmd_replay(args):
    bus, state = joined_bus(args)
    host = "lab" if bus.hosts else "controller"
    channels = ".*" if args.all_channels else layout.task_channels()
    axes = mimo_replay.session_axes(args.log)
    mimo_replay.refuse_mismatch(args.log, axes, state)
    if axes:  # a multi-axis session: each axis's files on its own bus, task by task
        return mimo_replay.replay(args, bus, state, axes, host, channels)
    for f in task_files(args.log):
        played = f
        if state and not args.as_is:
            # The rig that is up refuses messages of another session (a replay attack, unless the
            # key's holder re-signs them for its session): re-signed after checking every event.
            played = os.path.join(layout.STATE_DIR, f"replay-{os.getpid()}.lcmlog")
            p = subprocess.run([layout.program("ffrig-key"), "reseal", f, played, "--config",
                                state["config"]], capture_output=True, text=True)
            if p.returncode != 0:
                raise RigError(f"cannot re-sign {f} for the rig's session: {p.stderr.strip()}")
        say(f"rig: replaying {f} ({channels}) at {args.speed}x on {bus.url}")
        cmd = bus.prefix(host) + ["lcm-logplayer", f"--speed={args.speed}",
                                  f"--regexp={channels}", f"--lcm-url={bus.url}", played]
        code = subprocess.call(cmd)
        if played != f:
            os.unlink(played)
        if code != 0:
            raise RigError(f"lcm-logplayer exited {code} on {f}")
    return 0
