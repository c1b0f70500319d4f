"""ffrig-sweep against a lab's cluster: the Dask scheduler and two workers each in a network
namespace of its own (hosts on a bridge, as scripts/rig --hosts sets them up: veth pairs into
br0 in a namespace of their own, a private subnet, nothing routed out), ffrig-sweep --scheduler
from a fourth; the table equals a local cluster's, and both workers ran cells.
Needs root (ip netns); every namespace it makes is deleted at the end."""
import json
import os
import subprocess

import pytest

from conftest import program
from test_sweep import table

NAME = f"ffsw{os.getpid()}"
SUBNET = "10.199.78"   # only inside the namespaces made here
HOSTS = ["sched", "w1", "w2", "lab"]
PORT = 8786
GRID = ["--grid", "noise.lambda=1e-8,2.5e-8,5e-8,1e-7", "--realizations", "6", "--tasks", "3",
        "--set", "rig.samples=2000", "--no-plots"]


def ip(*args):
    subprocess.run(["ip"] + list(args), check=True, capture_output=True, text=True)


def ns(host):
    return f"{NAME}-{host}"


def address(host):
    return f"{SUBNET}.{HOSTS.index(host) + 1}"


@pytest.fixture
def hosts():
    if os.geteuid() != 0:
        pytest.skip("ip netns needs root")
    made = []
    try:
        net = ns("net")
        ip("netns", "add", net)
        made.append(net)
        ip("-n", net, "link", "set", "lo", "up")
        ip("-n", net, "link", "add", "br0", "type", "bridge")
        ip("-n", net, "link", "set", "br0", "up")
        for h in HOSTS:
            ip("netns", "add", ns(h))
            made.append(ns(h))
            ip("-n", ns(h), "link", "set", "lo", "up")
            ip("-n", net, "link", "add", f"p-{h}", "type", "veth", "peer", "name", "eth0",
               "netns", ns(h))
            ip("-n", net, "link", "set", f"p-{h}", "master", "br0", "up")
            ip("-n", ns(h), "addr", "add", f"{address(h)}/24", "dev", "eth0")
            ip("-n", ns(h), "link", "set", "eth0", "up")
        yield
    finally:
        for n in made:
            subprocess.run(["ip", "netns", "pids", n], capture_output=True)
            subprocess.run(["ip", "netns", "del", n], capture_output=True)


def start(host, *cmd):
    return subprocess.Popen(["ip", "netns", "exec", ns(host)] + list(cmd),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def test_scheduler_and_workers_on_hosts_of_their_own(hosts, tmp_path):
    py = "/usr/bin/python3"
    procs = [start("sched", py, "-m", "distributed.cli.dask_scheduler", "--host",
                   address("sched"), "--port", str(PORT), "--no-dashboard")]
    url = f"tcp://{address('sched')}:{PORT}"
    try:
        for w in ("w1", "w2"):
            procs.append(start(w, py, "-m", "distributed.cli.dask_worker", url, "--host",
                               address(w), "--nthreads", "1", "--nworkers", "1",
                               "--no-dashboard", "--memory-limit", "0", "--name", w,
                               "--death-timeout", "120"))
        lab = subprocess.run(["ip", "netns", "exec", ns("lab"), program("ffrig-sweep"),
                              "--out", str(tmp_path / "lab"), "--scheduler", url,
                              "--wait-workers", "2", "--timeout", "120"] + GRID,
                             capture_output=True, text=True, timeout=600)
        assert lab.returncode == 0, lab.stdout + lab.stderr
        assert f"running on scheduler {url}: 2 workers" in lab.stdout
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    ran_on = set()
    cells = tmp_path / "lab" / "cells"
    for c in os.listdir(cells):
        with open(cells / c / "sweep_cell.json") as f:
            ran_on.add(json.load(f)["worker"].split("//")[1].split(":")[0])   # tcp://HOST:PORT
    assert ran_on == {address("w1"), address("w2")}, ran_on
    local = subprocess.run(["ip", "netns", "exec", ns("lab"), program("ffrig-sweep"),
                            "--out", str(tmp_path / "local"), "--workers", "2"] + GRID,
                           capture_output=True, text=True, timeout=600)
    assert local.returncode == 0, local.stdout + local.stderr
    assert table(tmp_path / "lab") == table(tmp_path / "local")
