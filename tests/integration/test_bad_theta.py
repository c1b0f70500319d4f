"""A theta message that is out of bounds, non-finite, for another task, computed from another
theta, or garbage is rejected and named; theta stays; a good one is applied, also when a bad one
for the same task came first."""
import os

import rig

work = rig.Workdir("bad-theta")
config = rig.rig_config(work, tasks=4, samples=3000, controller="theta_timeout = 2.0")
plant = rig.start(work, "ffrig-plant", "--config", config)
logger = rig.start(work, "ffrig-logger", "--config", config)
probe = rig.Process(work, "rig_probe", [os.path.join(rig.TEST_BIN, "rig_probe"), rig.URL, "prop",
                                        work.key(), rig.SESSION_ID,
                                        "0:wrong_task", "0:garbage", "0:nan",
                                        "1:high", "2:wrong_prev", "2:inf", "3:nan", "3:good"])
controller = rig.start(work, "ffrig-controller", "--config", config)
rig.check(controller.wait(40) == 0, "the session ran to its end")
rig.check(probe.wait(10) == 0, "the probe sent every message")
rig.stop_all({"plant": plant, "logger": logger})

err = controller.err()
print(err)
s = rig.summary(work)
theta0 = s["tasks"][0]["theta"]
rig.check(all(t["theta"] == theta0 for t in s["tasks"]), "theta never moved on a bad message")
d0 = [d["reason"] for d in s["tasks"][0]["decisions"]]
rig.check(any("computed from task 100" in r and "waits for an update from task 0" in r for r in d0),
          "wrong task rejected and named")
rig.check("a message on FFRIG_THETA does not decode as theta_update_t" in err,
          "garbage on FFRIG_THETA named as undecodable")
rig.check(any("theta_a = nan is not finite" in r for r in d0), "NaN rejected and named")
d1 = [d["reason"] for d in s["tasks"][1]["decisions"]]
rig.check(any("theta_a = 5000 is not below its upper bound 1000" in r for r in d1),
          "out of bounds rejected and named")
d2 = [d["reason"] for d in s["tasks"][2]["decisions"]]
rig.check(any("theta_prev" in r and "is not the theta" in r for r in d2),
          "an update computed from another theta rejected and named")
rig.check(any("theta_s = inf is not finite" in r for r in d2), "Inf rejected and named")
d3 = s["tasks"][3]["decisions"]
rig.check(d3 and d3[-1]["accepted"], "a good theta for the task just run is applied")
rig.check(any("theta_a = nan is not finite" in d["reason"] for d in d3[:-1]),
          "a NaN theta for the right task did not end the wait for the good one")
rig.check(s["final_theta"] == [v * 1.01 for v in theta0], "the good theta is the final theta")
print("PASS")
