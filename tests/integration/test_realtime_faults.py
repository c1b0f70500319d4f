"""Late and lost messages on purpose in a realtime session: the plant stalls 40 ms at k = 1000
and 3000, loses the first u(2000) and y(2500) of every task, and an nftables rule in this test's
own namespace drops 1 % of the plant's packets (u and y) at random. The controller waits and
re-sends, the schedule catches up, the counts are logged, and the tuner tunes to the very theta
sequence of the in-process engine."""
import subprocess

import rig
import realtime_common as rt

tasks = 3
stall_ms = 40.0
work = rig.Workdir("realtime-faults")
config = rig.rig_config(work, tasks=tasks, controller="""
clock = "realtime"
theta_timeout = 20.0
resend_after = 0.004
""", extra=f"""
[plant_sim]
stall_at = [1000, 3000]
stall_ms = {stall_ms}
lose_u_at = [2000]
lose_y_at = [2500]
""")

# LCM's small-message layout after the UDP header: "LC02", a sequence number, the channel name.
# Match the channels FFRIG_PLANT_U and FFRIG_PLANT_Y only (on their ports, [lcm] url port + 1
# and + 2): a lost servo sample would be lost data.
plant_channels = "0x" + b"FFRIG_PLANT_".hex()
for cmd in (["nft", "add", "table", "ip", "ffrt"],
            ["nft", "add", "chain", "ip", "ffrt", "pre",
             "{ type filter hook prerouting priority 0; }"],
            ["nft", "add", "rule", "ip", "ffrt", "pre", "ip", "daddr", "224.0.0.0/4", "udp",
             "dport", "7668-7669", "@th,128,96", plant_channels, "numgen", "random", "mod", "1000",
             "<", "10", "counter", "drop"]):
    r = subprocess.run(cmd, capture_output=True, text=True)
    rig.check(r.returncode == 0, f"{' '.join(cmd[:4])}: {r.stderr.strip() or 'ok'}")

got, procs = rt.run_session(work, config, tasks)

ruleset = subprocess.run(["nft", "list", "table", "ip", "ffrt"], capture_output=True,
                         text=True).stdout
dropped = int(ruleset.split("counter packets ")[1].split()[0])
rig.check(dropped > 0, f"the nftables rule dropped {dropped} plant packets")
total_resends = sum(t["resends"] for t in got["tasks"])
rig.check(total_resends >= 2 * tasks + dropped // 2,
          f"{total_resends} re-sends: at least one per lost u(2000) and y(2500) of each task and "
          f"per two dropped packets ({dropped})")
# Each stall forces floor(S / Ts) samples late from its k on, each found marked late by its k.
rt.check_injected_late(work, got, [1000, 3000], stall_ms)
for t in got["tasks"]:
    rig.check(t["behind_max_us"] >= (stall_ms - 0.5) * 1000,
              f"task {t['task']}: largest lag {t['behind_max_us']:.0f} us >= the stall")
    rig.check(t["resends"] >= 2, f"task {t['task']}: {t['resends']} re-sends (u(2000), y(2500))")
    rig.check(t["latency_max_us"] >= stall_ms * 1000,
              f"task {t['task']}: u->y max {t['latency_max_us']:.0f} us shows the stall")
rig.check("ignored" not in procs["plant"].err(),
          "the plant never saw a u out of order (it never had to step over or back)")
print("PASS")
