"""The benchmark's bare LCM round trip (ffrig-lcm-pingpong, scripts/bench_rig.sh) in each of its
ways of waiting and ports: the ping's last message stops the echo, which exits 0 by itself, and
neither end prints a line on stderr (a blocking lcm_handle cut by a signal made liblcm print
"Error: lcm_handle read: Interrupted system call" in runs that had succeeded). A SIGTERM still
ends an echo, quietly, whenever it comes."""
import json
import os
import signal

import rig

PINGPONG = os.path.join(rig.BIN, "ffrig-lcm-pingpong")
work = rig.Workdir("pingpong")
for wait in ("block", "poll"):
    for ports in ("one", "own"):
        tag = f"{wait}-{ports}"
        echo = rig.Process(work, "echo-" + tag, [PINGPONG, "echo", rig.URL, wait, ports])
        ping = rig.run([PINGPONG, "ping", 300, 0, rig.URL, wait, ports], timeout=60)
        rig.check(ping.returncode == 0,
                  f"{tag}: the ping ran (exit {ping.returncode}, {ping.stderr.strip()})")
        result = json.loads(ping.stdout)
        rig.check(result["count"] == 300 and result["lost"] == 0,
                  f"{tag}: 300 round trips, none lost")
        code = echo.wait(10)
        rig.check(code == 0, f"{tag}: the ping's last message stopped the echo (exit {code})")
        rig.check(ping.stderr == "" and echo.err() == "",
                  f"{tag}: nothing on stderr (ping: {ping.stderr!r}, echo: {echo.err()!r})")
        # A signal (Ctrl-C, a launcher's SIGTERM): the echo ends, at whatever point it is, without
        # a word (poll: the loop sees the flag, exit 0; block: the signal's default action).
        echo = rig.Process(work, "echo-term-" + tag, [PINGPONG, "echo", rig.URL, wait, ports])
        echo.proc.send_signal(signal.SIGTERM)
        code = echo.wait(10)
        rig.check(code in (0, -signal.SIGTERM), f"{tag}: SIGTERM ended the echo (exit {code})")
        rig.check(echo.err() == "", f"{tag}: nothing on stderr after SIGTERM ({echo.err()!r})")
print("PASS")
