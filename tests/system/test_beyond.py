# SPDX-License-Identifier: Apache-2.0
"""The shipped scenarios beyond the paper, flown through the launcher as real
processes (deploy/launch.py: a plant, a drone per vehicle, a supervisor, over
DDS) and compared with the in-process harness (shoal-sim)."""

from __future__ import annotations

import csv
import unittest
from pathlib import Path

import yaml

from shoal_system import LONG_LEASE, SCENARIOS, ShoalTestCase, summary

WEDGE_FIELD = SCENARIOS / "wedge-10-field.yaml"
GRID_COLUMN = SCENARIOS / "grid-30-column.yaml"
DEPTH = SCENARIOS / "bluerov2-depth.yaml"


def load(scenario: Path) -> dict:
    with open(scenario) as f:
        return yaml.safe_load(f)


class Beyond(ShoalTestCase):
    def fly_both(self, scenario: Path, *args: str, timeout: float) -> tuple[dict, dict]:
        """The launcher's run and the harness's; their telemetry byte-identical."""
        run = self.launch(scenario, self.out / "run", *args, timeout=timeout)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        self.harness(scenario, self.out / "harness")
        self.assert_same_flight(self.out / "run", self.out / "harness")
        return summary(self.out / "run"), summary(self.out / "harness")

    def test_wedge_through_an_obstacle_field_and_a_passage(self) -> None:
        """wedge-10-field: 10 drones in a V through fixed and drifting obstacles
        and a 16 m passage, 600 s in lockstep."""
        spec = load(WEDGE_FIELD)
        s, h = self.fly_both(WEDGE_FIELD, timeout=480)
        self.assertEqual(s["result"], "ok", s.get("reason"))
        self.assertEqual(len(s["drones"]), len(spec["vehicles"]))
        self.assertEqual(s["misses"], 0)
        self.assertEqual(s["collisions"], 0)
        self.assertEqual(s["converged_time_s"], h["converged_time_s"])
        self.assertIsNotNone(s["converged_time_s"])
        # Every drone's own repulsion keeps it this far from every obstacle surface.
        self.assertGreaterEqual(s["min_obstacle_distance_m"],
                                spec["obstacle_repulsion"]["clearance"])
        self.assertGreater(s["min_wall_distance_m"], 0.0)
        self.assertIsNotNone(s["detour"], "the leader's reference never detoured")
        self.assertIsNotNone(s["passage_pair_distance_m"], "no pair distance in the passage")

    def test_grid_changes_into_a_column_through_a_gap(self) -> None:
        """grid-30-column: 30 drones (32 processes) change from a grid into a
        column to pass a 6 m gap, 760 s at 50 Hz in lockstep."""
        spec = load(GRID_COLUMN)
        s, h = self.fly_both(GRID_COLUMN, *LONG_LEASE, timeout=720)
        self.assertEqual(s["result"], "ok", s.get("reason"))
        self.assertEqual(len(s["drones"]), len(spec["vehicles"]))
        self.assertEqual(s["misses"], 0)
        self.assertEqual(s["collisions"], 0)
        self.assertEqual(s["converged_time_s"], h["converged_time_s"])
        changes = s["formation_changes"]
        self.assertEqual(len(changes), 1, changes)
        self.assertEqual(changes[0]["shape"], "column")
        self.assertIsNotNone(changes[0]["converged_after_s"], changes[0])
        self.assertLess(changes[0]["max_pair_error_m"], 0.5)
        self.assertGreater(s["min_wall_distance_m"], 0.0)
        # In the gap the drones are in the column: no pair closer than its
        # spacing (4 m, formation.changes[0].shape.spacing) less half a metre.
        spacing = spec["formation"]["changes"][0]["shape"]["spacing"]
        self.assertIsNotNone(s["passage_pair_distance_m"], "no pair distance in the gap")
        self.assertGreaterEqual(s["passage_pair_distance_m"]["min"], spacing - 0.5)

    def test_six_dof_formation_changes_depth_while_tracking(self) -> None:
        """bluerov2-depth: three 6-DOF BlueROV2 Heavy vehicles in a 3-D
        triangle dive from 3 m to 8 m and climb to 5 m while they track."""
        spec = load(DEPTH)
        s, h = self.fly_both(DEPTH, timeout=300)
        self.assertEqual(s["result"], "ok", s.get("reason"))
        self.assertEqual(s["collisions"], 0)
        self.assertEqual(s["misses"], 0)
        self.assertIsNotNone(s["converged_time_s"])
        self.assertLess(s["pair_error_max_m"], 2.0)
        offsets = {v["id"]: v["offset"][2] for v in spec["vehicles"]}
        rows = {}
        tilt = 0.0
        with open(self.out / "run" / "telemetry.csv") as f:
            for r in csv.DictReader(f):
                t = float(r["t_s"])
                rows[(round(t, 2), int(r["id"]))] = float(r["z"])
                if t > 10.0:
                    tilt = max(tilt, abs(float(r["phi"])), abs(float(r["theta"])))
        ref = spec["reference"]
        # Before the dive: each drone at the reference depth plus its offset;
        # just before the climb, 8 m plus its offset (the followers lag the
        # leader by a few tenths while the leader tracks).
        for t, depth, tol in ((79.99, ref["depth_m"], 0.05),
                              (149.99, ref["depth_changes"][0]["to_m"], 0.5),
                              (219.99, ref["depth_changes"][1]["to_m"], 0.2)):
            for vid, dz in offsets.items():
                with self.subTest(t=t, drone=vid):
                    self.assertAlmostEqual(rows[(t, vid)], depth + dz, delta=tol)
        # The vehicles' autopilot keeps them level through the dive.
        self.assertLess(tilt, 0.05)


if __name__ == "__main__":
    unittest.main()
