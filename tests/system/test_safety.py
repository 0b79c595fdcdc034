# SPDX-License-Identifier: Apache-2.0
"""Safety through the launcher (real processes over DDS): collision avoidance
of vehicles outside the sensing graph, the closest approach below d_in, and
the yaw loop under own-state delay, caught and compensated."""

from __future__ import annotations

from pathlib import Path

from shoal_system import LONG_LEASE, SCENARIOS, ShoalTestCase, scenario_variant, summary

CROSSING_5 = SCENARIOS / "crossing-5.yaml"
CROSSING_5_NO_CA = SCENARIOS / "crossing-5-no-ca.yaml"
FORMATION = SCENARIOS / "paper-formation-ca.yaml"
D_IN = 4.0  # collision_avoidance.d_in of the crossing scenarios


class Safety(ShoalTestCase):
    def fly(self, scenario: Path, name: str, *args: str, timeout: float = 300):
        """The launcher's run (returncode, summary) and its telemetry checked
        byte for byte against the harness's."""
        run = self.launch(scenario, self.out / name, *LONG_LEASE, *args, timeout=timeout)
        # The same flight gets the same verdict in one process.
        self.harness(scenario, self.out / f"{name}-harness", code=run.returncode)
        self.assert_same_flight(self.out / name, self.out / f"{name}-harness")
        s, h = summary(self.out / name), summary(self.out / f"{name}-harness")
        self.assertEqual((h["result"], h["failed_by"]), (s["result"], s["failed_by"]))
        return run, s

    def test_crossing_drones_outside_the_graph_keep_clear_or_the_run_fails(self) -> None:
        """crossing-5: drones 4 and 5 do not sense each other and cross head on."""
        run, s = self.fly(CROSSING_5, "with")
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertGreaterEqual(s["min_pair_distance_m"], 0.9 * D_IN)
        self.assertIsNone(s["min_pair_below_d_in"])
        self.assertEqual(s["failed_by"], [])
        # Without the avoidance term the same crossing is not silently ok:
        # the run fails, naming the pair, how close and when.
        run, s = self.fly(CROSSING_5_NO_CA, "without")
        self.assertEqual(run.returncode, 3, run.stdout + run.stderr)
        self.assertEqual(s["result"], "failed")
        below = s["min_pair_below_d_in"]
        self.assertEqual(below["pair"], [4, 5])
        self.assertLess(below["distance_m"], 0.5 * D_IN)
        self.assertEqual(below["d_in_m"], D_IN)
        self.assertIn("below_d_in", s["failed_by"])
        self.assertIn(f"drones 4 and 5 came within {below['distance_m']:.2f} m", s["reason"])
        self.assertIn(f"at {below['time_s']:.2f} s", s["reason"])

    def test_own_state_delay_unstable_yaw_is_caught_and_compensated(self) -> None:
        """paper-formation-ca, 60 s, with the drones' own heading and velocity
        late: 20 ms uncompensated bangs the yaw between its limits (the pair
        distances hide it); 50 ms compensated flies clean."""
        def variant(name: str, delay_s: float, prediction: str) -> Path:
            return scenario_variant(FORMATION, self.out / f"{name}.yaml", {
                "duration_s:": "duration_s: 60",
                "name:": f"name: {name}\nchannel: {{own_state: {{delay_s: {delay_s}}}}}\n"
                         f"onboard: {{own_state_prediction: {prediction}}}\n"
                         f"faults: {{stale_after_periods: 20}}",
            })
        run, s = self.fly(variant("late-20-none", 0.02, "none"), "late-20-none")
        self.assertEqual(run.returncode, 3, run.stdout + run.stderr)
        self.assertEqual(s["result"], "failed")
        self.assertEqual(s["failed_by"], ["unstable"])
        self.assertIn("yaw loop unstable", s["reason"])
        self.assertIsNone(s["diverged"])
        self.assertGreater(s["heading_error_rms_deg"], 20.0)
        self.assertGreater(s["saturated_fraction_max"], 0.5)

        run, s = self.fly(variant("late-50-model", 0.05, "model"), "late-50-model")
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertIsNone(s["unstable"])
        self.assertLess(s["heading_error_rms_deg"], 2.0)
        self.assertLess(s["saturated_fraction_max"], 0.05)
        for d in s["drones"]:
            self.assertIsNotNone(d["attitude"], d["id"])
