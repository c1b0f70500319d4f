"""ffrig-view's cost (issue 27), one run: the same realtime session at 2 kHz (the paper's
Ts = 0.5 ms), alternately without and with the view and its page open in headless Chromium,
REPEATS times each (`scripts/rig demo --realtime`, its own namespace); the rig's late ticks
(session.json: the tasks' overruns summed) of each, their medians; and ffrig-view's CPU (user +
system over its wall time) and peak memory (VmHWM), sampled from /proc until it exits.
  python3 bench/view_bench.py [REPEATS] [--tasks N]   (root: the rig's namespaces)"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
RIG = os.path.join(ROOT, "scripts", "rig")
parser = argparse.ArgumentParser()
parser.add_argument("repeats", nargs="?", type=int, default=3)
parser.add_argument("--tasks", type=int, default=8)
args = parser.parse_args()
work = tempfile.mkdtemp(prefix="ffrig-view-bench-")
env = dict(os.environ, FFRIG_STATE_DIR=os.path.join(work, "state"),
           FFRIG_KEY_FILE=os.path.join(work, "bus.key"))
TICK = os.sysconf("SC_CLK_TCK")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from ffrig_rig import records  # noqa: E402


def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    o = Options()
    o.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def sample(pid):
    """(cpu seconds, VmHWM kB) of a running process, or None."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        with open(f"/proc/{pid}/status") as f:
            hwm = int(re.search(r"VmHWM:\s+(\d+)", f.read()).group(1))
        return (int(fields[11]) + int(fields[12])) / TICK, hwm
    except (OSError, AttributeError, IndexError):
        return None


def session(i, view):
    folder = os.path.join(work, f"s{i}-{'view' if view else 'bare'}")
    cmd = [RIG, "demo", "--no-build", "--realtime", "--tasks", str(args.tasks), "--netns",
           f"ffvb-{os.getpid()}", "--session", folder]
    if view:
        cmd += ["--view", "0"]
    # Chromium starts before the session (seconds on a loaded machine), so that the page is open
    # from the session's first task on.
    driver = browser() if view else None
    log = open(os.path.join(work, f"s{i}-{'view' if view else 'bare'}.out"), "w+")
    p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, text=True, env=env)
    pid, last, t0, url = None, None, None, None
    # The view's and its relay's ready files (JSON, written whole), not the launcher's words:
    # the page's URL is the relay's port and the view's token (scripts/ffrig_rig/view.py).
    while view and p.poll() is None:
        try:
            with open(os.path.join(folder, "view-relay.ready")) as f:
                relay = json.load(f)
            with open(os.path.join(folder, "view.ready")) as f:
                ready = json.load(f)
        except (OSError, json.JSONDecodeError):
            time.sleep(0.05)
            continue
        pid, t0 = ready["pid"], time.monotonic()
        url = f"http://127.0.0.1:{relay['port']}/?token={ready['token']}"
        break
    if pid:  # sample the view until it exits (the demo stops it after the session)
        import threading

        def watch():
            nonlocal last
            while True:
                s = sample(pid)
                if s is None:
                    return
                last = (s, time.monotonic() - t0)
                time.sleep(0.2)
        w = threading.Thread(target=watch)
        w.start()
        driver.get(url)
    p.wait()
    log.seek(0)
    out = log.read()
    log.close()
    if pid:
        w.join()
    if driver:
        driver.quit()
    report = records.load_in(folder, "session")  # checked against schemas/session.schema.json
    late = sum(t.get("overruns", 0) for t in report["tasks"])
    return late, last, p.returncode, out


bare, viewed, cpu, hwm = [], [], [], []
for i in range(args.repeats):
    for view in (False, True):
        late, last, code, out = session(i, view)
        if code != 0:
            print(out, file=sys.stderr)
        (viewed if view else bare).append(late)
        if view and last:
            (cpu_s, kb), wall = last
            cpu.append(100.0 * cpu_s / wall)
            hwm.append(kb / 1024.0)
        print(f"run {i} {'with the view' if view else 'without'}: late ticks {late}"
              + (f", ffrig-view CPU {cpu[-1]:.1f} %, peak memory {hwm[-1]:.1f} MiB"
                 if view and last else ""), flush=True)
med = statistics.median
print(f"late ticks per session of {args.tasks} tasks x 6000 samples at 2 kHz, median of "
      f"{args.repeats}: without the view {med(bare)} (runs {bare}), with the page open "
      f"{med(viewed)} (runs {viewed})")
if cpu:
    print(f"ffrig-view: CPU {med(cpu):.1f} % of one core (median; runs "
          f"{', '.join(f'{c:.1f}' for c in cpu)}), peak memory (VmHWM) {max(hwm):.1f} MiB")
