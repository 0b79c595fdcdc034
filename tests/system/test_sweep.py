# SPDX-License-Identifier: Apache-2.0
"""The latency/dropout sweep: real multi-process runs, resumable, and what it shows."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time

from shoal_system import SOURCE, ShoalTestCase

SWEEP = SOURCE / "deploy" / "sweep.py"
GRID = ["--delays", "0,0.2", "--losses", "0,0.3", "--bursts", "5", "--seeds", "1",
        "--predictions", "constant_velocity,hold", "--duration-s", "120", "--jobs", "2"]
POINTS = 8


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class Sweep(ShoalTestCase):
    def sweep(self, out, *extra, timeout=600):
        return subprocess.run(
            [sys.executable, str(SWEEP), "--out", str(out), "--bin-dir", str(self.bin),
             "--domain-base", str(self.domain), *GRID, *extra],
            env=self.env, capture_output=True, text=True, timeout=timeout, check=False)

    def test_a_small_sweep_degrades_with_the_link_and_prediction_helps(self) -> None:
        out = self.out / "sweep"
        r = self.sweep(out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        rows = {(float(x["camera_delay_s"]), float(x["camera_loss"]), x["prediction"]): x
                for x in rows_of(out / "results.csv")}
        self.assertEqual(len(rows), POINTS)
        for key, x in rows.items():
            self.assertIn(x["result"], ("ok", "failed"), key)
            self.assertTrue(math.isfinite(float(x["pair_error_rms_m"])), key)
            self.assertTrue(math.isfinite(float(x["min_pair_distance_m"])), key)
            self.assertTrue(math.isfinite(float(x["heading_error_rms_deg"])), key)
            # Holding the last image as taken (the paper's law fed raw camera
            # data) delays the relative heading the yaw loop closes on: a limit
            # cycle at the yaw limit, whatever the pair distances say. Predicted
            # neighbours fly clean.
            if key[2] == "hold":
                self.assertEqual(x["result"], "failed", key)
                self.assertIn("yaw loop unstable", x["reason"], key)
                self.assertNotEqual(x["unstable_at_s"], "", key)
            else:
                self.assertEqual(x["unstable_at_s"], "", key)
                self.assertLess(float(x["heading_error_rms_deg"]), 2.0, key)
                self.assertLess(float(x["saturated_fraction_max"]), 0.05, key)
        err = {k: float(x["pair_error_rms_m"]) for k, x in rows.items()}
        clean = err[(0.0, 0.0, "constant_velocity")]
        # The clean run is better than 30 % burst loss with 200 ms delay ...
        self.assertLess(clean, err[(0.2, 0.3, "hold")])
        # ... each impairment alone hurts the naive hold ...
        self.assertLess(err[(0.0, 0.0, "hold")], err[(0.2, 0.0, "hold")])
        self.assertLess(err[(0.0, 0.0, "hold")], err[(0.0, 0.3, "hold")])
        # ... and predicting the neighbours forward removes most of the damage.
        self.assertLess(2.0 * err[(0.2, 0.3, "constant_velocity")], err[(0.2, 0.3, "hold")])
        self.assertLess(err[(0.2, 0.3, "constant_velocity")], clean + 0.05)
        for fig in ("sweep_pair_error.png", "sweep_min_distance.png", "sweep_boundary.png",
                    "sweep_timeseries.png", "sweep_table.md"):
            self.assertGreater((out / fig).stat().st_size, 100, fig)
        # Started again, it finds everything done and runs nothing.
        again = self.sweep(out, "--no-plot")
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn(f"{POINTS} already in", again.stderr)
        self.assertEqual(len(rows_of(out / "results.csv")), POINTS)

    def test_an_interrupted_sweep_continues_where_it_stopped(self) -> None:
        out = self.out / "sweep"
        p = subprocess.Popen(
            [sys.executable, str(SWEEP), "--out", str(out), "--bin-dir", str(self.bin),
             "--domain-base", str(self.domain), *GRID, "--no-plot"],
            env=self.env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        self.procs.append(p)
        results = out / "results.csv"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if results.is_file() and len(rows_of(results)) >= 2:
                break
            time.sleep(0.1)
        # Ctrl-C to the whole sweep (launchers and their processes) mid-run: the
        # runs in flight end "interrupted" and must not count as results.
        os.killpg(p.pid, signal.SIGINT)
        self.assertEqual(self.wait(p, 60), 130)
        first = rows_of(results)
        for x in first:
            self.assertIn(x["result"], ("ok", "failed"), x["point"])
        self.assertGreaterEqual(len(first), 2)
        self.assertLess(len(first), POINTS, "the sweep finished before it could be killed")
        r = self.sweep(out, "--no-plot")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn(f"{len(first)} already in", r.stderr)
        final = rows_of(results)
        self.assertEqual(len(final), POINTS)
        self.assertEqual(len({x["point"] for x in final}), POINTS, "a point was recorded twice")
        self.assertEqual(final[: len(first)], first, "a finished point was lost or changed")

    def test_a_point_the_machine_fails_is_run_again_then_left_unrecorded(self) -> None:
        # A run time-out far below what the run takes (an hour of flight)
        # makes every attempt fail for a reason of the machine, never of the
        # flight.
        out = self.out / "sweep"
        r = subprocess.run(
            [sys.executable, str(SWEEP), "--out", str(out), "--bin-dir", str(self.bin),
             "--domain-base", str(self.domain), "--delays", "0", "--losses", "0",
             "--predictions", "hold", "--seeds", "1", "--jobs", "1", "--retries", "1",
             "--duration-s", "3600", "--run-timeout-s", "6", "--no-plot"],
            env=self.env, capture_output=True, text=True, timeout=240, check=False)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        point = "d0ms-l0-b0-hold-s1"
        self.assertIn(f"{point}: still running after 6.0 s, given up; running it again "
                      f"(attempt 1 of 2", r.stderr)
        self.assertIn("not a result, not recorded (attempt 2 of 2", r.stderr)
        self.assertIn("1 attempt(s) run again, 1 point(s) without a result", r.stderr)
        self.assertFalse((out / "results.csv").exists() and rows_of(out / "results.csv"))
        # Both attempts' folders are kept for the post-mortem, with their logs
        # (the launcher was stopped its own way: what it wrote says so).
        for n in (1, 2):
            kept = out / "runs" / f"{point}.failed-{n}"
            self.assertTrue((kept / "logs" / "plant.log").is_file(), kept)
            if (kept / "summary.json").is_file():
                self.assertEqual(json.loads((kept / "summary.json").read_text())["result"],
                                 "interrupted", kept)
        self.assertFalse((out / "runs" / point).exists())
        bad = subprocess.run([sys.executable, str(SWEEP), "--retries", "11", "--out", str(out)],
                             env=self.env, capture_output=True, text=True, timeout=60)
        self.assertEqual(bad.returncode, 2)
        self.assertIn("--retries 11: must be within 0-10", bad.stderr)

    def test_an_own_state_sweep_maps_the_boundary_with_and_without_compensation(self) -> None:
        """Own-state delay as a sweep axis: uncompensated, 20 ms already bangs
        the yaw between its limits; compensated, 50 ms flies clean."""
        out = self.out / "own"
        r = subprocess.run(
            [sys.executable, str(SWEEP), "--out", str(out), "--bin-dir", str(self.bin),
             "--domain-base", str(self.domain), "--delays", "0", "--losses", "0",
             "--predictions", "constant_velocity", "--own-delays", "0,0.02,0.05",
             "--own-predictions", "model,none", "--seeds", "1", "--duration-s", "60",
             "--jobs", "2"],
            env=self.env, capture_output=True, text=True, timeout=540, check=False)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        rows = {(float(x["own_delay_s"]), x["own_prediction"]): x
                for x in rows_of(out / "results.csv")}
        # Without delay the compensation has nothing to do: that point runs once.
        self.assertEqual(set(rows), {(0.0, "model"), (0.02, "model"), (0.05, "model"),
                                     (0.02, "none"), (0.05, "none")})
        for key in ((0.0, "model"), (0.02, "model"), (0.05, "model")):
            self.assertEqual(rows[key]["result"], "ok", (key, rows[key]["reason"]))
            self.assertLess(float(rows[key]["heading_error_rms_deg"]), 2.0, key)
        for key in ((0.02, "none"), (0.05, "none")):
            self.assertEqual(rows[key]["result"], "failed", key)
            self.assertIn("yaw loop unstable", rows[key]["reason"], key)
            self.assertGreater(float(rows[key]["saturated_fraction_max"]), 0.5, key)
        self.assertGreater((out / "sweep_own_state.png").stat().st_size, 100)
        table = (out / "sweep_own_state.md").read_text()
        self.assertIn("own state model, neighbours constant velocity: tolerates ≥ 50 ms", table)
        self.assertIn("own state none, neighbours constant velocity: tolerates ≥ 0 ms", table)
        # The camera figures need a camera grid: none here.
        self.assertFalse((out / "sweep_pair_error.png").exists())
