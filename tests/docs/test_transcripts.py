"""The docs' transcripts are what the programs print now: runs scripts/docs.sh into a folder of
its own and compares each transcript with the committed one in docs/generated/, after masking
what legitimately varies from run to run (wall times, session folders and dates, network
namespace names, temporary paths, PIDs). θ, rms, intervals and counts are deterministic in
lockstep and must match to the last digit. Also: README.md's copy of the demo transcript is
docs/generated/demo.txt.

  python3 test_transcripts.py [JOB...]     (default: every default job of scripts/docs.sh)
  python3 test_transcripts.py --readme     only the README check (fast)
"""
import difflib
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.environ.get("FFRIG_SOURCE_DIR",
                      os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
GENERATED = os.path.join(ROOT, "docs", "generated")

# (pattern, replacement), applied in order to both sides.
MASKS = [
    (re.compile(r"/tmp/[^\s:'\"]+"), "<tmp>"),
    (re.compile(re.escape(os.path.realpath(ROOT)) + r"/?"), "<root>/"),
    (re.compile(r"sessions/\d{8}-\d{6}[\w.-]*"), "sessions/<session>"),
    (re.compile(r"network namespace [\w-]+"), "network namespace <netns>"),
    (re.compile(r"\b\d{4}-\d{2}-\d{2}[ T]\d{2}:\d{2}(:\d{2})?\b"), "<date>"),
    (re.compile(r"\bpid \d+"), "pid <pid>"),
    # wall and CPU times: "13.7 s", "0.81 s Monte Carlo", "in 22 s", "(95 s;"
    (re.compile(r"\b\d+(\.\d+)? ?(s|ms)\b"), "<t> s"),
]


def masked(text):
    for pattern, replacement in MASKS:
        text = pattern.sub(replacement, text)
    return text.splitlines()


def readme_check():
    """README.md shows docs/generated/demo.txt between its markers, unchanged."""
    readme = open(os.path.join(ROOT, "README.md")).read()
    begin = ("<!-- the transcript: docs/generated/demo.txt, copied here by scripts/docs.sh -->"
             "\n```\n")
    end = "```\n<!-- end of the transcript -->"
    if begin not in readme or end not in readme:
        print("FAILED  README.md lost the markers of its demo transcript")
        return False
    a = readme.index(begin) + len(begin)
    shown = readme[a:readme.index(end, a)]
    demo = open(os.path.join(GENERATED, "demo.txt")).read()
    ok = shown == demo
    print(("ok      " if ok else "FAILED  ") +
          "README.md's demo transcript is docs/generated/demo.txt" +
          ("" if ok else " (run scripts/docs.sh demo)"))
    return ok


def main(argv):
    ok = readme_check()
    if argv == ["--readme"]:
        return 0 if ok else 1
    with tempfile.TemporaryDirectory() as out:
        env = dict(os.environ, FFRIG_NETNS=os.environ.get("FFRIG_NETNS", f"ffrig-doc{os.getpid()}"))
        p = subprocess.run([os.path.join(ROOT, "scripts", "docs.sh"), "--out", out] + argv,
                           env=env, capture_output=True, text=True, timeout=1200)
        sys.stdout.write(p.stdout)
        if p.returncode != 0:
            print(f"FAILED  scripts/docs.sh exited {p.returncode}: {p.stderr.strip()[-2000:]}")
            return 1
        produced = sorted(f for f in os.listdir(out) if f.endswith(".txt"))
        if not produced:
            print("FAILED  scripts/docs.sh wrote no transcript")
            return 1
        for name in produced:
            committed_path = os.path.join(GENERATED, name)
            now = masked(open(os.path.join(out, name)).read())
            if not os.path.exists(committed_path):
                print(f"FAILED  {name}: not in docs/generated (run scripts/docs.sh)")
                ok = False
                continue
            then = masked(open(committed_path).read())
            if now == then:
                print(f"ok      {name}: the docs show what the programs print now")
                continue
            ok = False
            print(f"FAILED  {name}: the docs' transcript differs from what the programs print "
                  f"now (masked; - docs, + now); run scripts/docs.sh and commit the result:")
            for line in list(difflib.unified_diff(then, now, "docs/generated/" + name, "now",
                                                  lineterm="", n=1))[:60]:
                print("        " + line)
    print("transcripts: " + ("all match" if ok else "some differ"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
