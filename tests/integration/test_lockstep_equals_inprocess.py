"""A session over LCM in lockstep gives exactly (bit for bit) the theta sequence of the
in-process engine for the same config and seed; the control loop allocates nothing."""
import json
import os
import sys

import rig

method = sys.argv[1]
tasks = 4
work = rig.Workdir("lockstep-" + method)
config = rig.rig_config(work, method=method, tasks=tasks)

expected = rig.inprocess_thetas(config)
got = rig.run_session(work, config, 100)
rig.check(got["complete"], "the session is complete")
rig.check(len(got["tasks"]) == tasks, f"{tasks} tasks ran")
rig.check_thetas_equal(got, expected)
rig.check(got["tasks"][0]["theta_hex"] != got["final_theta_hex"], "theta moved during the session")
for t in got["tasks"]:
    rig.check(t["loop_allocations"] == 0,
              f"task {t['task']}: no heap allocation in the control loop ({t['loop_allocations']})")
    rig.check(t["samples_closed"] == 6000 and t["usable"],
              f"task {t['task']}: 6000 samples, usable")

with open(os.path.join(work.file("log"), "index.json")) as f:
    index = json.load(f)
rig.check([t["task"] for t in index["tasks"]] == list(range(tasks)),
          "the logger indexed every task")
rig.check(all(t["complete"] and t["missing"] == 0 and t["servo_samples"] == 6000
              for t in index["tasks"]), "every task file is complete (no sample lost)")
print("PASS")
