"""The module as `cmake --install` installs it (components runtime and python, i.e. the Debian
packages ffrig and python3-ffrig, into a DESTDIR with prefix /usr): importable from
PREFIX/lib/python3/dist-packages by a user who has
nothing of the checkout set, it finds the installed share/ffrig/paper.toml relative to itself,
and no source or build path is compiled into it."""
import glob
import json
import os
import subprocess
import sys

import pytest

BUILD = os.environ.get("FFRIG_BUILD_DIR", "")
SOURCE = os.path.realpath(os.environ.get("FFRIG_SOURCE_DIR", "."))

CHECK = r"""
import json, sys
import ffrig
c = ffrig.Config.load()
r = ffrig.Session(c).run(2)
print(json.dumps({"file": ffrig.__file__, "data_dir": ffrig.data_dir(),
                  "source": c.source, "theta": r["final_theta"].tolist()}))
"""


def test_installed_module_imports_and_runs(tmp_path):
    if not BUILD:
        pytest.fail("FFRIG_BUILD_DIR is not set")
    dest = tmp_path / "dest"
    env = dict(os.environ, DESTDIR=str(dest))
    for component in ("runtime", "python"):
        p = subprocess.run(["cmake", "--install", BUILD, "--prefix", "/usr", "--component",
                            component], env=env, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
    site = dest / "usr" / "lib" / "python3" / "dist-packages"
    modules = glob.glob(str(site / "ffrig*.so"))
    assert len(modules) == 1, f"one module in {site}: {modules}"
    data = open(modules[0], "rb").read()
    assert SOURCE.encode() not in data and os.path.realpath(BUILD).encode() not in data

    user = {k: v for k, v in os.environ.items()
            if not k.startswith("FFRIG_") and k not in ("PYTHONPATH", "MPLBACKEND")}
    user["PYTHONPATH"] = str(site)
    work = tmp_path / "work"
    work.mkdir()
    p = subprocess.run([sys.executable, "-c", CHECK], cwd=work, env=user, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout)
    assert got["file"] == modules[0]
    assert os.path.realpath(got["data_dir"]) == os.path.realpath(dest / "usr" / "share" / "ffrig")
    assert got["source"].endswith("/usr/share/ffrig/paper.toml")
    # The installed module's session is the build tree's, bit for bit.
    import ffrig
    here = ffrig.Session(ffrig.Config.load()).run(2)["final_theta"].tolist()
    assert [x.hex() for x in got["theta"]] == [x.hex() for x in here]
