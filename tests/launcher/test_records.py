"""The launcher's readers of the rig's JSON files (scripts/ffrig_rig/records.py) against what the
programs write: an index.json entry the real logger adopts after a restart (its .part file: no
theta, no counts) is valid and `scripts/rig status` lists it (it used to drop the line on a
KeyError); an index that is not what its schema says is named with the path of what is wrong.
The bus is memq:// (in-process): nothing is sent anywhere."""
import json
import os
import secrets
import signal
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.environ.get("FFRIG_SOURCE_DIR", os.path.dirname(os.path.dirname(HERE)))
BUILD = os.environ.get("FFRIG_BUILD_DIR", os.path.join(SOURCE, "build"))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
from ffrig_rig import records  # noqa: E402

RIG = os.path.join(SOURCE, "scripts", "rig")


def memq_config(tmp_path, session):
    key = tmp_path / "bus.key"
    key.write_text(secrets.token_hex(32) + "\n")
    key.chmod(0o600)
    cfg = tmp_path / "rig.toml"
    cfg.write_text(f'[lcm]\nurl = "memq://"\nkey_file = "{key}"\n[logger]\ndir = "{session}"\n')
    return cfg


def restarted_logger(cfg, session):
    """Runs ffrig-logger once in `session` (which has an index and a .part file) and shuts it
    down: it enters the .part file in the index as incomplete."""
    p = subprocess.Popen([os.path.join(BUILD, "bin", "ffrig-logger"), "--config", str(cfg)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # "resuming the session ...", then "logging the rig's ... channels ...": subscribed,
        # its shutdown handlers installed.
        for line in p.stdout:
            if "logging the rig's" in line:
                break
    finally:
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    return err


@pytest.fixture
def adopted(tmp_path):
    """A session folder whose index.json's last entry is one the logger adopted."""
    session = tmp_path / "session"
    session.mkdir()
    cfg = memq_config(tmp_path, session)
    (session / "index.json").write_text(json.dumps({"dir": str(session), "config": str(cfg),
                                                    "tasks": []}))
    (session / "task_0002.lcmlog.part").write_bytes(b"cut off")
    err = restarted_logger(cfg, session)
    assert "task_0002.lcmlog.part: the logger stopped during the task" in err
    return session, cfg


def test_adopted_entry_is_valid_and_has_no_theta(adopted):
    session, _ = adopted
    index = records.load_in(str(session), "index")  # raises if the logger's entry is not valid
    t = index["tasks"][-1]
    assert t["task"] == 2 and t["file"] == "task_0002.lcmlog.part"
    assert "theta" not in t and "samples" not in t and t["status"] == "no task end"


def test_rig_status_lists_an_entry_without_theta(adopted, tmp_path):
    session, cfg = adopted
    state = tmp_path / "state"
    state.mkdir()
    (state / "host.json").write_text(json.dumps({
        "bus": {"name": "host", "hosts": False, "host_bus": True}, "session": str(session),
        "config": str(cfg), "pids": {}}))
    env = dict(os.environ, FFRIG_STATE_DIR=str(state), FFRIG_BUILD_DIR=BUILD)
    p = subprocess.run([RIG, "status", "--host-bus", "--wait", "0.1"], capture_output=True,
                       text=True, env=env, timeout=60)
    lines = p.stdout.splitlines()
    assert ("  last logged task 2: task_0002.lcmlog.part, no task start logged (the logger "
            "stopped during the task), unusable: the logger stopped during the task") in lines, \
        p.stdout + p.stderr


def test_an_invalid_index_is_named_by_path(adopted):
    session, _ = adopted
    with open(session / "index.json") as f:
        index = json.load(f)
    index["tasks"][0]["samples"] = 6000  # a count without theta: neither shape of an entry
    index["tasks"][0]["usable"] = "no"
    found = records.problems("index", index)
    assert any(p.startswith("tasks/0/usable: ") for p in found), found
    assert any(p.startswith("tasks/0: ") and "theta" in p for p in found), found
    with pytest.raises(records.RecordError, match=r"index\.json.*tasks/0"):
        records.check("index", index, str(session / "index.json"))


def test_status_constants_are_task_end_t_s():
    """records.py's STATUS_* are lcmtypes/task_end_t.lcm's, value for value (the one place the
    numbers are written; the schemas' enums use them too)."""
    import re
    with open(os.path.join(SOURCE, "lcmtypes", "task_end_t.lcm")) as f:
        lcm = dict(re.findall(r"const int8_t (STATUS_\w+) = (-?\d+);", f.read()))
    assert lcm and {k: int(v) for k, v in lcm.items()} == {
        k: getattr(records, k) for k in lcm}
    for kind in ("controller", "session"):
        with open(records.schema_path(kind)) as f:
            enum = json.load(f)["$defs"]["task"]["properties"]["status"]["enum"]
        assert {s for s in enum if s is not None} <= {int(v) for v in lcm.values()}, kind
