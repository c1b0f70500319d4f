"""Shared fixtures of the Python module's tests: the build tree's programs and a small config
(the paper's setup with fewer tasks), written to a file the programs read."""
import os
import subprocess

import pytest

import ffrig

BIN = os.environ.get("FFRIG_BIN", "")
TEST_BIN = os.environ.get("FFRIG_TEST_BIN", "")
SOURCE = os.environ.get("FFRIG_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def program(name):
    path = os.path.join(BIN, name)
    if not os.access(path, os.X_OK):
        pytest.fail(f"{path} is not built (FFRIG_BIN={BIN!r})")
    return path


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, **kw)
    assert p.returncode == 0, f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout}\n{p.stderr}"
    return p.stdout


@pytest.fixture(scope="session")
def config():
    return ffrig.Config.load().updated({"rig": {"tasks": 4}})


@pytest.fixture(scope="session")
def config_file(config, tmp_path_factory):
    path = tmp_path_factory.mktemp("config") / "rig.toml"
    path.write_text(config.toml)
    return str(path)
