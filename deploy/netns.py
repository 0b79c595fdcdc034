# SPDX-License-Identifier: Apache-2.0
"""Emulated hosts: one Linux network namespace per process, joined by a bridge.

The launcher's --netns mode uses this to run every shoal process on a "host"
of its own, as on a swarm of vehicle computers: each host namespace has only
lo and eth0 (10.77.0.x/24), and the hosts meet on a bridge that lives in a
namespace of its own (shoal-<tag>-net), so nothing is added to the machine's
own network: no interface, no address, no route. Per-link packet loss is an
nftables rule on the bridge (bridge family, forward hook), the only place all
traffic between two hosts passes. Needs root (CAP_NET_ADMIN) and iproute2;
loss needs nftables.

    with Hosts(["plant", "drone-1", ...], tag="ab12") as hosts:
        argv = hosts.wrap("drone-1", ["shoal-drone", ...])

Leaving the block deletes every namespace it made (and with them the veths,
the bridge and the rules), also after an error; `remove_stale(tag)` clears
what a killed runner left behind.
"""

from __future__ import annotations

import ipaddress
import os
import re
import shutil
import subprocess
from dataclasses import dataclass

SUBNET = ipaddress.ip_network("10.77.0.0/24")
NETNS_DIR = "/run/netns"
HOST_NAME = re.compile(r"^[a-z][a-z0-9-]{0,30}$")


class NetnsError(Exception):
    """Namespaces could not be made or a request was malformed."""


@dataclass(frozen=True)
class Link:
    """Loss between two hosts, in both directions (percent of packets)."""
    a: str
    b: str
    percent: float


def parse_link_loss(spec: str) -> Link:
    """'plant,drone-2=20' -> Link('plant', 'drone-2', 20.0)."""
    m = re.fullmatch(r"([a-z0-9-]+),([a-z0-9-]+)=([0-9.]+)", spec)
    if not m:
        raise NetnsError(f"--link-loss {spec!r}: expected HOST,HOST=PERCENT, "
                         f"e.g. plant,drone-2=20")
    pct = float(m.group(3))
    if not 0.0 <= pct <= 100.0:
        raise NetnsError(f"--link-loss {spec!r}: {pct} % is not within 0-100")
    if m.group(1) == m.group(2):
        raise NetnsError(f"--link-loss {spec!r}: a link joins two different hosts")
    return Link(m.group(1), m.group(2), pct)


def why_unavailable() -> str | None:
    """None when namespaces can be made here, else the reason."""
    if shutil.which("ip") is None:
        return "iproute2 (ip) is not installed"
    if os.geteuid() != 0:
        return "network namespaces need root (CAP_NET_ADMIN)"
    return None


