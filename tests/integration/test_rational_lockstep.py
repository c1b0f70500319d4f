"""A rational Cff = B/A (issue 25) over LCM in lockstep: the two-mass stage of
tests/unit/two_mass_setup.hpp, exactly in the model set, gives the in-process engine's theta
sequence bit for bit, B/A runs in the controller without a heap call, and theta moves."""

import rational_stage
import rig

tasks = 3
work = rig.Workdir("lockstep-rational")
<<<<<<< HEAD
config = work.config(f"""
[lcm]
key_file = "{work.key()}"
session_id = "{rig.SESSION_ID}"
[rig]
tasks = {tasks}
samples = 6000
[basis]
functions = [{{ name = "a", difference = 2 }},
             {{ name = "j", difference = 3 }}, {{ name = "s", difference = 4 }}]
denominator = [{{ name = "d1", difference = 1 }}, {{ name = "d2", difference = 2 }}]
[plant]
theta0 = [0.7493958891996114, 7.951337339924297e-05, 2.8761241860002593e-06,
          3.6142442454201355e-06, 2.396770155000216e-07]
[tuning]
method = "prop"
theta_init = [20.0, 0.0, 0.0, 0.0, 0.0]
[limits]
min_step = [1.0, 1e-3, 1e-4, 1e-3, 1e-5]
[controller]
summary = "{work.file('summary.json')}"
theta_timeout = 60.0
[logger]
dir = "{work.file('log')}"
""")
expected = rig.inprocess_thetas(config)
got = rig.run_session(work, config, 200)
=======
config = rig.rig_config(work, tasks=tasks, controller="theta_timeout = 60.0",
                        tuning=rational_stage.TUNING,
                        extra=rational_stage.BASIS_PLANT + rational_stage.LIMITS)
reference = rig.run([os.path.join(rig.TEST_BIN, "inprocess_thetas"), config])
rig.check(reference.returncode == 0, f"in-process engine ran ({reference.stderr.strip()})")
expected = json.loads(reference.stdout)
procs = rig.start_rig(work, config)
controller = rig.start(work, "ffrig-controller", "--config", config)
code = controller.wait(200)
if code != 0:
    controller.dump()
rig.check(code == 0, "controller finished")
codes = rig.stop_all(procs)
rig.check(all(c == 0 for c in codes.values()), "plant, logger and tuner shut down cleanly")
got = rig.summary(work)
>>>>>>> ratrig
rig.check(got["complete"], "complete")
rig.check_thetas_equal(got, expected)
rig.check(got["tasks"][0]["theta_hex"] != got["final_theta_hex"], "theta moved")
for t in got["tasks"]:
    rig.check(t["loop_allocations"] == 0, f"task {t['task']}: no allocation")
