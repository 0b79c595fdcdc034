# SPDX-License-Identifier: Apache-2.0
"""deploy/shoal_deploy/dds_ports.py: the fixed ports of DDS domains, the
kernel's port lists, and what the launcher says about a port in use (pure;
tests/system/test_dds_ports.py reserves ports in a namespace of its own)."""

from __future__ import annotations

import sys
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy"))
from shoal_deploy import dds_ports  # noqa: E402
from shoal_deploy.dds_ports import PortsError  # noqa: E402

LINUX = (32768, 60999)


class FixedPorts(unittest.TestCase):
    def test_the_rtps_mapping(self) -> None:
        self.assertEqual(dds_ports.fixed_ports(0), (7400, 7401))
        self.assertEqual(dds_ports.fixed_ports(138), (41900, 41901))
        self.assertEqual(dds_ports.fixed_ports(232), (65400, 65401))
        for bad in (-1, 233):
            with self.assertRaisesRegex(PortsError, f"domain {bad}: must be within 0-232"):
                dds_ports.fixed_ports(bad)

    def test_a_port_names_its_domain_and_role(self) -> None:
        self.assertEqual(dds_ports.domain_of_port(41900), (138, "discovery"))
        self.assertEqual(dds_ports.domain_of_port(7401), (0, "data multicast"))
        for other in (41910, 7399, 80, 65535, 65650):
            self.assertIsNone(dds_ports.domain_of_port(other), other)


class PortLists(unittest.TestCase):
    def test_parse_merges_and_sorts(self) -> None:
        self.assertEqual(dds_ports.parse_port_list(""), [])
        self.assertEqual(dds_ports.parse_port_list("\n"), [])
        self.assertEqual(dds_ports.parse_port_list("9000-9005,8080,9006,9003-9010\n"),
                         [(8080, 8080), (9000, 9010)])

    def test_bad_lists_name_the_item(self) -> None:
        for text, item in (("80,x", "'x'"), ("90-80", "'90-80'"), ("0", "'0'"),
                           ("1-70000", "'1-70000'"), ("5-", "'5-'")):
            with self.assertRaisesRegex(PortsError, f"reserved ports: {item}"):
                dds_ports.parse_port_list(text)

    def test_ranges(self) -> None:
        self.assertEqual(dds_ports.parse_port_range("32768\t60999\n"), LINUX)
        for bad in ("32768", "a b", "600 500", "0 10", "1 2 3"):
            with self.assertRaises(PortsError):
                dds_ports.parse_port_range(bad)

    def test_format_round_trips(self) -> None:
        text = "8080,9000-9010"
        self.assertEqual(dds_ports.format_port_list(dds_ports.parse_port_list(text)), text)


class Reservation(unittest.TestCase):
    def test_linux_exposes_domains_102_to_214(self) -> None:
        exposed = dds_ports.exposed_domains(LINUX, [])
        self.assertEqual(exposed, list(range(102, 215)))
        self.assertEqual(dds_ports.describe_domains(exposed), "102-214")

    def test_the_reservation_covers_them_and_keeps_what_was_there(self) -> None:
        before = [(48270, 48279)]
        after = dds_ports.reservation(LINUX, before)
        self.assertEqual(dds_ports.exposed_domains(LINUX, after), [])
        self.assertIn((48270, 48279), after)
        self.assertIn((41900, 41901), after)
        self.assertNotIn((32650, 32651), after)  # domain 101: below the range
        self.assertEqual(sum(hi - lo + 1 for lo, hi in after), 10 + 2 * 113)
        self.assertEqual(dds_ports.reservation(LINUX, after), after, "idempotent")

    def test_a_range_that_cuts_a_domain_reserves_only_its_inside_port(self) -> None:
        self.assertEqual(dds_ports.reservation((41901, 42000), []), [(41901, 41901)])
        self.assertEqual(dds_ports.exposed_domains((41901, 42000), []), [138])


class Hint(unittest.TestCase):
    def test_a_fixed_port_in_use_gets_the_remedy(self) -> None:
        hint = dds_ports.bind_failure_hint(
            "ddsi_udp_create_conn: failed to bind to ANY:41900: address in use")
        self.assertIn("port 41900 is domain 138's fixed discovery port", hint)
        self.assertIn("deploy/dds-ports.py reserve", hint)

    def test_other_failures_get_none(self) -> None:
        self.assertIsNone(dds_ports.bind_failure_hint(
            "ddsi_udp_create_conn: failed to bind to ANY:41910: address in use"))
        self.assertIsNone(dds_ports.bind_failure_hint("no interface matches 10.0.0.9"))


if __name__ == "__main__":
    unittest.main()
