# SPDX-License-Identifier: Apache-2.0
"""A domain's fixed DDS ports against the kernel's ephemeral ports.

In a network namespace of its own (a port space and port settings of its
own, nothing of the machine's touched), with an ephemeral range of 20 ports
around the test domain's discovery port: unreserved, the kernel hands that
port out to a plain socket, and Cyclone DDS then cannot start on the domain
(the launcher's check says which port, which domain and what to do); after
`deploy/dds-ports.py reserve` the kernel hands out every other port of the
range but never the domain's two fixed ones, and Cyclone starts."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parents[1]
sys.path.insert(0, str(SOURCE / "deploy"))
import netns  # noqa: E402  (deploy/netns.py)
from shoal_deploy import dds_ports  # noqa: E402

DDS_PORTS = SOURCE / "deploy" / "dds-ports.py"
LOOPBACK = f"file://{SOURCE / 'deploy' / 'cyclonedds-loopback.xml'}"


def hand_out(n: int) -> list[socket.socket]:
    """Up to n UDP sockets on ephemeral ports, as Cyclone's own sockets take
    them (bound without SO_REUSEADDR); stops when the kernel has none left."""
    held = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.bind(("127.0.0.1", 0))
        except OSError:
            s.close()
            break
        held.append(s)
    return held


def inside(domain: int) -> dict:
    """Runs in the new namespace; what it saw, as JSON for the test."""
    import launch  # deploy/launch.py: its Cyclone DDS start check
    subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
    discovery, data = dds_ports.fixed_ports(domain)
    Path(dds_ports.PORT_RANGE_FILE).write_text(f"{discovery - 10} {discovery + 9}\n")
    seen: dict = {"reserved_at_start": Path(dds_ports.RESERVED_PORTS_FILE).read_text().strip()}
    check = subprocess.run([sys.executable, str(DDS_PORTS), "check"], capture_output=True,
                           text=True, check=False)
    seen["check_before"] = [check.returncode, check.stdout]

    held = hand_out(30)
    seen["handed_out_before"] = sorted(s.getsockname()[1] for s in held)
    for s in held:  # keep only the socket on the discovery port
        if s.getsockname()[1] != discovery:
            s.close()
    seen["problems_before"] = launch.check_dds_config(LOOPBACK, domain)
    for s in held:
        s.close()

    r = subprocess.run([sys.executable, str(DDS_PORTS), "reserve"], capture_output=True,
                       text=True, check=False)
    seen["reserve"] = [r.returncode, r.stdout + r.stderr]
    seen["reserved_after"] = Path(dds_ports.RESERVED_PORTS_FILE).read_text().strip()
    check = subprocess.run([sys.executable, str(DDS_PORTS), "check"], capture_output=True,
                           text=True, check=False)
    seen["check_after"] = [check.returncode, check.stdout]
    held = hand_out(30)
    seen["handed_out_after"] = sorted(s.getsockname()[1] for s in held)
    for s in held[:4]:  # room for Cyclone's own two ephemeral sockets
        s.close()
    seen["problems_after"] = launch.check_dds_config(LOOPBACK, domain)
    seen["fixed"] = [discovery, data]
    return seen


class FixedPorts(unittest.TestCase):
    def setUp(self) -> None:
        reason = netns.why_unavailable()
        if reason:
            self.skipTest(reason)
        if subprocess.run(["unshare", "--help"], capture_output=True).returncode != 0:
            self.skipTest("unshare (util-linux) is not installed")
        self.domain = int(os.environ["SHOAL_TEST_DOMAIN"])

    def test_reserved_fixed_ports_are_never_handed_out_and_cyclone_starts(self) -> None:
        r = subprocess.run(["unshare", "--net", sys.executable, __file__, str(self.domain)],
                           capture_output=True, text=True, timeout=120, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        seen = json.loads(r.stdout)
        discovery, data = seen["fixed"]
        self.assertEqual(seen["reserved_at_start"], "", "a new namespace reserves nothing")
        self.assertEqual(seen["check_before"][0], 1)
        self.assertIn(f"domains {self.domain} have fixed ports", seen["check_before"][1])
        # Unreserved: the whole range is handed out, the fixed ports with it.
        self.assertEqual(seen["handed_out_before"], list(range(discovery - 10, discovery + 10)))
        self.assertEqual(len(seen["problems_before"]), 1, seen["problems_before"])
        problem = seen["problems_before"][0]
        self.assertIn(f"failed to bind to ANY:{discovery}: address in use", problem)
        self.assertIn(f"port {discovery} is domain {self.domain}'s fixed discovery port", problem)
        self.assertIn("deploy/dds-ports.py reserve", problem)
        # Reserved: every other port, never the two fixed ones.
        self.assertEqual(seen["reserve"][0], 0, seen["reserve"][1])
        self.assertIn(f"{discovery}-{data}", seen["reserved_after"].split(","))
        self.assertEqual(seen["check_after"][0], 0, seen["check_after"][1])
        self.assertEqual(seen["handed_out_after"],
                         [p for p in range(discovery - 10, discovery + 10)
                          if p not in (discovery, data)])
        self.assertEqual(seen["problems_after"], [])


if __name__ == "__main__":
    if len(sys.argv) == 2 and sys.argv[1].isdigit():
        print(json.dumps(inside(int(sys.argv[1]))))
    else:
        unittest.main()
