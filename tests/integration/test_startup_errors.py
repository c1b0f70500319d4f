"""Clear start-up errors: a config with an unknown key or a bad value names file, line and key;
an unreachable bus names the URL; --help works for every process."""
import os
import subprocess

import rig

work = rig.Workdir("startup")
bad_key = work.config('[controller]\nclok = "realtime"\n', "bad_key.toml")
bad_value = work.config('[controller]\nno_theta = "sometimes"\n', "bad_value.toml")
for name in ["ffrig-plant", "ffrig-controller", "ffrig-logger", "ffrig-tuner"]:
    exe = os.path.join(rig.BIN, name)
    r = rig.run([exe, "--help"])
    rig.check(r.returncode == 0 and "--config" in r.stdout and "--lcm-url" in r.stdout,
              f"{name} --help")
    extra = ["--watch"] if name == "ffrig-tuner" else []
    r = rig.run([exe, "--config", bad_key] + extra)
    rig.check(r.returncode == 2 and f"{bad_key}:2:8: [controller] unknown key 'clok'" in r.stderr,
              f"{name}: unknown key named with file:line ({r.stderr.strip()})")
    r = rig.run([exe, "--config", bad_value] + extra)
    rig.check(r.returncode == 2
              and "no_theta: 'sometimes' is not one of wait, repeat, stop" in r.stderr,
              f"{name}: bad value named ({r.stderr.strip()})")

# A bus that cannot be reached: a namespace without a multicast route.
r = subprocess.run(["unshare", "--net", os.path.join(rig.BIN, "ffrig-plant")], capture_output=True,
                   text=True, timeout=20)
rig.check(r.returncode == 2
          and "cannot open the LCM bus 'udpm://239.255.76.67:7667?ttl=0" in r.stderr,
          f"no route: the plant names the bus URL ({r.stderr.strip()})")
r = rig.run([os.path.join(rig.BIN, "ffrig-controller"), "--lcm-url", "bogus://x"])
rig.check(r.returncode == 2 and "bogus://x" in r.stderr, f"bad URL named ({r.stderr.strip()})")
# The controller without its peers: names who is missing and where.
config = rig.rig_config(work, controller="startup_timeout = 0.5")
r = rig.run([os.path.join(rig.BIN, "ffrig-controller"), "--config", config])
rig.check(r.returncode == 3
          and "no heartbeat from ffrig-plant (on FFRIG_HEARTBEAT_PLANT)" in r.stderr,
          f"missing processes named ({r.stderr.strip()})")
# The bus key: none given, or readable by others, and the process refuses to start, saying why.
# A home without a key and no $FFRIG_KEY_FILE: the places the key is looked for hold none.
no_key = work.config("[controller]\nstartup_timeout = 0.5\n", "no_key.toml")
keyless = {k: v for k, v in os.environ.items() if k != "FFRIG_KEY_FILE"}
keyless["HOME"] = work.file("home")
for name in ["ffrig-plant", "ffrig-controller", "ffrig-logger", "ffrig-tuner"]:
    extra = ["--watch"] if name == "ffrig-tuner" else []
    r = subprocess.run([os.path.join(rig.BIN, name), "--config", no_key] + extra,
                       capture_output=True, text=True, timeout=60, env=keyless)
    rig.check(r.returncode == 2 and "no key for the bus" in r.stderr and "--insecure" in r.stderr,
              f"{name}: no key, no start ({r.stderr.strip()})")
readable = work.key("readable.key")
os.chmod(readable, 0o644)
r = rig.run([os.path.join(rig.BIN, "ffrig-plant"), "--config", no_key, "--key-file", readable])
rig.check(r.returncode == 2 and readable in r.stderr and "mode 0644" in r.stderr,
          f"a key readable by others is refused by name ({r.stderr.strip()})")
print("PASS")
