# SPDX-License-Identifier: Apache-2.0
"""deploy/scripts/plot_sweep.py's reading of a point's run folder (the
figures of a whole sweep are drawn in tests/system/test_sweep.py)."""

from __future__ import annotations

import math
import sys
import tempfile
import unittest
from pathlib import Path

import test_plot_run as synthetic

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy" / "scripts"))
import plot_sweep  # noqa: E402


class PairSeries(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="plot_sweep_test_")
        self.run = Path(self._tmp.name)

    def tearDown(self):
        self._tmp.cleanup()

    def test_every_pair_at_the_steps_both_recorded(self):
        rows = [r for r in synthetic.telemetry_rows()
                if not (r[2] == 3 and r[1] == 120)]  # drone 3 missed a step
        synthetic.write_run(str(self.run), rows=rows)
        series = plot_sweep.pair_series(self.run)
        self.assertEqual(sorted(series), [(1, 2), (1, 3), (2, 3)])
        t, d = series[(2, 3)]
        self.assertEqual(len(t), synthetic.STEPS - 1)
        self.assertNotIn(120 * synthetic.DT, list(t))
        self.assertEqual(len(series[(1, 2)][0]), synthetic.STEPS)
        x = {vid: synthetic.sample(rows, 150, vid, "x") for vid in (2, 3)}
        y = {vid: synthetic.sample(rows, 150, vid, "y") for vid in (2, 3)}
        k = list(t).index(t[t > 15.0 - 1e-9][0])
        self.assertAlmostEqual(t[k], 15.0, places=9)
        self.assertAlmostEqual(d[k], math.hypot(x[2] - x[3], y[2] - y[3]), places=9)

    def test_unreadable_telemetry_names_the_file(self):
        synthetic.write_run(str(self.run), rows=[])
        with self.assertRaises(plot_sweep.plot_run.RunDataError) as e:
            plot_sweep.pair_series(self.run)
        self.assertIn("telemetry.csv", str(e.exception))


if __name__ == "__main__":
    unittest.main()
