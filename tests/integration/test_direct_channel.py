"""rig/direct_channel.cpp on a real udpm bus in this test's own network namespace
(direct_channel_probe.cpp): a per-sample channel read straight from its socket hands over
exactly the genuine messages of its channel, in order (u(1), u(6)), and drops what LCM's
receiver would not deliver to it: another channel on the port (LCM_SELF_TEST), an LC03 fragment,
a datagram without a channel name, a payload over the channel's bound (the kernel filter drops it
before it is read, else the length check does). The rig's loop tests (lockstep and realtime, one
axis and six) run every u and y through it; this holds the edge cases."""
import json
import os

import rig

r = rig.run([os.path.join(rig.TEST_BIN, "direct_channel_probe"), rig.URL], timeout=30)
rig.check(r.returncode == 0, f"direct_channel_probe ran ({r.stderr.strip()})")
got = json.loads(r.stdout)
rig.check(got["handled_k"] == [1, 6], f"handled exactly u(1) and u(6), in order: {got}")
# LCM_SELF_TEST, the fragment and the nameless datagram are read and dropped; the long u is
# dropped too, by the kernel's bound filter (never read) or, without it, by the length check.
rig.check(got["dropped"] in (3, 4), f"{got['dropped']} datagrams read and dropped (3 or 4)")
print("PASS")
