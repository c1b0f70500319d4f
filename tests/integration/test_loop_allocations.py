"""The controller's "no heap call in the loop" count is live in the real process: a lockstep
session reports 0 heap calls per task (malloc, calloc, realloc, aligned variants and free,
whoever makes them: operator new, Eigen, liblcm, GLib, glibc), and the same session with the
test-only knob FFRIG_TEST_MALLOC_IN_LOOP=3 (three malloc + free pairs in each counting window,
made as C code makes them, not through operator new) reports exactly 6 per task."""
import os

import rig

tasks = 2


def session(name, knob):
    work = rig.Workdir(name)
    config = rig.rig_config(work, tasks=tasks)
    procs = rig.start_rig(work, config)
    # The controller alone gets the knob (rig.start's Popen inherits this process's environment).
    os.environ["FFRIG_TEST_MALLOC_IN_LOOP"] = str(knob)
    try:
        controller = rig.start(work, "ffrig-controller", "--config", config)
    finally:
        del os.environ["FFRIG_TEST_MALLOC_IN_LOOP"]
    code = controller.wait(30 + 10 * tasks)
    if code != 0:
        controller.dump()
    rig.check(code == 0, f"{name}: the session ran and the controller exited 0")
    rig.stop_all(procs)
    got = rig.summary(work)
    rig.check(len(got["tasks"]) == tasks, f"{name}: {tasks} tasks ran")
    return [t["loop_allocations"] for t in got["tasks"]]


plain = session("alloc-none", 0)
rig.check(plain == [0] * tasks, f"no heap call in the loop of any task: {plain}")
knob = session("alloc-knob", 3)
rig.check(knob == [6] * tasks, f"three malloc + free pairs in the loop are 6 heap calls per task: "
                               f"{knob}")
print("PASS")
