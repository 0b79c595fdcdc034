# SPDX-License-Identifier: Apache-2.0
"""Emulated hosts: every process in a network namespace of its own, joined by
a bridge in another, through the launcher's --netns mode. DDS has to cross a
real (virtual) network: each namespace has only its own lo and eth0."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
import unittest

from shoal_system import LAUNCHER, LONG_LEASE, SCENARIOS, SOURCE, ShoalTestCase, summary

sys.path.insert(0, str(SOURCE / "deploy"))
import netns  # noqa: E402  (deploy/netns.py)

COMPLETE = SCENARIOS / "paper-complete.yaml"


class EmulatedHosts(ShoalTestCase):
    def setUp(self) -> None:
        super().setUp()
        reason = netns.why_unavailable()
        if reason:
            self.skipTest(reason)
        # A tag of this test's own; whatever happens, its namespaces go.
        self.tag = f"t{self.domain}{self._testMethodName[5:8].replace('_', 'x')}"
        netns.remove_stale(self.tag)
        self.addCleanup(netns.remove_stale, self.tag)

    def launch_ns(self, out, *args: str, timeout: float = 180) -> subprocess.CompletedProcess:
        r = self.launch(COMPLETE, out, "--netns", "--netns-tag", self.tag, *args,
                        timeout=timeout)
        self.assertEqual(netns.namespaces_of(self.tag), [], "namespaces left behind")
        return r

    def assert_same_flight_as_harness(self, run) -> None:
        self.harness(COMPLETE, self.out / "harness")
        self.assert_same_flight(run, self.out / "harness")

    def test_lockstep_across_hosts_with_multicast_discovery(self) -> None:
        r = self.launch_ns(self.out / "run", *LONG_LEASE)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(f"5 emulated hosts (network namespaces shoal-{self.tag}-*, 10.77.0.0/24), "
                      "multicast discovery", r.stderr)
        self.assertEqual(summary(self.out / "run")["result"], "ok")
        self.assert_same_flight_as_harness(self.out / "run")

    def test_lockstep_across_hosts_with_unicast_discovery(self) -> None:
        r = self.launch_ns(self.out / "run", "--discovery", "unicast", *LONG_LEASE)
        self.assertEqual(r.returncode, 0, r.stderr)
        xml = (self.out / "run" / "logs" / "cyclonedds-unicast.xml").read_text()
        self.assertIn("<AllowMulticast>false</AllowMulticast>", xml)
        self.assertIn("<ParticipantIndex>auto</ParticipantIndex>", xml)
        self.assertEqual(xml.count("<Peer address="), 5)
        self.assert_same_flight_as_harness(self.out / "run")

    def test_secure_lockstep_across_hosts_with_unicast_discovery(self) -> None:
        r = self.launch_ns(self.out / "run", "--discovery", "unicast", "--secure", *LONG_LEASE)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("with DDS Security", r.stderr)
        self.assert_same_flight_as_harness(self.out / "run")

    def test_realtime_mission_across_hosts(self) -> None:
        r = self.launch_ns(self.out / "run", "--clock", "realtime", "--rate", "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        s = summary(self.out / "run")
        self.harness(COMPLETE, self.out / "harness")
        h = summary(self.out / "harness")
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(s["clock"], "realtime")
        self.assertEqual(s["collisions"], 0)
        # Paced by the wall clock, a few commands miss their 1 ms window: the
        # outcomes match the harness's closely, not to the digit.
        self.assertIsNotNone(s["converged_time_s"])
        self.assertLess(abs(s["converged_time_s"] - h["converged_time_s"]), 2.0)
        self.assertLess(abs(s["min_obstacle_distance_m"] - h["min_obstacle_distance_m"]), 0.1)
        self.assertLess(abs(s["passage_pair_distance_m"]["min"] - 6.0), 0.05)
        self.assertLess(s["loop_latency_us"]["p50"], 2000.0)

    def test_link_loss_on_the_bridge(self) -> None:
        r = self.launch_ns(self.out / "run", "--clock", "realtime", "--rate", "5",
                           "--link-loss", "plant,drone-3=5")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("5 % loss between plant and drone-3", r.stderr)
        m = re.search(r"the bridge dropped (\d+) packets", r.stderr)
        self.assertIsNotNone(m, f"no drop count reported:\n{r.stderr}")
        self.assertGreater(int(m.group(1)), 100)
        s = summary(self.out / "run")
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertLess(s["delivery"]["measurements_used_fraction"], 1.0)
        # The loss is on drone 3's link only: it used fewer measurements.
        used = {d["id"]: d["measurements"] for d in s["drones"]}
        self.assertLess(used[3], min(used[1], used[2]), used)
        self.assertIsNotNone(s["converged_time_s"])
        self.assertEqual(s["collisions"], 0)

    def test_interrupted_run_leaves_no_namespace(self) -> None:
        log = open(self.out / "launcher.log", "wb")
        p = subprocess.Popen([sys.executable, str(LAUNCHER), str(COMPLETE), "--out",
                              str(self.out / "run"), "--domain", str(self.domain), "--bin-dir",
                              str(self.bin), "--no-plot", "--quiet", "--netns", "--netns-tag",
                              self.tag, "--clock", "realtime"], env=self.env, stdout=log,
                             stderr=subprocess.STDOUT)
        log.close()
        self.procs.append(p)
        self.wait_for_text(self.out / "run" / "events.log", "start", 60)
        self.assertEqual(len(netns.namespaces_of(self.tag)), 6)  # 5 hosts + the bridge
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        rc = self.wait(p, 60)
        self.assertEqual(rc, 130, self.read_log("launcher.log"))
        self.assertEqual(netns.namespaces_of(self.tag), [])
        self.assertEqual(summary(self.out / "run")["result"], "interrupted")

    def test_bad_requests_are_refused(self) -> None:
        r = self.launch(COMPLETE, self.out / "a", "--loss", "5")
        self.assertEqual(r.returncode, 2)
        self.assertIn("need --netns", r.stderr)
        r = self.launch(COMPLETE, self.out / "b", "--netns", "--link-loss", "plant,drone-9=5")
        self.assertEqual(r.returncode, 1)
        self.assertIn("host 'drone-9', which is not in this run", r.stderr)
        r = self.launch(COMPLETE, self.out / "c", "--netns", "--link-loss", "plant:drone-2")
        self.assertEqual(r.returncode, 2)
        self.assertIn("expected HOST,HOST=PERCENT", r.stderr)
        r = self.launch(COMPLETE, self.out / "d", "--netns", "--loss", "150")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--loss 150", r.stderr)
        # Namespaces that a killed launcher left are named, not reused.
        subprocess.run(["ip", "netns", "add", f"shoal-{self.tag}-plant"], check=True)
        r = self.launch(COMPLETE, self.out / "e", "--netns", "--netns-tag", self.tag)
        self.assertEqual(r.returncode, 1)
        self.assertIn(f"namespaces of tag {self.tag} exist already: shoal-{self.tag}-plant",
                      r.stderr)


if __name__ == "__main__":
    unittest.main()
