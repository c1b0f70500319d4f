"""The fault suite (issue 13): a session of the real processes in this test's own network
namespace, with one fault injected: packet loss on the multicast bus (nftables `numgen random`
drops), duplicated packets (nftables `dup to lo`), kill -9 and restart of the logger or of the
controller, a full tmpfs under the session
folder. For every case it prints tasks run, tuned, repaired and refused, and asserts:
  - every applied theta equals the offline tuner's (ffrig-tuner --log) on the final task file;
  - no task file or index entry is lost or overwritten (one entry per task id, checksums of the
    files as indexed);
  - the session's report tells the truth (complete only if it is; the counts add up);
  - loss up to 1 %: every task tunes, with the in-process engine's theta sequence bit for bit.
    tests/integration/test_faults.py CASE   (loss0.1, loss1, loss10, dup1, kill_logger,
                                             kill_controller, full_disk)
"""
import json
import os
import subprocess
import sys
import time

import netfault
import rig

case = sys.argv[1]
if case == "full_disk" and os.environ.get("FFRIG_IN_MOUNTNS") != "1":
    # A private mount namespace: the small tmpfs is this test's alone and goes away with it.
    os.environ["FFRIG_IN_MOUNTNS"] = "1"
    os.execvp("unshare", ["unshare", "--mount", "--", sys.executable] + sys.argv)
TASKS = 4
SAMPLES = 3000
work = rig.Workdir("faults-" + case)
log_dir = work.file("log")
# A lost u(k) or y(k) costs resend_after in lockstep: 3 ms keeps the 10 % case short.
controller_lines = 'theta_timeout = 20.0\nno_theta = "repeat"\nresend_after = 0.003'
config = rig.rig_config(work, method="prop", tasks=TASKS, samples=SAMPLES,
                        controller=controller_lines)


MULTICAST = ["ip", "daddr", "224.0.0.0/4"]


def drop_multicast(percent):
    """Drops `percent` % of the multicast packets this namespace receives."""
    netfault.add_rule("ffft", MULTICAST + netfault.random_share(percent) + ["counter", "drop"])


def servo_block_port():
    """The UDP port FFRIG_SERVO_BLK travels on (the rig URL's port + its offset in the channel
    table, `ffrig-status --channels --json`): the logger's samples, a message per 64 of them."""
    r = rig.run([os.path.join(rig.BIN, "ffrig-status"), "--channels", "--json"])
    rig.check(r.returncode == 0, f"ffrig-status --channels --json ran ({r.stderr.strip()})")
    offset = {row["channel"]: row for row in json.loads(r.stdout)}["FFRIG_SERVO_BLK"]["port_offset"]
    return int(rig.URL.split(":")[2].split("?")[0]) + offset


def duplicate_multicast(percent):
    """Delivers `percent` % of the multicast packets on lo twice: `dup to lo` at lo's ingress
    sends a copy out on lo, which loops it back in (nftables has no reordering or delay). The
    logger receives only the servo blocks and the control traffic, a few hundred messages, so 1 %
    at random may miss all of them; a second rule therefore duplicates every 16th servo block by
    its count (the copy is the next count, so it is not copied again)."""
    netfault.add_rule("ffftd", MULTICAST + netfault.random_share(percent) +
                      ["counter", "dup", "to", "lo"], family="netdev", hook="ingress device lo")
    netfault.nft("add", "rule", "netdev", "ffftd", "c", *MULTICAST, "udp", "dport",
                 str(servo_block_port()), "numgen", "inc", "mod", "16", "0", "dup", "to", "lo")


def offline_theta(path):
    r = rig.run([os.path.join(rig.BIN, "ffrig-tuner"), "--config", config, "--log", path])
    if r.returncode != 0:
        return None, r.stderr.strip()
    return rig.json_lines(r.stdout)[-1]["theta_next"], ""


