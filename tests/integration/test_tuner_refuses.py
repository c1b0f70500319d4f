"""A logged task with samples removed (or duplicated), and a truncated or garbage log file, are
refused by the tuner with a message that names the file and what is wrong; the live tuner
refuses a replay with missing samples and broadcasts nothing."""
import os
import struct

import rig

work = rig.Workdir("tuner-refuses")
config, good = rig.logged_task(work)
tuner = os.path.join(rig.BIN, "ffrig-tuner")
r = rig.run([tuner, "--config", config, "--log", good])
rig.check(r.returncode == 0, "the intact task file gives an update")
intact = rig.json_lines(r.stdout)[-1]


offsets = []


def events(path):
    data = open(path, "rb").read()
    pos, out = 0, []
    offsets.clear()
    while pos < len(data):
        _, _, _, clen, dlen = struct.unpack(">IqqII", data[pos:pos + 28])
        end = pos + 28 + clen + dlen
        out.append((data[pos + 28:pos + 28 + clen].decode(), data[pos:end],
                    data[pos + 28 + clen:end]))
        offsets.append(pos)
        pos = end
    return data, out


SAMPLE = 73  # bytes of one servo_sample_t in a block: utime, task, k, 6 doubles, late


def servo_ks(channel, payload):
    """The k of every servo sample of an FFRIG_SERVO_BLK event (hash, utime, task, n, samples)."""
    if channel != "FFRIG_SERVO_BLK":
        return []
    n = struct.unpack(">i", payload[24:28])[0]
    return [struct.unpack(">q", payload[28 + SAMPLE * i + 16:28 + SAMPLE * i + 24])[0]
            for i in range(n)]


def ranges_text(ks):
    """As the tuner names missing samples: "a..b, c"."""
    ks, parts, i = sorted(ks), [], 0
    while i < len(ks):
        j = i
        while j + 1 < len(ks) and ks[j + 1] == ks[j] + 1:
            j += 1
        parts.append(f"{ks[i]}..{ks[j]}" if j > i else f"{ks[i]}")
        i = j + 1
    return ", ".join(parts)


data, evs = events(good)


def write(name, chunks):
    path = work.file(name)
    with open(path, "wb") as f:
        f.write(b"".join(chunks))
    return path


# The logger writes the servo samples in blocks: the blocks holding k = 1000, 1099 or 2500 go.
dropped = [k for ch, raw, p in evs if {1000, 1099, 2500} & set(servo_ks(ch, p))
           for k in servo_ks(ch, p)]
rig.check(len(dropped) >= 3 and 1099 in dropped, f"the blocks to drop ({len(dropped)} samples)")
cut = write("cut.lcmlog", [raw for ch, raw, p in evs
                           if not {1000, 1099, 2500} & set(servo_ks(ch, p))])
with42 = [(raw, servo_ks(ch, p)) for ch, raw, p in evs if 42 in servo_ks(ch, p)]
rig.check(len(with42) == 1, "one block holds k = 42")
dup = write("dup.lcmlog", [raw for ch, raw, p in evs] + [with42[0][0]])


TRAILER = 64  # the authentication trailer after each payload (rig/include/ffrig/rig/auth.hpp)


def changed(raw):
    """The event with the last byte of its payload (the late field of the block's last entry,
    just before the authentication trailer) flipped: same k, other content."""
    i = len(raw) - 1 - TRAILER
    return raw[:i] + bytes([raw[i] ^ 1]) + raw[i + 1:]


conflict = write("conflict.lcmlog", [raw for ch, raw, p in evs] + [changed(with42[0][0])])
last_of_block = with42[0][1][-1]
rig.check(len(with42[0][1]) == 64, "a full block (its last entry is a sample)")
truncated = write("truncated.lcmlog", [data[:offsets[len(offsets) // 2] + 40]])  # inside an event
garbage = write("garbage.lcmlog", [os.urandom(5000)])
no_end = write("no_end.lcmlog", [raw for ch, raw, p in evs if ch != "FFRIG_TASK_END"])

cases = [
    (cut, [f"{len(dropped)} of 3000 servo samples missing", f"k = {ranges_text(dropped)}",
           "task 0"]),
    (conflict, [f"1 duplicated with other content (k = {last_of_block})"]),
    (truncated, ["truncated", f"at offset {offsets[len(offsets) // 2]} needs"]),
    (garbage, ["not an LCM log file"]),
    (no_end, ["no task end"]),
    (work.file("absent.lcmlog"), ["cannot open"]),
]
# A duplicated genuine event is a splice to the authenticated reader, and an altered one fails
# its tag; the assembler's own duplicate checks are seen without a key (--insecure).
r = rig.run([tuner, "--config", config, "--log", dup])
rig.check(r.returncode == 1 and dup in r.stderr and "fails authentication" in r.stderr and
          "replayed or spliced" in r.stderr, f"dup.lcmlog: refused as spliced ({r.stderr.strip()})")
for path, words in cases:
    insecure = ["--insecure"] if path in (dup, conflict) else []
    r = rig.run([tuner, "--config", config, "--log", path] + insecure)
    rig.check(r.returncode == 1 and r.stdout == "",
              f"{os.path.basename(path)}: refused, nothing printed as an update")
    rig.check(path in r.stderr, f"{os.path.basename(path)}: the message names the file")
    for w in words:
        rig.check(w in r.stderr,
                  f"{os.path.basename(path)}: the message says '{w}': {r.stderr.strip()}")

# Without a key, an exact copy of a sample (a network duplicate) is dropped: the same update as
# the intact file.
r_dup = rig.run([tuner, "--config", config, "--log", dup, "--insecure"])
rig.check(r_dup.returncode == 0 and
          rig.json_lines(r_dup.stdout)[-1]["theta_next"] == intact["theta_next"],
          f"an exact duplicate is dropped silently: the same update ({r_dup.stderr.strip()})")

# The live tuner on a replay with samples removed: refused with the ranges, no theta broadcast.
live = rig.start(work, "ffrig-tuner", "--config", config, "--live", "--once")
live.wait_for("live on", 5, stream="err")
p = rig.run(["lcm-logplayer", "--speed=4", cut], timeout=30)
rig.check(p.returncode == 0, "lcm-logplayer played the damaged file")
rig.check(live.wait(10) == 1, "the live tuner refused the replayed task (exit 1)")
rig.check(f"k = {ranges_text(dropped)}" in live.err(),
          "live: the refusal lists the missing ranges")
rig.check(live.out().strip() == "", "live: no update printed or broadcast")
print("PASS")
