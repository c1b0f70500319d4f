"""Network faults for the integration tests, with nftables inside the test's own network
namespace (in_netns.sh): a table with one chain and one rule that drops, or duplicates, the
packets it matches, and the count of packets the rule matched."""
import subprocess

import rig


def nft(*args):
    r = subprocess.run(["nft", *args], capture_output=True, text=True)
    rig.check(r.returncode == 0, f"nft {' '.join(args)}: {r.stderr.strip()}")


def add_rule(table, rule, family="ip", hook="prerouting"):
    """Table `table` (of `family`) with a filter chain on `hook` holding `rule` (nft words, e.g.
    "ip daddr 224.0.0.0/4 counter drop".split())."""
    nft("add", "table", family, table)
    nft("add", "chain", family, table, "c", f"{{ type filter hook {hook} priority 0; }}")
    nft("add", "rule", family, table, "c", *rule)


def random_share(percent, modulus=10000):
    """The nft words matching `percent` % of the packets, at random."""
    return ["numgen", "random", "mod", str(modulus), "<", str(round(percent * modulus / 100))]


def delete(table, family="ip"):
    nft("delete", "table", family, table)


def matched_packets(table, family="ip"):
    """Packets counted by the rule of `table` (0 if it counted none or does not exist)."""
    r = subprocess.run(["nft", "list", "table", family, table], capture_output=True, text=True)
    for word in r.stdout.split("packets")[1:]:
        return int(word.split()[0])
    return 0
