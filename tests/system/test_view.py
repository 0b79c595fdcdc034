"""Recorded runs: run.mcap read by readers that are not shoal's, @mcap/core
and @foxglove/omgidl-serialization (tests/node)."""

from __future__ import annotations

import json
import shutil
import subprocess
import unittest
from pathlib import Path

from shoal_system import (LONG_LEASE, SCENARIOS, SOURCE, ShoalTestCase,
                          scenario_variant, summary)

NODE_DIR = SOURCE / "tests" / "node"
NODE = shutil.which("node") or "node"


class ViewTestCase(ShoalTestCase):
    def short_mission(self, name: str, seconds: int, clock: str = "lockstep") -> Path:
        """paper-complete (obstacle, passage, three drones), cut short."""
        return scenario_variant(SCENARIOS / "paper-complete.yaml", self.out / f"{name}.yaml",
                                {"duration_s:": f"duration_s: {seconds}",
                                 "clock:": f"clock: {clock}"})

    def node(self, script: str, *args: str, timeout: float) -> subprocess.CompletedProcess:
        r = subprocess.run([NODE, str(NODE_DIR / script), *map(str, args)], capture_output=True,
                           text=True, timeout=timeout, check=False)
        self.assertEqual(r.returncode, 0, f"{script}: {r.stdout}\n{r.stderr}")
        return r


class McapRecording(ViewTestCase):
    def test_run_mcap_read_by_foxglove_readers(self):
        """A lockstep run recorded: run.mcap opens in @mcap/core and decodes
        with Foxglove's omgidl CDR reader, one message per step and drone,
        bit-equal to telemetry.csv; the flight is still the harness's."""
        scenario = self.short_mission("mission", 20)
        run = self.out / "run"
        r = self.launch(scenario, run, *LONG_LEASE, timeout=240)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.harness(scenario, self.out / "harness")
        self.assert_same_flight(run, self.out / "harness")
        s = summary(run)
        self.assertEqual(s["mcap"]["error"], "")
        self.assertEqual(s["mcap"]["undecodable"], 0)
        out = json.loads(self.node("check_run_mcap.mjs", run, timeout=240).stdout.splitlines()[-1])
        self.assertEqual(out["steps"], s["steps"])
        self.assertEqual(out["drones"], 3)
        self.assertEqual(out["rows_compared"], 3 * s["steps"])
        self.assertLess(out["mcap_bytes"], out["csv_bytes"])
        print(f"run.mcap: {out}")

    def test_no_mcap(self):
        scenario = self.short_mission("mission", 2)
        run = self.out / "run"
        p = self.supervisor(scenario, run, "--no-mcap")
        self.plant()
        for i in (1, 2, 3):
            self.drone(i)
        self.assertEqual(self.wait(p, 120), 0, self.read_log("supervisor.log"))
        self.assertFalse((run / "run.mcap").exists())
        self.assertNotIn("mcap", summary(run))


if __name__ == "__main__":
    unittest.main()
