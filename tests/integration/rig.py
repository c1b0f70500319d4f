"""Helpers for the integration tests: start the rig's real executables on the bus of the test's
private network namespace, wait for what they print, stop them cleanly."""
import json
import os
import secrets
import signal
import subprocess
import sys
import tempfile
import time

BIN = os.environ.get("FFRIG_BIN", "build/bin")
TEST_BIN = os.environ.get("FFRIG_TEST_BIN", "build/tests/integration")
SOURCE = os.environ.get("FFRIG_SOURCE_DIR", ".")
URL = "udpm://239.255.76.67:7667?ttl=0"


def fail(message):
    print("FAIL: " + message, flush=True)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)
    print("ok: " + message, flush=True)


class Workdir:
    """A temporary folder holding the test's config, logs and process outputs."""

    def __init__(self, name):
        self.path = tempfile.mkdtemp(prefix=f"ffrig-{name}-")

    def file(self, name):
        return os.path.join(self.path, name)

    def key(self, name="bus.key"):
        """A bus key of the test (64 hex digits, mode 0600), created on first use."""
        path = self.file(name)
        if not os.path.exists(path):
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            with os.fdopen(fd, "w") as f:
                f.write(secrets.token_hex(32) + "\n")
        return path

    def config(self, text, name="rig.toml"):
        path = self.file(name)
        with open(path, "w") as f:
            f.write(text)
        return path


class Process:
    """A rig process with stdout and stderr in files of the work folder."""

    def __init__(self, work, name, args, env=None):
        """`env`: variables added to this process's environment (e.g. a test-only
        FFRIG_TEST_SIGKILL_AT, rig/include/ffrig/rig/kill_point.hpp)."""
        self.name = name
        self.out_path = work.file(name + ".out")
        self.err_path = work.file(name + ".err")
        self.proc = subprocess.Popen(args, stdout=open(self.out_path, "w"),
                                     stderr=open(self.err_path, "w"),
                                     env=dict(os.environ, **env) if env else None)

    def out(self):
        with open(self.out_path) as f:
            return f.read()

    def err(self):
        with open(self.err_path) as f:
            return f.read()

    def wait_for(self, text, timeout, stream="out"):
        """Seconds until `text` appears in the process's output; fails after `timeout`."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if text in (self.out() if stream == "out" else self.err()):
                return time.monotonic() - t0
            if self.proc.poll() is not None and text not in (self.out() + self.err()):
                break
            time.sleep(0.01)
        self.dump()
        fail(f"{self.name}: '{text}' did not appear within {timeout} s")

    def wait_ready(self, path, timeout):
        """Seconds until the process wrote its ready file `path` (ready_file.hpp: JSON, renamed
        into place); fails if it ends first or after `timeout`."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            try:
                with open(path) as f:
                    json.load(f)
                return time.monotonic() - t0
            except (OSError, ValueError):
                pass
            if self.proc.poll() is not None:
                break
            time.sleep(0.01)
        self.dump()
        fail(f"{self.name}: wrote no ready file {path} within {timeout} s")

    def wait(self, timeout):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.dump()
            self.proc.kill()
            fail(f"{self.name} did not exit within {timeout} s")

    def stop(self, timeout=5):
        """SIGTERM and wait: every process must shut down cleanly and exit 0."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        return self.wait(timeout)

    def kill(self):
        self.proc.kill()
        self.proc.wait()

    def dump(self):
        print(f"--- {self.name} stdout ---\n{self.out()}--- {self.name} stderr ---\n{self.err()}",
              flush=True)


def start(work, name, *args, env=None):
    return Process(work, name, [os.path.join(BIN, name)] + [str(a) for a in args], env)


def kill_at(task, k):
    """The environment that makes a rig process SIGKILL itself at sample k of task `task`
    (kill_point.hpp): a fault at a chosen point, never after a sleep."""
    return {"FFRIG_TEST_SIGKILL_AT": f"{task}:{k}"}


def wait_killed(process, timeout):
    """Waits for `process` to die of its kill point; fails unless it did (SIGKILL, its line)."""
    code = process.wait(timeout)
    if code != -9 or "FFRIG_TEST_SIGKILL_AT: SIGKILL at task" not in process.err():
        process.dump()
        fail(f"{process.name} did not die at its kill point (exit {code})")


def json_lines(text):
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("{"):
            out.append(json.loads(line))
    return out


def run(args, timeout=60):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=timeout)


SESSION_ID = "5e55101d00000001"


def rig_config(work, method="prop", tasks=3, extra="", samples=6000, controller="", lcm="",
               tuning=""):
    """A config file: the paper's setup with the test's method, task count and process settings
    (`controller` adds lines to [controller], `lcm` to [lcm], `tuning` to [tuning], `extra` adds
    sections). The bus is authenticated with the work folder's key and session id SESSION_ID."""
    return work.config(f"""
[lcm]
key_file = "{work.key()}"
session_id = "{SESSION_ID}"
{lcm}

[rig]
tasks = {tasks}
samples = {samples}

[tuning]
method = "{method}"
{tuning}

[controller]
summary = "{work.file('summary.json')}"
{controller or "theta_timeout = 20.0"}

[logger]
dir = "{work.file('log')}"
{extra}
""")


