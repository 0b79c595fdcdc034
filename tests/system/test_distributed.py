# SPDX-License-Identifier: Apache-2.0
"""The distributed system against the in-process harness and the paper's outcomes."""

from __future__ import annotations

import json
import os
import unittest

from shoal_system import (LONG_LEASE, SCENARIOS, ShoalTestCase, pair_distances,
                          scenario_variant, summary)

COMPLETE = SCENARIOS / "paper-complete.yaml"
FORMATION = SCENARIOS / "paper-formation.yaml"
VEHICLES = 3


class MissionOutcomes:
    """The core issue's outcome assertions for the complete mission, from a run folder."""

    def assert_complete_mission(self: ShoalTestCase, run, slack: float = 0.0) -> dict:
        s = summary(run)
        self.assertEqual(s["result"], "ok", s.get("reason"))
        self.assertEqual(s["collisions"], 0)
        self.assertEqual(s["lost_drones"], 0)
        # Formation reached (the paper: about 30 s) and the narrow area passed
        # at h - delta = 6 m, back to 10 m after it.
        self.assertIsNotNone(s["converged_time_s"])
        self.assertLess(s["converged_time_s"], 45.0 + slack * 10)
        self.assertGreater(s["passage_pair_distance_m"]["min"], 5.5 - slack)
        self.assertLess(s["passage_pair_distance_m"]["max"], 6.5 + slack)
        self.assertGreater(s["min_wall_distance_m"], 0.5 - slack)
        dist = pair_distances(run)
        tail = [t for t in dist if t >= s["sim_time_s"] - 15.0]
        self.assertGreater(len(tail), 100)
        for t in tail:
            for d in dist[t]:
                self.assertLess(abs(d - 10.0), 0.5 + slack, f"pair distance {d:.3f} m at {t} s")
        # Bezier detour: clearance above the paper's 2.8 m.
        self.assertIsNotNone(s["detour"])
        self.assertGreater(s["min_obstacle_distance_m"], 2.8 - slack)
        for d in s["drones"]:
            self.assertEqual(d["foreign_measurements"], 0)
            self.assertLessEqual(max(d["peak_tau_after_transient"][:2]), 40.0)
        return s


class Lockstep(ShoalTestCase, MissionOutcomes):
    def test_complete_mission_matches_the_harness(self) -> None:
        r = self.launch(COMPLETE, self.out / "distributed", *LONG_LEASE)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.harness(COMPLETE, self.out / "harness")
        # Same sampled-data loop, same numbers: the files are byte-identical
        # (every value printed with 17 significant digits).
        self.assert_same_flight(self.out / "distributed", self.out / "harness")
        s = self.assert_complete_mission(self.out / "distributed")
        self.assertEqual(s["mode"], "distributed")
        self.assertEqual(s["misses"], 0)
        self.assertEqual(s["steps"], 30000)
        for d in s["drones"]:
            self.assertEqual(d["measurements"], 30000, f"drone {d['id']}")

    def test_two_runs_with_one_seed_are_identical(self) -> None:
        # Seeded camera noise makes the seed matter; a third run with another
        # seed must differ, or the comparison proves nothing.
        def variant(seed: int):
            return scenario_variant(FORMATION, self.out / f"noisy-{seed}.yaml", {
                "seed:": f"seed: {seed}",
                "duration_s:": "duration_s: 60",
                "camera:": "camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.05, "
                           "noise_psi_rad: 0.01, noise_vel_mps: 0.01}",
            })
        runs = {}
        for name, seed in (("a", 7), ("b", 7), ("c", 8)):
            r = self.launch(variant(seed), self.out / name, *LONG_LEASE)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            runs[name] = (self.out / name / "telemetry.csv").read_bytes()
        self.assertGreater(len(runs["a"]), 1000)
        self.assertEqual(runs["a"], runs["b"], "two lockstep runs with seed 7 differ")
        self.assertNotEqual(runs["a"], runs["c"], "seeds 7 and 8 gave the same run")
        sa, sb = summary(self.out / "a"), summary(self.out / "b")
        self.assertNotEqual(sa["run_id"], sb["run_id"])
        for key in ("min_pair_distance_m", "converged_time_s", "formation_rms_m", "steps"):
            self.assertEqual(sa[key], sb[key], key)


