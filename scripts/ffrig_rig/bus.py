"""The rig's bus: where its processes run and how tools join them."""
import os
import re
import shutil
import signal
import time

from .errors import RigError, run, say, sudo
from .layout import PROCESSES

GROUP = "239.255.76.67:7667"
SUBNET = "10.199.77"  # multi-host addresses, only inside the namespaces the rig creates


def may_be_root():
    """True if this user is root, or may run commands as root with sudo without a password."""
    if os.geteuid() == 0:
        return True
    if shutil.which("sudo") is None:
        return False
    return run(["sudo", "-n", "true"], check=False).returncode == 0


class Bus:
    """Where the rig's processes run and how tools join them.

    single host (default): one namespace NAME with lo up, multicast on, 224.0.0.0/4 via lo; ttl=0.
    --hosts: namespaces NAME-plant, -controller, -logger, -tuner and NAME-lab (the tools: status,
      spy, replay), each with eth0 on a veth pair into bridge br0 in namespace NAME-net;
      224.0.0.0/4 via eth0; ttl=1.
    --host-bus: the host's network (ttl=0)."""

    def __init__(self, name, hosts=False, host_bus=False):
        if host_bus and hosts:
            raise RigError("--hosts and --host-bus exclude each other")
        if not re.fullmatch(r"[A-Za-z0-9_.-]{1,40}", name):
            raise RigError(f"--netns {name!r}: use letters, digits, '-', '_' or '.' (at most 40)")
        self.name, self.hosts, self.host_bus = name, hosts, host_bus
        self.added_host_route = False
        # --hosts on a multi-axis stage: a host of its own for each axis's controller
        # ("controller-x", ...), set before create() (multi_axis.py).
        self.extra_hosts = []
        ttl = 1 if hosts else 0
        self.url = f"udpm://{GROUP}?ttl={ttl}"

    def to_state(self):
        return {"name": self.name, "hosts": self.hosts, "host_bus": self.host_bus,
                "added_host_route": self.added_host_route, "extra_hosts": self.extra_hosts}

    @staticmethod
    def from_state(s):
        b = Bus(s["name"], s["hosts"], s["host_bus"])
        b.added_host_route = s.get("added_host_route", False)
        b.extra_hosts = s.get("extra_hosts", [])
        return b

    def has_host_route(self):
        return run(["ip", "route", "get", GROUP.split(":")[0]], check=False).returncode == 0

    def check_privileges(self, command):
        """Before anything starts: RigError in one line if this bus needs root and this user has
        neither root nor sudo (a Python traceback from a missing sudo is no answer)."""
        if may_be_root():
            return
        if not self.host_bus:
            raise RigError(
                f"the rig's private network namespace needs root or sudo, and this user has "
                f"neither; `scripts/rig {command} --host-bus` runs it on this host's loopback "
                f"multicast instead (ttl=0: nothing leaves the machine, but every program on "
                f"this host can see and send the rig's traffic)")
        if not self.has_host_route():
            raise RigError(
                "--host-bus: this host has no route for multicast and adding it (`ip route add "
                "224.0.0.0/4 dev lo`) needs root or sudo, which this user has not; ask an "
                "administrator to add it")

    def host_of(self, process):
        if self.host_bus:
            return None
        return f"{self.name}-{process}" if self.hosts else self.name

    def namespaces(self):
        if self.host_bus:
            return []
        if self.hosts:
            return [f"{self.name}-{h}" for h in self.host_names() + ["net"]]
        return [self.name]

    def host_names(self):
        """--hosts: every host on the bridge (the processes', the extra ones, the lab's)."""
        return PROCESSES + self.extra_hosts + ["lab"]

    def prefix(self, process):
        """Command prefix that runs a program on `process`'s host (as the calling user)."""
        ns = self.host_of(process)
        if ns is None:
            return []
        cmd = sudo() + ["ip", "netns", "exec", ns]
        if os.geteuid() != 0:
            cmd += ["setpriv", f"--reuid={os.getuid()}", f"--regid={os.getgid()}", "--init-groups"]
        return cmd

    def exists(self):
        if self.host_bus:
            return False
        listed = run(["ip", "netns", "list"], check=False).stdout.split()
        return any(ns in listed for ns in self.namespaces())

    def create(self):
        if self.host_bus:
            return self.ensure_host_route()
        if self.exists():
            pids = self.pids()
            if pids:
                raise RigError(f"network namespace {self.namespaces()[0]} is in use (pids "
                               f"{' '.join(pids)}): `scripts/rig down --netns {self.name}`, or "
                               f"pick another --netns")
            self.destroy()
        ip = sudo() + ["ip"]
        try:
            for ns in self.namespaces():
                run(ip + ["netns", "add", ns])
                run(ip + ["-n", ns, "link", "set", "lo", "up"])
            if not self.hosts:
                run(ip + ["-n", self.name, "link", "set", "lo", "multicast", "on"])
                run(ip + ["-n", self.name, "route", "add", "224.0.0.0/4", "dev", "lo"])
                return
            net = f"{self.name}-net"
            run(ip + ["-n", net, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0"])
            run(ip + ["-n", net, "link", "set", "br0", "up"])
            for i, h in enumerate(self.host_names()):
                # A link's name has at most 15 characters: the extra hosts' ports by number.
                port = f"p-{h}" if h in PROCESSES + ["lab"] else f"p-x{i}"
                ns = f"{self.name}-{h}"
                run(ip + ["-n", net, "link", "add", port, "type", "veth", "peer", "name", "eth0",
                          "netns", ns])
                run(ip + ["-n", net, "link", "set", port, "master", "br0", "up"])
                run(ip + ["-n", ns, "addr", "add", f"{SUBNET}.{i + 1}/24", "dev", "eth0"])
                run(ip + ["-n", ns, "link", "set", "eth0", "multicast", "on", "up"])
                run(ip + ["-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0"])
        except BaseException:
            self.destroy()
            raise

    def ensure_host_route(self):
        if self.has_host_route():
            return
        say("rig: the host has no route for multicast; adding 224.0.0.0/4 dev lo (--host-bus)")
        run(sudo() + ["ip", "route", "add", "224.0.0.0/4", "dev", "lo"])
        self.added_host_route = True

    def pids(self):
        out = []
        for ns in self.namespaces():
            out += run(sudo() + ["ip", "netns", "pids", ns], check=False).stdout.split()
        return out

    def destroy(self):
        """Ends whatever still runs in the namespaces and deletes them (and their links)."""
        if self.host_bus:
            if self.added_host_route:
                run(sudo() + ["ip", "route", "del", "224.0.0.0/4", "dev", "lo"], check=False)
                self.added_host_route = False
            return
        for sig in (signal.SIGTERM, signal.SIGKILL):
            pids = self.pids()
            if not pids:
                break
            run(sudo() + ["kill", f"-{sig.name[3:]}"] + pids, check=False)
            deadline = time.monotonic() + 3
            while self.pids() and time.monotonic() < deadline:
                time.sleep(0.05)
        listed = run(["ip", "netns", "list"], check=False).stdout.split()
        for ns in self.namespaces():
            if ns in listed:
                run(sudo() + ["ip", "netns", "del", ns], check=False)

    def where(self):
        """Where the processes run, in words for the launcher's first line."""
        if self.host_bus:
            return "the host's network"
        if self.hosts:
            return (f"{len(PROCESSES) + len(self.extra_hosts)} hosts (namespaces {self.name}-*) "
                    "on a bridge")
        return f"network namespace {self.name}"
