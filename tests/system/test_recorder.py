# SPDX-License-Identifier: Apache-2.0
"""The recorder in a lockstep run. Lockstep is paced by the slowest process in
the loop, and the recorder (the supervisor) is not in it: the plant keeps
within 1024 steps of what the recorder has written (RecorderStatus), so a
supervisor that stalls loses nothing, and one that is gone holds nothing up.
The stall is a SIGSTOP of the launcher's supervisor process."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

from shoal_system import LAUNCHER, LONG_LEASE, SCENARIOS, ShoalTestCase, alive_pids, summary

COMPLETE = SCENARIOS / "paper-complete.yaml"


class Recorder(ShoalTestCase):
    def launch_and_stall_supervisor(self, stall_s: float, *args: str) -> int:
        """Starts a lockstep run, stops its supervisor for `stall_s` a second
        after the start, resumes it; returns the launcher's exit status."""
        log = open(self.out / "launcher.log", "wb")
        p = subprocess.Popen([sys.executable, str(LAUNCHER), str(COMPLETE), "--out",
                              str(self.out / "run"), "--domain", str(self.domain), "--bin-dir",
                              str(self.bin), "--no-plot", "--quiet", *args], env=self.env,
                             stdout=log, stderr=subprocess.STDOUT)
        log.close()
        self.procs.append(p)
        self.wait_for_text(self.out / "run" / "events.log", "start", 60)
        time.sleep(1.0)
        sup = alive_pids(f"shoal-supervisor .*--domain {self.domain}( |$)")
        self.assertEqual(len(sup), 1, f"not one supervisor process: {sup}")
        os.kill(sup[0], signal.SIGSTOP)
        time.sleep(stall_s)
        os.kill(sup[0], signal.SIGCONT)
        return self.wait(p, 180)

    def held_back_s(self) -> float:
        """The plant's total wait for the recorder (0 when it never waited)."""
        plant = (self.out / "run" / "logs" / "plant.log").read_text()
        m = re.search(r"held back (\d+) times for the recorder, ([\d.]+) s in all", plant)
        return float(m.group(2)) if m else 0.0

    def test_a_stalled_recorder_holds_the_plant_and_loses_nothing(self) -> None:
        # 2 s of stall, inside the 3 s lease: the supervisor is slow, not gone.
        # Unheld, the plant ran 7050 steps past it and they were lost.
        rc = self.launch_and_stall_supervisor(2.0, *LONG_LEASE)
        self.assertEqual(rc, 0, self.read_log("launcher.log"))
        s = summary(self.out / "run")
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual((s["truth_gaps"], s["telemetry_gaps"], s["misses"]), (0, 0, 0))
        self.assertEqual(s["steps"], 30000)
        held = self.held_back_s()
        print(f"\nstalled recorder (2 s): the plant held back for {held:.3f} s")
        self.assertGreater(held, 0.5, "the plant never waited for the recorder")
        plant = (self.out / "run" / "logs" / "plant.log").read_text()
        self.assertNotIn("the run goes on without waiting", plant)
        self.harness(COMPLETE, self.out / "harness")
        self.assert_same_flight(self.out / "run", self.out / "harness")

    def test_a_recorder_gone_past_its_lease_holds_nothing_up_and_counts_its_gap(self) -> None:
        # 3 s of stall with the default 500 ms lease: the supervisor is gone
        # for the others, and the run goes on without it. When it is back it
        # records again and says which steps it does not have. (From its
        # side everyone else fell silent at once: it reports the run
        # degraded, "back after a stall".)
        rc = self.launch_and_stall_supervisor(3.0)
        s = summary(self.out / "run")
        self.assertIn(rc, (0, 4), self.read_log("launcher.log"))
        self.assertIn(s["result"], ("ok", "degraded"), s["reason"])
        plant = (self.out / "run" / "logs" / "plant.log").read_text()
        self.assertIn("the supervisor is gone", plant)
        held = self.held_back_s()
        print(f"\nrecorder gone: the plant held back for {held:.3f} s")
        self.assertLess(held, 1.5, "the plant waited for a recorder that was gone")
        gaps = [e["what"] for e in s["events"] if "neither truth nor telemetry arrived" in e["what"]]
        print(f"\nrecorder gone: truth gaps {s['truth_gaps']}, events {gaps}")
        self.assertGreater(s["truth_gaps"], 0)
        self.assertTrue(gaps, "the missing steps are not named in the events")
        self.assertIn(f"recording incomplete: {s['truth_gaps']} step(s) without truth",
                      s["reason"])
        # Every step is either recorded whole (a row per drone) or counted.
        self.assertEqual(s["steps"] + s["truth_gaps"], 30000)
        rows = (self.out / "run" / "telemetry.csv").read_text().splitlines()
        self.assertEqual(len(rows) - 1, 3 * s["steps"])

    def test_a_recorder_that_does_not_move_is_waited_for_only_so_long(self) -> None:
        # A 20 s lease: the stopped supervisor stays alive for the others, so
        # only --recorder-wait-s (0.5 s here) ends the plant's wait.
        lease = ("--lease-ms", "20000")
        self.plant(*lease, "--recorder-wait-s", "0.5")
        drones = {i: self.drone(i, *lease) for i in (1, 2, 3)}
        sup = self.supervisor(COMPLETE, self.out / "run", *lease)
        self.wait_for_text(self.out / "run" / "events.log", " start\n", 60)
        time.sleep(1.0)
        sup.send_signal(signal.SIGSTOP)
        time.sleep(3.0)
        sup.send_signal(signal.SIGCONT)
        self.assertEqual(self.wait(sup, 120), 0, self.read_log("supervisor.log"))
        plant = self.read_log("plant.log")
        self.assertIn("the recorder has not moved from step", plant)
        self.assertIn("for 0.5 s: the run goes on without waiting for it", plant)
        self.assertNotIn("the supervisor is gone", plant)
        s = summary(self.out / "run")
        print(f"\nstill recorder: truth gaps {s['truth_gaps']}")
        self.assertEqual(s["steps"] + s["truth_gaps"], 30000)
        if s["truth_gaps"] > 0:
            self.assertIn("recording incomplete", s["reason"])
        for i, d in drones.items():
            self.assertEqual(self.wait(d, 30), 0, f"drone {i}")
