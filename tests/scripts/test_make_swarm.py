# SPDX-License-Identifier: Apache-2.0
"""deploy/scripts/make_swarm.py: N-drone scenarios in formation shapes."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy" / "scripts"))
import make_swarm  # noqa: E402

SCRIPT = ROOT / "deploy" / "scripts" / "make_swarm.py"


def reaches_leader(graph: dict[int, list[int]], n: int) -> bool:
    for start in range(1, n):
        seen, todo = set(), [start]
        while todo:
            i = todo.pop()
            if i == 0:
                break
            if i in seen:
                continue
            seen.add(i)
            todo.extend(graph[i])
        else:
            return False
    return True


class Shapes(unittest.TestCase):
    def test_every_shape_has_n_slots_no_closer_than_the_spacing(self) -> None:
        for shape in make_swarm.SHAPES:
            for n in (2, 3, 10, 30):
                s = make_swarm.slots(shape, n, 8.0)
                self.assertEqual(len(s), n, shape)
                closest = min(math.dist(a, b) for i, a in enumerate(s) for b in s[i + 1:])
                self.assertGreaterEqual(closest, 8.0 - 1e-9, f"{shape} {n}")
                self.assertEqual(s[0][0], max(x for x, _ in s), f"{shape}: leader not in front")

    def test_every_drone_reaches_the_leader_through_near_neighbours(self) -> None:
        for shape in make_swarm.SHAPES:
            s = make_swarm.slots(shape, 30, 8.0)
            g = make_swarm.sensing_graph(s)
            self.assertEqual(sorted(g), list(range(1, 30)))
            self.assertTrue(reaches_leader(g, 30), shape)
            for i, seen in g.items():
                self.assertTrue(1 <= len(seen) <= 2)
                self.assertNotIn(i, seen)
                # Within the camera's 40 m.
                self.assertTrue(all(math.dist(s[i], s[j]) < 40.0 for j in seen), shape)

    def test_the_scenario_is_reproducible_and_valid(self) -> None:
        a = make_swarm.scenario_text(10, "grid", 8.0, 60.0, 3, "g")
        self.assertEqual(a, make_swarm.scenario_text(10, "grid", 8.0, 60.0, 3, "g"))
        self.assertNotEqual(a, make_swarm.scenario_text(10, "grid", 8.0, 60.0, 4, "g"))
        bin_dir = os.environ.get("SHOAL_BIN_DIR")
        if not bin_dir:
            self.skipTest("SHOAL_BIN_DIR not set: the loader check runs through ctest")
        with tempfile.TemporaryDirectory() as tmp:
            for shape in make_swarm.SHAPES:
                f = Path(tmp) / f"{shape}.yaml"
                f.write_text(make_swarm.scenario_text(30, shape, 8.0, 60.0, 1, shape))
                r = subprocess.run([str(Path(bin_dir) / "shoal-supervisor"), str(f),
                                    "--print-vehicles"], capture_output=True, text=True,
                                   check=False)
                self.assertEqual(r.returncode, 0, f"{shape}: {r.stderr}")
                self.assertEqual(r.stdout.split(), [str(i) for i in range(1, 31)])

    def test_bad_arguments_are_refused(self) -> None:
        for args, text in ((["--drones", "1"], "--drones 1"), (["--drones", "3", "--spacing",
                                                                  "2"], "--spacing 2"),
                           (["--drones", "3", "--shape", "blob"], "invalid choice")):
            r = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True,
                               text=True, check=False)
            self.assertEqual(r.returncode, 2)
            self.assertIn(text, r.stderr)


if __name__ == "__main__":
    unittest.main()
