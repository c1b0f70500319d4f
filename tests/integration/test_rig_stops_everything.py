"""`scripts/rig demo` stops everything it started and removes its namespace both when it is
interrupted (SIGINT, as Ctrl-C sends it) and when one of the rig's processes dies mid-session."""
import os
import signal
import subprocess
import time

import lab
import rig


def start_demo(tag):
    netns = lab.netns_name(tag)
    session = rig.Workdir("rig-" + tag).file("session")
    out = open(session + ".log", "w")
    p = subprocess.Popen(lab.rig_cmd("demo", "--no-build", "--tasks", 40, "--netns", netns,
                                     "--session", session), stdout=out, stderr=subprocess.STDOUT,
                         env=lab.env(), text=True)
    return p, netns, session, session + ".log"


def wait_for_task(log, p, timeout=60):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        with open(log) as f:
            if "task   0" in f.read():
                return
        if p.poll() is not None:
            break
        time.sleep(0.05)
    with open(log) as f:
        print(f.read())
    rig.fail("the demo did not finish task 0")


def finish(p, log):
    """The launcher's exit code and its output, once it has exited."""
    code = p.wait(30)
    with open(log) as f:
        text = f.read()
    print(text)
    return code, text


# Ctrl-C: SIGINT to the launcher (its processes are in their own groups, so only it gets it).
p, netns, session, log = start_demo("sigint")
wait_for_task(log, p)
rig.check(len(lab.processes_mentioning(session)) >= 5,
          "plant, logger, tuner, controller, status run")
p.send_signal(signal.SIGINT)
code, text = finish(p, log)
rig.check(code == 130, f"the interrupted demo exits 130 ({code})")
rig.check("stopping the rig" in text, "it says it stops the rig")
lab.check_clean(netns, session)

# A dying process: kill the plant mid-session.
p, netns, session, log = start_demo("plant-dies")
wait_for_task(log, p)
plants = [pid for pid, cmd in lab.processes_mentioning(session) if "ffrig-plant" in cmd]
rig.check(len(plants) == 1, "the plant runs")
os.kill(plants[0], signal.SIGKILL)
code, text = finish(p, log)
rig.check(code == 1, f"the demo exits 1 when a process dies ({code})")
rig.check("ffrig-plant died" in text, "it names the process that died")
lab.check_clean(netns, session)
print("PASS")