def wait_for_index(n, timeout):
    """Waits until the logger's index holds `n` task entries."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open(os.path.join(log_dir, "index.json")) as f:
                if len(json.load(f)["tasks"]) >= n:
                    return True
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    return False


expect_all_tuned = case in ("loss0.1", "loss1", "dup1")
if case.startswith("loss"):
    drop_multicast(float(case[4:]))
if case.startswith("dup"):
    duplicate_multicast(float(case[3:]))
if case == "full_disk":
    os.makedirs(log_dir)
    # A task file of 3000 samples in servo blocks is ~230 kB: the third task fills the disk.
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=560k", "tmpfs", log_dir],
                       capture_output=True, text=True)
    rig.check(r.returncode == 0, f"a 560 kB tmpfs (two task files) mounted on the session folder "
              f"({r.stderr.strip()})")

procs = rig.start_rig(work, config)
# kill_controller: the controller kills itself at sample SAMPLES // 2 of task 2 (kill_point.hpp),
# a chosen point, not a moment a sleep happens to land on.
controller = rig.start(work, "ffrig-controller", "--config", config,
                       env=rig.kill_at(2, SAMPLES // 2) if case == "kill_controller" else None)
restarted = None
if case == "kill_logger":
    # Right after the end of task 1: the index and task files of tasks 0 and 1 must survive.
    rig.check(wait_for_index(2, 60), "tasks 0 and 1 were indexed")
    procs["logger"].kill()
    procs["logger"] = rig.start(work, "ffrig-logger", "--config", config)
    restarted = "logger"
elif case == "kill_controller":
    # During task 2: its id must not be used again, tasks 0-1 not overwritten.
    rig.wait_killed(controller, 60)
    rig.check(f"SIGKILL at task 2 sample {SAMPLES // 2}" in controller.err(),
              "the controller died in task 2, at its kill point")
    rig.check(wait_for_index(2, 60), "tasks 0 and 1 were indexed")
    before = {n: rig.fnv1a64(os.path.join(log_dir, n)) for n in os.listdir(log_dir)
              if n.endswith(".lcmlog") and n.startswith("task_")}
    controller = rig.start(work, "ffrig-controller", "--config", config)
    restarted = "controller"
code = controller.wait(150)
if code not in (0, 4):
    controller.dump()
rig.check(code in (0, 4), f"the controller ended the session (exit {code})")
# The logger announces the last task file (which ended the controller's wait for it), then
# rewrites the index and prints its line for the task: the line, not a sleep, says it is done.
last_task = rig.summary(work)["tasks"][-1]["task"]
deadline = time.monotonic() + 10
while (f"ffrig-logger: task {last_task} -> " not in procs["logger"].out()
       and time.monotonic() < deadline and procs["logger"].proc.poll() is None):
    time.sleep(0.02)
codes = {name: p.stop() for name, p in procs.items()}
for name, c in codes.items():
    if c != 0:
        procs[name].dump()
    rig.check(c == 0, f"{name} kept running through the fault and stopped cleanly (exit {c})")
dropped = netfault.matched_packets("ffft") if case.startswith("loss") else 0
duplicated = netfault.matched_packets("ffftd", "netdev") if case.startswith("dup") else 0

summary = rig.summary(work)
with open(os.path.join(log_dir, "index.json")) as f:
    index = json.load(f)

# ---- no task file or index entry lost or overwritten --------------------------------------
ids = [t["task"] for t in index["tasks"]]
rig.check(len(ids) == len(set(ids)), f"one index entry per task id ({ids})")
run_ids = [t["task"] for t in summary["tasks"]]
rig.check(len(run_ids) == len(set(run_ids)), f"no task id was used twice ({run_ids})")
rig.check(run_ids == list(range(TASKS)), f"tasks 0..{TASKS - 1} ran, each once ({run_ids})")
logged = {t["task"]: t for t in index["tasks"]}
for t in summary["tasks"]:
    if t.get("status") == -1:
        continue  # cut off by the controller's own death: no task end exists
    if case == "full_disk" and t["task"] not in logged:
        # The index cannot grow on a full disk; the old one stays whole, the logger says why.
        rig.check(f"task {t['task']}: " in procs["logger"].err()
                  and "reported as failed" in procs["logger"].err(),
                  f"task {t['task']}: not in the index (disk full), reported failed by the logger")
        continue
    rig.check(t["task"] in logged, f"task {t['task']} is in the index")
for t in index["tasks"]:
    path = os.path.join(log_dir, t["file"])
    rig.check(os.path.exists(path), f"{t['file']} exists")
    if not t.get("failed"):
        rig.check(rig.fnv1a64(path) == t["checksum_fnv1a64"],
                  f"{t['file']}: its bytes are what the index says (not overwritten)")
if case == "kill_controller":
    for name, h in before.items():
        rig.check(rig.fnv1a64(os.path.join(log_dir, name)) == h,
                  f"{name}: not touched by the restarted controller's session")

# ---- every applied theta is the offline tuner's on the final file -------------------------
tuned, refused, reasons = 0, 0, []
for t in summary["tasks"]:
    for d in t.get("decisions", []):
        if d["accepted"]:
            tuned += 1
            rig.check(d["from_task"] in logged,
                      f"task {d['from_task']}: tuned from an indexed file")
            entry = logged[d["from_task"]]
            theta, why = offline_theta(os.path.join(log_dir, entry["file"]))
            rig.check(theta is not None,
                      f"task {d['from_task']}: the offline tuner takes its file ({why})")
            rig.check(theta == t["theta_after"],
                      f"task {d['from_task']}: applied theta {t['theta_after']} == offline {theta}")
        else:
            refused += 1
            reasons.append(d["reason"])
            rig.check(d["reason"] != "", f"task {t['task']}: the refusal names its reason")
repaired = sum(t.get("repaired", 0) for t in index["tasks"])
updates_due = TASKS  # prop: one update after every task
print(f"faults {case}: tasks run {len(run_ids)}, tuned {tuned}, repaired samples {repaired}, "
      f"refused {refused}; packets dropped {dropped}, duplicated {duplicated}"
      + (f"; restarted {restarted}" if restarted else ""))
for r in reasons:
    print(f"  refused: {r[:200]}")

# ---- the report is true --------------------------------------------------------------------
honest = tuned == updates_due and all(t.get("usable") for t in summary["tasks"])
if summary["complete"]:
    rig.check(len(run_ids) == TASKS, "a session called complete ran every task")
rig.check(summary["updates_applied"] == tuned and summary["updates_refused"] == refused,
          f"the summary's counts are the decisions ({summary['updates_applied']} applied, "
          f"{summary['updates_refused']} refused)")
rig.check(tuned + refused >= sum(1 for t in summary["tasks"] if t.get("usable")),
          "every usable task got a decision")

if expect_all_tuned:
    rig.check(tuned == TASKS, f"{case}: every task tuned ({tuned} of {TASKS})")
    expected = rig.inprocess_thetas(config)
    for e, g in zip(expected["tasks"], summary["tasks"]):
        rig.check(g["theta_hex"] == e["theta_hex"],
                  f"task {e['task']}: theta {g['theta_hex']} == "
                  f"loss-free in-process {e['theta_hex']}")
    rig.check(summary["final_theta_hex"] == expected["final_theta_hex"],
              "the final theta is the loss-free one, bit for bit")
    rig.check(summary["complete"], "the session is complete")
if case == "dup1":
    rig.check(duplicated > 0, "packets were duplicated")
    # A byte-identical copy repeats its authentication trailer's sequence number: the logger's
    # verifier refuses it as a replay before the task assembler sees it (which would drop it as
    # an exact duplicate on a bus without a key).
    exact = sum(t.get("exact_duplicates", 0) for t in index["tasks"])
    replays = procs["logger"].err().count("not newer than")
    rig.check(exact > 0 or replays > 0,
              f"the logger dropped the duplicated packets ({exact} exact duplicates, "
              f"{replays} replay refusals named)")
if case == "loss10":
    rig.check(repaired > 0, "at 10 % loss samples were repaired")
if case == "kill_logger":
    rig.check(ids[:2] == [0, 1], "the restarted logger kept tasks 0 and 1 in the index")
    rig.check(len(ids) == TASKS, f"the restarted logger indexed every task ({ids})")
    rig.check(tuned >= TASKS - 1, f"at most the task at the restart went untuned ({tuned})")
if case == "kill_controller":
    rig.check(any(t.get("status") == -1 for t in summary["tasks"]),
              "the task cut off by the kill is in the summary, marked")
    rig.check(summary["complete"], "the resumed session completed")
if case == "full_disk":
    failed = [t for t in index["tasks"] if t.get("failed")]
    err = procs["logger"].err()
    rig.check(len(failed) >= 1 or "reported as failed" in err,
              "a task was reported failed when the disk filled")
    rig.check(summary["updates_refused"] >= 1, "the summary counts the refused updates")
    for t in failed:
        rig.check(not t["complete"] and "No space" in t["problem"],
                  f"{t['file']}: failed, not complete: {t['problem']}")
        rig.check(all(d["from_task"] != t["task"] or not d["accepted"]
                      for s in summary["tasks"] for d in s.get("decisions", [])),
                  f"no theta applied from the failed task {t['task']}")
    subprocess.run(["umount", log_dir])
print("PASS")
