# SPDX-License-Identifier: Apache-2.0
"""The RTPS ports of a DDS domain and the kernel's ephemeral port range.

Cyclone DDS binds two fixed UDP ports per domain on every host, the
discovery and the data multicast ports (RTPS defaults: 7400 + 250 * domain
and one above). Its other sockets take ports the kernel hands out from the
ephemeral range (net.ipv4.ip_local_port_range, 32768-60999 on Linux). For
domains 102-214 the fixed ports lie inside that range: when any process's
ephemeral socket happens to hold one, the next participant on that domain
fails to start ("failed to bind to ANY:<port>: address in use"). Listing the
fixed ports in net.ipv4.ip_local_reserved_ports keeps the kernel from handing
them out. These functions are pure; deploy/dds-ports.py applies them.
"""

from __future__ import annotations

import re

from .constants import MAX_DOMAIN

PORT_BASE = 7400    # PB of the RTPS specification's port mapping
DOMAIN_GAIN = 250   # DG
DISCOVERY_MULTICAST_OFFSET = 0  # d0
DATA_MULTICAST_OFFSET = 1       # d2

PORT_RANGE_FILE = "/proc/sys/net/ipv4/ip_local_port_range"
RESERVED_PORTS_FILE = "/proc/sys/net/ipv4/ip_local_reserved_ports"
SYSCTL_CONF = "/etc/sysctl.d/60-shoal-dds-ports.conf"

Ranges = list[tuple[int, int]]


class PortsError(ValueError):
    """A port list or range the kernel would not have written."""


def fixed_ports(domain: int) -> tuple[int, int]:
    """The discovery and data multicast ports of a domain."""
    if not 0 <= domain <= MAX_DOMAIN:
        raise PortsError(f"domain {domain}: must be within 0-{MAX_DOMAIN}")
    base = PORT_BASE + DOMAIN_GAIN * domain
    return base + DISCOVERY_MULTICAST_OFFSET, base + DATA_MULTICAST_OFFSET


def parse_port_range(text: str) -> tuple[int, int]:
    """ip_local_port_range: two numbers, low and high."""
    parts = text.split()
    if len(parts) != 2 or not all(p.isdigit() for p in parts):
        raise PortsError(f"port range {text.strip()!r}: expected two numbers")
    lo, hi = int(parts[0]), int(parts[1])
    if not 1 <= lo <= hi <= 65535:
        raise PortsError(f"port range {lo}-{hi}: not within 1-65535, low first")
    return lo, hi


def parse_port_list(text: str) -> Ranges:
    """ip_local_reserved_ports ("8080,9000-9005"; empty for none), merged."""
    ranges: Ranges = []
    for item in filter(None, (t.strip() for t in text.strip().split(","))):
        lo_s, dash, hi_s = item.partition("-")
        if not lo_s.isdigit() or (dash and not hi_s.isdigit()):
            raise PortsError(f"reserved ports: {item!r} is not a port or a range")
        lo, hi = int(lo_s), int(hi_s or lo_s)
        if not 1 <= lo <= hi <= 65535:
            raise PortsError(f"reserved ports: {item!r} is not within 1-65535, low first")
        ranges.append((lo, hi))
    return merge(ranges)


def merge(ranges: Ranges) -> Ranges:
    """Sorted, with overlapping and adjacent ranges joined."""
    out: Ranges = []
    for lo, hi in sorted(ranges):
        if out and lo <= out[-1][1] + 1:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def format_port_list(ranges: Ranges) -> str:
    return ",".join(f"{lo}" if lo == hi else f"{lo}-{hi}" for lo, hi in merge(ranges))


def covered(port: int, ranges: Ranges) -> bool:
    return any(lo <= port <= hi for lo, hi in ranges)


def exposed_domains(ephemeral: tuple[int, int], reserved: Ranges) -> list[int]:
    """Domains with a fixed port the kernel may hand out as an ephemeral one."""
    lo, hi = ephemeral
    return [d for d in range(MAX_DOMAIN + 1)
            if any(lo <= p <= hi and not covered(p, reserved) for p in fixed_ports(d))]


def reservation(ephemeral: tuple[int, int], reserved: Ranges) -> Ranges:
    """The reserved list with every domain's fixed ports that lie in the
    ephemeral range added (what was reserved before stays)."""
    lo, hi = ephemeral
    ports = [(p, p) for d in range(MAX_DOMAIN + 1) for p in fixed_ports(d) if lo <= p <= hi]
    return merge([*reserved, *ports])


def describe_domains(domains: list[int]) -> str:
    """'102-214' or '5, 102-110': runs of consecutive ids."""
    runs: Ranges = merge([(d, d) for d in domains])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs)


def domain_of_port(port: int) -> tuple[int, str] | None:
    """The domain and role of a fixed port, or None for any other port."""
    d, offset = divmod(port - PORT_BASE, DOMAIN_GAIN)
    if port < PORT_BASE or d > MAX_DOMAIN:
        return None
    if offset == DISCOVERY_MULTICAST_OFFSET:
        return d, "discovery"
    if offset == DATA_MULTICAST_OFFSET:
        return d, "data multicast"
    return None


def bind_failure_hint(message: str) -> str | None:
    """What to do about Cyclone's "failed to bind to ANY:<port>: address in
    use" for a domain's fixed port, or None for any other message."""
    m = re.search(r"failed to bind to \S*?:(\d+): address in use", message)
    if not m:
        return None
    port = int(m.group(1))
    owner = domain_of_port(port)
    if owner is None:
        return None
    domain, role = owner
    return (f"port {port} is domain {domain}'s fixed {role} port and another socket holds it, "
            f"most likely one the kernel handed out as an ephemeral port: "
            f"`deploy/dds-ports.py reserve` (as root) keeps every domain's fixed ports out of "
            f"the ephemeral range, or pick a domain within 0-101")