def start_rig(work, config, tuner_args=("--watch",)):
    """Plant, logger and tuner; the controller waits for their heartbeats itself."""
    procs = {
        "plant": start(work, "ffrig-plant", "--config", config),
        "logger": start(work, "ffrig-logger", "--config", config),
    }
    if tuner_args is not None:
        procs["tuner"] = start(work, "ffrig-tuner", "--config", config, *tuner_args)
    return procs


def stop_all(procs):
    codes = {}
    for name, p in procs.items():
        codes[name] = p.stop()
    for name, code in codes.items():
        if code != 0:
            procs[name].dump()
            fail(f"{name} exited with {code} on SIGTERM (expected a clean 0)")
    return codes


def summary(work):
    with open(work.file("summary.json")) as f:
        return json.load(f)


def fnv1a64(path):
    """FNV-1a 64 of a file's bytes, as the logger announces it (16 hex digits)."""
    h = 14695981039346656037
    with open(path, "rb") as f:
        for b in f.read():
            h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def inprocess_thetas(config):
    """The in-process engine's theta sequence for `config` (tests/integration/inprocess_thetas),
    the reference a rig session is held to bit for bit (check_thetas_equal)."""
    reference = run([os.path.join(TEST_BIN, "inprocess_thetas"), config])
    check(reference.returncode == 0, f"in-process engine ran ({reference.stderr.strip()})")
    return json.loads(reference.stdout)


def run_session(work, config, timeout):
    """A whole session on the real rig: plant, logger and tuner, then the controller until it
    ends the session (within `timeout` s, exit 0), then the others stopped cleanly. Returns the
    controller's summary."""
    procs = start_rig(work, config)
    controller = start(work, "ffrig-controller", "--config", config)
    code = controller.wait(timeout)
    if code != 0:
        controller.dump()
    check(code == 0, "controller finished the session and exited 0")
    codes = stop_all(procs)
    check(all(c == 0 for c in codes.values()),
          "plant, logger and tuner shut down cleanly on SIGTERM")
    return summary(work)


def check_thetas_equal(got, expected):
    """A rig session's summary (`got`) ran the in-process engine's theta sequence, bit for bit,
    and applied as many updates."""
    for e, g in zip(expected["tasks"], got["tasks"]):
        check(g["theta_hex"] == e["theta_hex"],
              f"task {e['task']}: theta {g['theta_hex']} == in-process {e['theta_hex']}")
    check(got["final_theta_hex"] == expected["final_theta_hex"],
          f"final theta {got['final_theta_hex']} == in-process {expected['final_theta_hex']}")
    updates = sum(1 for e in expected["tasks"] if e["update_due"])
    applied = sum(1 for t in got["tasks"] for d in t.get("decisions", []) if d["accepted"])
    check(applied == updates and updates >= 2, f"{applied} updates applied, as in-process")


