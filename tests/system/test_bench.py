# SPDX-License-Identifier: Apache-2.0
"""deploy/bench.py runs every part and prints one table (figures are not judged:
benchmarks print their numbers; this checks that they are all there)."""

from __future__ import annotations

import json
import subprocess
import sys
import unittest

from shoal_system import SOURCE, ShoalTestCase

BENCH = SOURCE / "deploy" / "bench.py"


class Bench(ShoalTestCase):
    def test_a_small_bench_prints_every_row(self) -> None:
        r = subprocess.run([sys.executable, str(BENCH), "--sizes", "3", "--realtime-s", "5",
                            "--out", str(self.out / "bench"), "--domain", str(self.domain),
                            "--bin-dir", str(self.bin), "--recording-rounds", "1"],
                           capture_output=True, text=True, timeout=420, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("DDS floor (ddsperf ping/pong, 12 B, loopback): one-way p50", r.stdout)
        rows = [l for l in r.stdout.splitlines() if l.startswith("| ") and "---" not in l]
        # Four headers; paper + grid 3; realtime grid 3; secure lockstep, p50,
        # p99; the paper mission without run.mcap, with it, with a viewer.
        self.assertEqual(len(rows), 4 + 2 + 1 + 3 + 3, rows)
        recording = rows[10:]
        self.assertEqual([r.split("|")[1].strip() for r in recording],
                         ["no run.mcap", "run.mcap", "run.mcap + live shoal-view"])
        rows = rows[:9]
        for row in rows[1:3] + rows[4:5] + rows[6:]:
            self.assertTrue(row.rstrip().endswith("| ok |"), row)
        secure = [l for l in rows if l.startswith("| lockstep, paper") or
                  l.startswith("| realtime 100 Hz, grid 3")]
        self.assertEqual(len(secure), 3, secure)
        res = json.loads((self.out / "bench" / "bench.json").read_text())
        self.assertGreater(res["ddsperf_before"]["round_trip_us"], 0.0)
        self.assertGreater(res["lockstep"][0]["rtf"], 1.0)
        for row in res["security"]:
            self.assertGreater(row["secure"], 0.0, row)
            self.assertGreater(row["plain"], 0.0, row)
        self.assertEqual([r["ratio"] > 0 for r in res["recording"]], [True] * 3)
        self.assertGreater(res["recording"][1]["mcap_mb"], 0.0)
        rt = res["realtime"][0]
        self.assertEqual(rt["steps"], 500)
        self.assertGreater(rt["lat_p50_us"], 0.0)
        self.assertGreater(rt["drone_rss_mb_max"], 1.0)
        r = subprocess.run([sys.executable, str(BENCH), "--sizes", "3,x"], capture_output=True,
                           text=True, check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--sizes '3,x'", r.stderr)


if __name__ == "__main__":
    unittest.main()
