"""A rational Cff = B/A (issue 25) over LCM in lockstep: the two-mass stage of
tests/unit/two_mass_setup.hpp, exactly in the model set, gives the in-process engine's theta
sequence bit for bit, B/A runs in the controller without a heap call, and theta moves."""

import rational_stage
import rig

tasks = 3
work = rig.Workdir("lockstep-rational")
config = rig.rig_config(work, tasks=tasks, controller="theta_timeout = 60.0",
                        tuning=rational_stage.TUNING,
                        extra=rational_stage.BASIS_PLANT + rational_stage.LIMITS)
expected = rig.inprocess_thetas(config)
got = rig.run_session(work, config, 200)
rig.check(got["complete"], "complete")
rig.check_thetas_equal(got, expected)
rig.check(got["tasks"][0]["theta_hex"] != got["final_theta_hex"], "theta moved")
for t in got["tasks"]:
    rig.check(t["loop_allocations"] == 0, f"task {t['task']}: no allocation")