def check_converged_to_theta0(report, lam):
    """A session.json (`report`) converged: rms(e) of the last task within 1.25 lam and every
    parameter of the final theta within 1.96 std of the last update (the one that gave it) of
    theta0 (a fixed seed: the outcome is the same on every run)."""
    last = report["tasks"][-1]
    check(last["rms_e"] <= 1.25 * lam,
          f"rms(e) of the last task {last['rms_e']:.4g} m is within 1.25 lambda = {1.25 * lam:g}")
    theta0, final, std = report["theta0"], report["final_theta"], last["update"]["std"]
    off = [i for i in range(len(theta0)) if abs(final[i] - theta0[i]) > 1.96 * std[i]]
    check(not off, f"final theta {final} is theta0 {theta0} within 1.96 std {std} (off: {off})")


def check_session_equals_inprocess(session, tasks):
    """A `scripts/rig demo` session folder ran the in-process engine's (ffrig-session's) theta
    sequence on the session's own rig.toml, bit for bit."""
    expected = inprocess_thetas(os.path.join(session, "rig.toml"))
    check(len(expected["tasks"]) == tasks, f"the in-process engine ran {tasks} tasks")
    with open(os.path.join(session, "session.json")) as f:
        report = json.load(f)
    for e, g in zip(expected["tasks"], report["tasks"]):
        check(g["theta_hex"] == e["theta_hex"],
              f"task {e['task']}: the rig ran theta {g['theta_hex']} == in-process "
              f"{e['theta_hex']}")
    check(report["final_theta_hex"] == expected["final_theta_hex"],
          f"final theta {report['final_theta_hex']} == in-process {expected['final_theta_hex']}")


def peak_rss_kb(pid):
    """A process's peak resident set (VmHWM) in kB; OSError if it is gone."""
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return 0


class Sampler:
    """Calls `sample()` every `period` seconds on a thread of its own until stop(), which takes
    one last sample (of what is still running) before it returns."""

    def __init__(self, sample, period):
        import threading
        self._sample, self._period = sample, period
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run)
        self._thread.start()

    def _run(self):
        while not self._done.is_set():
            self._sample()
            self._done.wait(self._period)

    def stop(self):
        self._done.set()
        self._thread.join()
        self._sample()


def attacked_session(work, config, attacker_args):
    """The attack suites' set-up: the in-process engine's thetas for `config` (the reference),
    plant, logger and tuner, ffrig-status following the session, rig_attacker (URL, work folder,
    then `attacker_args`) ready on the bus, and last the controller, which starts the session.
    Returns (expected, procs, status, attacker, controller); procs holds the rig and the
    controller."""
    expected = inprocess_thetas(config)
    procs = start_rig(work, config)
    status = start(work, "ffrig-status", "--config", config, "--follow", "--idle-timeout", "30",
                   "--ready-file", work.file("status.ready"))
    status.wait_ready(work.file("status.ready"), 10)
    attacker = Process(work, "rig_attacker", [os.path.join(TEST_BIN, "rig_attacker"), URL,
                                              work.path] + list(attacker_args))
    attacker.wait_ready(work.file("attacker.ready"), 10)
    controller = start(work, "ffrig-controller", "--config", config)
    procs["controller"] = controller
    return expected, procs, status, attacker, controller


def logged_task(work, samples=3000):
    """A one-task session run on the real rig without a tuner (the controller waits for plant
    and logger only): returns (config, the path of task_0000.lcmlog)."""
    config = rig_config(work, tasks=1, samples=samples,
                        controller='theta_timeout = 0.2\nwait_for = ["plant", "logger"]')
    procs = start_rig(work, config, tuner_args=None)
    controller = start(work, "ffrig-controller", "--config", config)
    check(controller.wait(30) == 0, "the rig logged one task")
    stop_all(procs)
    return config, os.path.join(work.file("log"), "task_0000.lcmlog")