def _run(argv: list[str]) -> None:
    r = subprocess.run(argv, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise NetnsError(f"{' '.join(argv)}: {r.stderr.strip() or f'exit status {r.returncode}'}")


def namespaces_of(tag: str) -> list[str]:
    prefix = f"shoal-{tag}-"
    try:
        return sorted(n for n in os.listdir(NETNS_DIR) if n.startswith(prefix))
    except FileNotFoundError:
        return []


def remove_stale(tag: str) -> list[str]:
    """Deletes every namespace of this tag; returns their names."""
    gone = namespaces_of(tag)
    for ns in gone:
        subprocess.run(["ip", "netns", "del", ns], capture_output=True, check=False)
    return gone


class Hosts:
    def __init__(self, names: list[str], tag: str, loss_percent: float = 0.0,
                 links: list[Link] = ()):
        if not re.fullmatch(r"[a-z0-9]{1,8}", tag):
            raise NetnsError(f"namespace tag {tag!r}: 1-8 lowercase letters or digits")
        if len(names) + 1 >= SUBNET.num_addresses - 1:
            raise NetnsError(f"{len(names)} hosts do not fit in {SUBNET}")
        for n in names:
            if not HOST_NAME.match(n):
                raise NetnsError(f"host name {n!r}: lowercase letters, digits and '-'")
        if len(set(names)) != len(names):
            raise NetnsError("host names must be unique")
        for link in links:
            for end in (link.a, link.b):
                if end not in names:
                    raise NetnsError(f"--link-loss names host {end!r}, which is not in this run "
                                     f"(hosts: {', '.join(names)})")
        if not 0.0 <= loss_percent <= 100.0:
            raise NetnsError(f"loss {loss_percent} %: must be within 0-100")
        if (loss_percent > 0 or links) and shutil.which("nft") is None:
            raise NetnsError("packet loss needs nftables (nft), which is not installed")
        self.tag = tag
        self.names = list(names)
        self.loss_percent = loss_percent
        self.links = list(links)
        hosts = list(SUBNET.hosts())
        # .1 is left free (a gateway, were there one); hosts from .2 on.
        self.address = {n: str(hosts[k + 1]) for k, n in enumerate(self.names)}
        self.port = {n: f"p{k}" for k, n in enumerate(self.names)}

    # -- names -----------------------------------------------------------------
    @property
    def bridge_ns(self) -> str:
        return f"shoal-{self.tag}-net"

    def ns(self, host: str) -> str:
        return f"shoal-{self.tag}-{host}"

    def wrap(self, host: str, argv: list[str]) -> list[str]:
        """argv run inside the host's namespace."""
        return ["ip", "netns", "exec", self.ns(host), *argv]

    # -- lifecycle -------------------------------------------------------------
    def __enter__(self) -> "Hosts":
        stale = namespaces_of(self.tag)
        if stale:
            raise NetnsError(f"namespaces of tag {self.tag} exist already: {', '.join(stale)}")
        try:
            self._create()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        remove_stale(self.tag)

    def _create(self) -> None:
        br = self.bridge_ns
        _run(["ip", "netns", "add", br])
        _run(["ip", "-n", br, "link", "set", "lo", "up"])
        # No IGMP snooping: with no querier on the segment it would in time
        # stop forwarding the SPDP multicast that discovery needs.
        _run(["ip", "-n", br, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0"])
        _run(["ip", "-n", br, "link", "set", "br0", "up"])
        for host in self.names:
            ns, port = self.ns(host), self.port[host]
            _run(["ip", "netns", "add", ns])
            _run(["ip", "-n", ns, "link", "set", "lo", "up"])
            # The pair is made inside the bridge namespace and one end moved:
            # the machine's own namespace never sees either.
            _run(["ip", "-n", br, "link", "add", port, "type", "veth", "peer", "name", "eth0",
                  "netns", ns])
            _run(["ip", "-n", br, "link", "set", port, "master", "br0", "up"])
            _run(["ip", "-n", ns, "addr", "add", f"{self.address[host]}/{SUBNET.prefixlen}",
                  "dev", "eth0"])
            _run(["ip", "-n", ns, "link", "set", "eth0", "up", "multicast", "on"])
            # SPDP multicast (239.255.0.1) leaves through eth0.
            _run(["ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0"])
        if self.loss_percent > 0 or self.links:
            self._impair()

    def _impair(self) -> None:
        rules = []
        for link in self.links:
            pa, pb = self.port[link.a], self.port[link.b]
            for i, o in ((pa, pb), (pb, pa)):
                rules.append(f'iifname "{i}" oifname "{o}" '
                             f"numgen random mod 1000 < {round(link.percent * 10)} counter drop")
        if self.loss_percent > 0:
            rules.append(f"numgen random mod 1000 < {round(self.loss_percent * 10)} counter drop")
        text = ("table bridge shoal {\n  chain forward {\n"
                "    type filter hook forward priority 0; policy accept;\n"
                + "".join(f"    {r}\n" for r in rules) + "  }\n}\n")
        r = subprocess.run(["ip", "netns", "exec", self.bridge_ns, "nft", "-f", "-"], input=text,
                           capture_output=True, text=True, check=False)
        if r.returncode != 0:
            raise NetnsError(f"nftables rules on the bridge: {r.stderr.strip()}")

    def dropped(self) -> int | None:
        """Packets the loss rules dropped so far (None without rules)."""
        if not (self.loss_percent > 0 or self.links):
            return None
        r = subprocess.run(["ip", "netns", "exec", self.bridge_ns, "nft", "list", "table",
                            "bridge", "shoal"], capture_output=True, text=True, check=False)
        if r.returncode != 0:
            return None
        return sum(int(n) for n in re.findall(r"counter packets (\d+)", r.stdout))

    # -- DDS -------------------------------------------------------------------
    def unicast_config(self) -> str:
        """Cyclone DDS XML for discovery without multicast: every host is a peer."""
        peers = "".join(f'<Peer address="{self.address[n]}"/>' for n in self.names)
        return ('<?xml version="1.0" encoding="UTF-8"?>\n'
                "<!-- Written by the launcher: unicast-only discovery between the run's "
                "emulated hosts. -->\n"
                '<CycloneDDS xmlns="https://cdds.io/config"><Domain id="any">'
                "<General><Interfaces><NetworkInterface name=\"eth0\"/></Interfaces>"
                "<AllowMulticast>false</AllowMulticast></General>"
                "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
                f"<Peers>{peers}</Peers></Discovery>"
                '<Internal><SocketReceiveBufferSize max="4MiB"/><NackDelay>10ms</NackDelay>'
                "</Internal></Domain></CycloneDDS>\n")