class Realtime(ShoalTestCase, MissionOutcomes):
    RATE = 5.0

    def test_complete_mission_at_rate_factor(self) -> None:
        r = self.launch(COMPLETE, self.out / "run", "--clock", "realtime", "--rate",
                        str(self.RATE), timeout=240)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        # Looser: a late command is held for a step, so the trajectories differ
        # slightly from the lockstep run's.
        s = self.assert_complete_mission(self.out / "run", slack=0.2)
        self.assertEqual(s["clock"], "realtime")
        self.assertAlmostEqual(s["real_time_factor"], self.RATE, delta=0.1 * self.RATE)
        commands = s["steps"] * VEHICLES
        lat = s["loop_latency_us"]
        self.assertIsNotNone(lat, "no loop latency reported")
        self.assertGreater(lat["samples"], 0.9 * commands)
        self.assertGreater(lat["p50"], 0.0)
        self.assertGreaterEqual(lat["p99"], lat["p50"])
        self.assertLess(s["misses"], 0.05 * commands, f"{s['misses']} of {commands} commands late")
        print(f"\nrealtime x{self.RATE}: loop latency p50 {lat['p50']:.0f} us, p99 "
              f"{lat['p99']:.0f} us, max {lat['max']:.0f} us over {lat['samples']} commands; "
              f"{s['misses']} missed the half-period window")


class LossyTransport(ShoalTestCase):
    """A really lossy transport (Cyclone's XmitLossiness) in the realtime clock."""

    def test_ten_percent_packet_loss_is_measured_and_tolerated(self) -> None:
        short = scenario_variant(FORMATION, self.out / "short.yaml", {"duration_s:": "duration_s: 60"})
        runs = {}
        for loss in (0, 10):
            r = self.launch(short, self.out / f"loss{loss}", "--clock", "realtime", "--rate", "2",
                            "--xmit-loss", str(loss), timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            runs[loss] = summary(self.out / f"loss{loss}")
        clean, lossy = runs[0]["delivery"], runs[10]["delivery"]
        print(f"\nxmit loss 0 %: measurements used {clean['measurements_used_fraction']:.4f}, "
              f"commands in time {clean['commands_in_time_fraction']:.4f}; 10 %: "
              f"{lossy['measurements_used_fraction']:.4f}, {lossy['commands_in_time_fraction']:.4f}")
        # Reliable streams repair almost every loss, but late: commands miss
        # their step's window far more often.
        self.assertGreater(lossy["measurements_used_fraction"], 0.95)
        self.assertLess(lossy["commands_in_time_fraction"], clean["commands_in_time_fraction"])
        # The formation does not care: a late command is held for one step.
        self.assertLess(abs(runs[10]["pair_error_rms_m"] - runs[0]["pair_error_rms_m"]), 0.05)
        self.assertEqual(runs[10]["collisions"], 0)


class Isolation(ShoalTestCase):
    def test_a_drone_receives_only_its_own_measurements(self) -> None:
        # Listens from before the first process until the last one is gone.
        probe = self.spawn([os.environ["SHOAL_PROBE"], "--domain", self.domain, "--expect",
                            str(VEHICLES + 2), "--timeout-s", "90"], "probe.jsonl")
        r = self.launch(FORMATION, self.out / "run")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(self.wait(probe, 60), 0, self.read_log("probe.jsonl"))
        endpoints = [json.loads(line) for line in self.read_log("probe.jsonl").splitlines()
                     if line.startswith("{")]
        by = {}
        for e in endpoints:
            by.setdefault(e["participant"], []).append(e)
        self.assertEqual(set(by), {"shoal-plant", "shoal-supervisor",
                                   *(f"shoal-drone/{i}" for i in range(1, VEHICLES + 1))})
        for i in range(1, VEHICLES + 1):
            readers = [e for e in by[f"shoal-drone/{i}"] if e["kind"] == "reader"]
            topics = sorted(e["topic"] for e in readers)
            # What a drone can receive: its own Measurement and arm decision,
            # and the run control.
            self.assertEqual(topics, ["shoal/ArmCommand", "shoal/Measurement", "shoal/RunControl"],
                             readers)
            for e in readers:
                if e["topic"] != "shoal/RunControl":
                    self.assertEqual(e["partitions"], [f"drone/{i}"])
            # Everything it sends goes in its own partition.
            for e in by[f"shoal-drone/{i}"]:
                if e["kind"] == "writer":
                    self.assertEqual(e["partitions"], [f"drone/{i}"], e)
        # Only the supervisor reads the ground truth.
        truth_readers = {e["participant"] for e in endpoints
                         if e["kind"] == "reader" and e["topic"] == "shoal/GroundTruth"}
        self.assertEqual(truth_readers, {"shoal-supervisor"})
        # The plant writes each drone's Measurement in that drone's partition only.
        meas_writers = sorted(tuple(e["partitions"]) for e in by["shoal-plant"]
                              if e["kind"] == "writer" and e["topic"] == "shoal/Measurement")
        self.assertEqual(meas_writers, [(f"drone/{i}",) for i in range(1, VEHICLES + 1)])
        # And in the data: every drone used one measurement per step, none foreign.
        s = summary(self.out / "run")
        for d in s["drones"]:
            self.assertEqual(d["measurements"], s["steps"])
            self.assertEqual(d["foreign_measurements"], 0)


if __name__ == "__main__":
    unittest.main()
