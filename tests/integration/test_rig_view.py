"""`scripts/rig up --view PORT` in headless Chromium (issue 27): the page, opened from the host
although the rig runs in its own network namespace, shows by its text the theta of each finished
task (the tuner's theta_next, from its --json-out file) within 2 s of its decision (the
controller's utime of the decision, against this test's clock when it first read the theta on
the page; or of the page's opening, for a task decided before it), draws e(t) of the running
task (its uPlot series has points while the task runs),
and shows a logger killed after the last task's theta appeared (the chosen point) as gone.
Without the token nothing but 403. A screenshot of the page is written (view.png in the session
folder). Then `scripts/rig down`, and `scripts/rig view SESSION` serves the finished session."""
import json
import os
import re
import signal
import shutil
import socket
import subprocess
import time
import urllib.error
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

import lab
import rig

TASKS = 6  # realtime: ~3 s each, so that most are decided while the page is open
netns = lab.netns_name("view")
work = rig.Workdir("rig-view")
session = work.file("session")
env = lab.env()


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def status_of(url):
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def theta_texts(update):
    return [format(v, ".9g") for v in update["theta_next"]]


def browser():
    o = Options()
    o.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1400,2200"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


port = free_port()
driver = browser()  # before the session: Chromium takes seconds to start on a loaded machine
try:
    p = lab.run_rig(env, "up", "--no-build", "--tasks", TASKS, "--realtime", "--netns", netns,
                    "--session", session, "--view", port, timeout=120)
    print(p.stdout + p.stderr)
    rig.check(p.returncode == 0, "scripts/rig up --view exited 0")
    m = re.search(r"rig: the live view: (http://127\.0\.0\.1:\d+/\?token=([0-9a-f]{32}))", p.stdout)
    rig.check(m is not None, "the launcher printed the view's URL with its token")
    url, token = m.group(1), m.group(2)
    base = url.split("?")[0]
    driver.get(url)
    code, body = status_of(base + "state.json")
    rig.check(code == 403 and b"theta" not in body, f"no token, no data (HTTP {code})")
    code, _ = status_of(base + "state.json?token=" + "0" * 32)
    rig.check(code == 403, f"another token, no data (HTTP {code})")

    jsonl = os.path.join(session, "tuner.jsonl")
    update_seen, page_seen, drawn = {}, {}, {}
    deadline = time.monotonic() + 150
    while len(page_seen) < TASKS and time.monotonic() < deadline:
        try:
            with open(jsonl) as f:
                for line in f:
                    u = json.loads(line)
                    j = u.get("second_task", -1) if u.get("second_task", -1) >= 0 else u["task"]
                    update_seen.setdefault(j, u)
        except (OSError, ValueError):
            pass
        # In one script: the page rebuilds its tables on every update (elements go stale).
        rows, decided, running = driver.execute_script(
            "const o = {}; document.querySelectorAll('#tasks tbody tr')"
            ".forEach(r => { o[r.id] = r.innerText; });"
            "const v = window.ffrigView, s = v.state, p = v.plots.e, d = {};"
            "if (s) s.tasks.forEach(t => { if (t.decision)"
            "  d[t.task] = [t.decision.utime * 1e-6, v.shown[t.task] * 1e-3, v.opened * 1e-3]; });"
            "if (!s || !s.running || !p) return [o, d, null];"
            "const done = s.tasks.some(t => t.task === s.running.task && t.rms_e !== undefined);"
            "return [o, d, [s.running.task, done, p.data[1].filter(v => v !== null).length]];")
        for j, u in update_seen.items():
            if j not in page_seen and str(j) in decided and all(
                    t in rows.get(f"task-{j}", "") for t in theta_texts(u)):
                page_seen[j] = decided[str(j)]  # (decided, shown, page opened) [s]
        if running and not running[1] and running[2] > 0:
            drawn[running[0]] = running[2]
        time.sleep(0.25)  # the browser shares 2 cores with the rig: not too many questions
    print("page: " + json.dumps(driver.execute_script(
        "const v = window.ffrigView; return {updates: v.updates, received: v.received, "
        "last_draw_ms: v.showMs};")))
    live = 0
    for j in range(TASKS):
        rig.check(j in page_seen, f"task {j}: its theta appeared on the page")
        decided_at, shown_at, opened_at = page_seen[j]
        live += decided_at > opened_at
        delay = shown_at - max(decided_at, opened_at)
        rig.check(delay <= 2.0, f"task {j}: theta on the page {delay:.2f} s after its decision"
                  + ("" if decided_at > opened_at else " (decided before the page opened)"))
    rig.check(live >= 2, f"{live} tasks were decided while the page was open")
    rig.check(drawn, f"e(t) of a running task was drawn (task: points {drawn})")

    # The chosen point: every task's theta is on the page. Now the logger dies.
    with open(os.path.join(env["FFRIG_STATE_DIR"], f"{netns}.json")) as f:
        pids = json.load(f)["pids"]
    os.kill(pids["logger"], signal.SIGKILL)
    gone, deadline = "", time.monotonic() + 15
    while time.monotonic() < deadline:
        row = driver.execute_script(
            "const r = document.getElementById('process-logger');"
            "return r ? [r.className, r.innerText] : null;")
        gone = row[1] if row else ""
        if row and row[0] == "gone":
            break
        time.sleep(0.25)  # the browser shares 2 cores with the rig: not too many questions
    rig.check("gone" in gone, f"the killed logger shows as gone ({gone!r})")
    shot = os.path.join(session, "view.png")
    driver.save_screenshot(shot)
    keep = os.environ.get("FFRIG_VIEW_SCREENSHOT")
    if keep:
        shutil.copy(shot, keep)
    w, h, _ = lab.png_info(shot)
    rig.check(w >= 1000 and h >= 1000, f"a screenshot of the page: {shot} ({w}x{h})")
    body = driver.find_element(By.TAG_NAME, "body").text
    rig.check("theta0 (the config's true parameters): [22, 3e-05]" in body, "theta0 is shown")
finally:
    if driver:
        driver.quit()
    d = lab.run_rig(env, "down", "--netns", netns)
    print(d.stdout + d.stderr)
lab.check_clean(netns, session)

# The finished session from its files, the same page.
port = free_port()
v = subprocess.Popen(lab.rig_cmd("view", session, "--view", port), stdout=subprocess.PIPE,
                     stderr=subprocess.STDOUT, text=True, env=env)
try:
    first = ""
    while "token=" not in first:
        first = v.stdout.readline()
        if not first:
            break
    m = re.search(r"(http://127\.0\.0\.1:\d+/)\?token=([0-9a-f]{32})", first)
    rig.check(m is not None, f"scripts/rig view printed the URL ({first!r})")
    code, body = status_of(m.group(1) + "state.json?token=" + m.group(2))
    state = json.loads(body)
    decided = [t for t in state["tasks"] if "decision" in t]
    rig.check(code == 200 and len(state["tasks"]) == TASKS,
              f"the finished session's page has every task ({len(state['tasks'])})")
    # The logger was killed: what it had not written yet (the last decision, maybe) is not in
    # session.lcmlog, and a damaged last event is named on the page.
    rig.check(len(decided) >= TASKS - 1, f"and the decisions the log holds ({len(decided)})")
    rig.check(state["last"] is not None and len(state["last"]["t"]) > 0,
              "and the e(t) of the task before the last, from its task file")
finally:
    v.send_signal(signal.SIGINT)
    v.wait(10)
print("ok")
