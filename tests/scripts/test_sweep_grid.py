# SPDX-License-Identifier: Apache-2.0
"""deploy/sweep.py's grid and scenario variants (pure functions; the sweep
itself runs real processes in tests/system/test_sweep.py)."""

from __future__ import annotations

import sys
import unittest
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy"))
import sweep  # noqa: E402

BASE = """# a comment that mentions control_hz: 20
name: t
seed: 1
duration_s: 60
rates: {control_hz: 50, camera_hz: 10}
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], offset: [0, 0]}
faults: {leader_successors: [2], on_supervisor_loss: hold}
"""


def args(*extra: str):
    return sweep.parse_args(["--scenario", str(ROOT / "deploy" / "scenarios" /
                                               "paper-formation-ca.yaml"), *extra])


class Grid(unittest.TestCase):
    def test_own_state_axes_and_their_points(self) -> None:
        a = args("--delays", "0", "--losses", "0", "--predictions", "constant_velocity",
                 "--own-delays", "0,0.05", "--own-predictions", "model,none", "--seeds", "1")
        points = sweep.grid(a)
        # Without delay the compensation has nothing to do: one point.
        self.assertEqual([p["point"] for p in points],
                         ["d0ms-l0-b0-constant_velocity-s1",
                          "d0ms-l0-b0-constant_velocity-o50ms-model-s1",
                          "d0ms-l0-b0-constant_velocity-o50ms-none-s1"])
        self.assertEqual(len({p["point"] for p in points}), len(points))

    def test_default_points_keep_their_ids(self) -> None:
        self.assertEqual(len(sweep.grid(args())), 140)
        self.assertIn("d200ms-l30-b5-hold-s2", {p["point"] for p in sweep.grid(args())})

    def test_bad_own_state_flags_are_refused(self) -> None:
        for bad in (["--own-predictions", "smith"], ["--own-delays", "2.5"],
                    ["--own-delays", "-0.01"]):
            with self.assertRaises(SystemExit, msg=bad):
                args(*bad)


class Variant(unittest.TestCase):
    def point(self, own: float, mode: str = "model") -> dict:
        return {"point": "p", "camera_delay_s": 0.0, "camera_loss": 0.0, "burst_length": 0.0,
                "prediction": "constant_velocity", "own_delay_s": own, "own_prediction": mode,
                "seed": 3}

    def test_an_own_state_point_raises_the_stale_limit_and_keeps_the_faults(self) -> None:
        s = yaml.safe_load(sweep.variant(BASE, self.point(0.1, "none"), None))
        self.assertEqual(s["channel"]["own_state"], {"delay_s": 0.1})
        self.assertEqual(s["onboard"]["own_state_prediction"], "none")
        # 0.1 s at 50 Hz (the rates mapping, not the comment) is 5 periods, plus 3.
        self.assertEqual(s["faults"], {"leader_successors": [2], "on_supervisor_loss": "hold",
                                       "stale_after_periods": 8})
        self.assertEqual(s["seed"], 3)

    def test_a_point_without_own_delay_leaves_the_faults_alone(self) -> None:
        text = sweep.variant(BASE, self.point(0.0), 30.0)
        s = yaml.safe_load(text)
        self.assertEqual(s["faults"], {"leader_successors": [2], "on_supervisor_loss": "hold"})
        self.assertNotIn("own_state", s["channel"])
        self.assertEqual(s["duration_s"], 30.0)
        # A block-style faults section is fine when it is not swept.
        block = BASE.replace("faults: {leader_successors: [2], on_supervisor_loss: hold}",
                             "faults:\n  leader_successors: [2]")
        self.assertEqual(yaml.safe_load(sweep.variant(block, self.point(0.0), None))["faults"],
                         {"leader_successors": [2]})
        with self.assertRaises(SystemExit):
            sweep.variant(block, self.point(0.05), None)


if __name__ == "__main__":
    unittest.main()
