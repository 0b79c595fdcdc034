# SPDX-License-Identifier: Apache-2.0
"""Bad samples: malformed samples injected into a real run are rejected at the
edge, counted and logged rate-limited, and never reach the controller or the
integrator; the run flies on (real processes, tests/system/rogue.cpp --malformed)."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
from pathlib import Path

from shoal_system import SCENARIOS, ShoalTestCase, pair_distances, scenario_variant, summary

ROGUE = Path(os.environ.get("SHOAL_ROGUE", ""))
FORMATION = SCENARIOS / "paper-formation.yaml"
D_IN = 4.0  # paper-formation.yaml: collision_avoidance.d_in
RATE = 2.0  # realtime: 40 s of run time in 20 s of wall time
INJECT_S = 8.0  # the rogue writes for this long, well inside the run

# Telemetry columns the on-board controller fills (a NaN there would be a NaN
# that went through the controller) and the thrust the integrator applied.
CONTROLLER_COLUMNS = ("tau_x", "tau_y", "tau_n", "u_c_x", "u_c_y", "u_c_n", "u_nn_x", "u_nn_y",
                      "u_nn_n", "u_r_x", "u_r_y", "u_r_n", "u_ca_x", "u_ca_y", "u_ca_n", "e_x",
                      "e_y", "e_psi", "e_u", "e_v", "e_r", "c", "w_norm", "s", "formation_scale",
                      "observation_age_s")
APPLIED_COLUMNS = ("tau_applied_x", "tau_applied_y", "tau_applied_n")

# The plant's reasons for what the rogue sends it (RejectName in dds/rejects.cpp).
PLANT_REASONS = ("non-finite", "of another run", "for an unknown drone id", "out of range")


class BadSamples(ShoalTestCase):
    def test_malformed_samples_are_rejected_counted_and_the_run_flies_on(self) -> None:
        self.assertTrue(ROGUE.is_file(), f"SHOAL_ROGUE={ROGUE} is not the rogue executable")
        scenario = scenario_variant(FORMATION, self.out / "formation-40s.yaml",
                                    {"duration_s:": "duration_s: 40", "clock:": "clock: realtime"})
        run = self.out / "run"
        self.plant()
        for i in (1, 2, 3):
            self.drone(i)
        sup = self.supervisor(scenario, run, "--clock", "realtime", "--rate", str(RATE))
        # The rogue starts beside the run and waits for its run id and a step.
        rogue = subprocess.Popen([str(ROGUE), "--domain", str(self.domain), "--malformed",
                                  "--seconds", str(INJECT_S), "--wait-s", "60"],
                                 env=self.env, text=True, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE)
        self.procs.append(rogue)
        out, err = rogue.communicate(timeout=INJECT_S + 90)
        self.assertEqual(rogue.returncode, 0, err)
        (self.out / "rogue.json").write_text(out)
        r = json.loads(out.strip().splitlines()[-1])
        self.assertIsNone(sup.poll(), "the run ended before the rogue did")
        self.assertEqual(self.wait(sup, 120), 0, self.read_log("supervisor.log"))
        for p in self.procs:
            self.wait(p, 30)

        # The rogue was an insider: it saw the run, and every writer matched a
        # reader (the plant's, drone 3's), so its samples were delivered.
        self.assertTrue(r["run_seen"], r)
        self.assertEqual(r["refused"], {})
        for what, n in r["matched_readers"].items():
            self.assertGreaterEqual(n, 1, what)
        w = r["written"]
        # ~50 writes a second of each kind for INJECT_S (a loaded machine writes fewer).
        for kind, n in w.items():
            self.assertGreater(n, 100, kind)
            self.assertEqual(r["writes"][kind]["failed"], 0, kind)

        # The run flew correctly: ok, no collision, no drone lost, no gap.
        s = summary(run)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(s["collisions"], 0)
        self.assertEqual(s["lost_drones"], 0)
        self.assertEqual(s["faults"]["lost_drones"], [])
        self.assertEqual(s["telemetry_gaps"], 0)

        # Counted. Every rogue sample is written after the rogue has seen a
        # measurement of this run (the plant is past CONFIGURE, which clears
        # its counts) and the last one 8 s of wall time (16 s of run time)
        # before the 40 s run ends; the streams are reliable. What can still
        # go uncounted: samples overwritten in a keep-last-8 reader history
        # before they were taken (the plant takes every 5 ms, the rogue writes
        # 2 commands for drone 2 every 20 ms beside drone 2's own 4), which
        # needs a stall of the reader. The bound allows 2 % of them.
        plant_sent = (w["nan_command"] + w["wrong_run_command"] + w["unknown_id_command"]
                      + w["bad_acoustic"])
        rejected = s["rejected_samples"]
        self.assertGreaterEqual(rejected["plant"], math.floor(0.98 * plant_sent), (rejected, w))
        # Nothing else of the run was rejected there: at most what the rogue sent.
        self.assertLessEqual(rejected["plant"], plant_sent, (rejected, w))
        # The supervisor got nothing from the rogue (it writes no telemetry or status).
        self.assertEqual(rejected["supervisor"], 0, rejected)
        # Drone 3: its count comes with its telemetry (the last sample of the
        # run carries the total), the same 2 % allowance for its reader.
        drone_sent = w["nan_measurement"] + w["fast_measurement"] + w["wrong_run_measurement"]
        drone = {d["id"]: d for d in s["drones"]}
        self.assertGreaterEqual(drone[3]["rejected_samples"], math.floor(0.98 * drone_sent),
                                (drone[3], w))
        self.assertLessEqual(drone[3]["rejected_samples"], drone_sent, (drone[3], w))
        for i in (1, 2):
            self.assertEqual(drone[i]["rejected_samples"], 0, drone[i])

        # Logged, rate-limited: the first 3 of each reason, then every 1000th.
        plant_log = self.read_log("plant.log")
        for reason in PLANT_REASONS:
            self.assertIn(f"rejected: {reason}", plant_log, reason)
        lines = [ln for ln in plant_log.splitlines() if "rejected" in ln]
        # The plant's reasons: non-finite (nan_command), of another run
        # (wrong_run_command), unknown id, out of range (bad_acoustic).
        per_reason = (w["nan_command"], w["wrong_run_command"], w["unknown_id_command"],
                      w["bad_acoustic"])
        allowed = sum(3 + n // 1000 for n in per_reason)
        self.assertLessEqual(len(lines), allowed, "\n".join(lines[:20]))
        self.assertLess(len(lines), plant_sent / 10)  # not flooded
        for reason in PLANT_REASONS:
            n = sum(1 for ln in lines if f"rejected: {reason}" in ln)
            self.assertLessEqual(n, 3 + max(per_reason) // 1000, reason)
        drone3_log = self.read_log("drone-3.log")
        self.assertIn("measurement rejected: non-finite", drone3_log)
        self.assertIn("measurement rejected: out of range", drone3_log)
        self.assertIn("measurement rejected: of another run", drone3_log)
        drone3_lines = [ln for ln in drone3_log.splitlines() if "measurement rejected" in ln]
        self.assertLessEqual(len(drone3_lines), sum(3 + n // 1000 for n in (
            w["nan_measurement"], w["fast_measurement"], w["wrong_run_measurement"])))

        # Never reached the integrator or the controller: no NaN in drone 2's
        # applied thrust nor in anything drone 3's controller produced.
        with open(run / "telemetry.csv") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 3 * 4000)
        for row in rows:
            if row["id"] == "2":
                for col in APPLIED_COLUMNS:
                    self.assertNotIn("nan", row[col].lower(), (row["t_s"], col))
            if row["id"] == "3":
                for col in CONTROLLER_COLUMNS + APPLIED_COLUMNS:
                    self.assertNotIn("nan", row[col].lower(), (row["t_s"], col))
        closest = min(min(d) for d in pair_distances(run).values())
        self.assertGreater(closest, D_IN)
        self.assertGreater(s["min_pair_distance_m"], D_IN)

        # The oversized measurement (33 neighbours, bound 32): Cyclone's
        # serialiser refuses it in dds_write, so nothing left the rogue
        # (drone 3 counted no "oversized").
        o = r["oversized"]
        self.assertTrue(o["attempted"], o)
        self.assertLess(o["write_rc"], 0, o)
        self.assertTrue(o["refused_by_writer"], o)
        self.assertNotIn("rejected: oversized", drone3_log)


class ForgedEnd(ShoalTestCase):
    def test_a_dispose_from_another_drones_partition_loses_nobody(self) -> None:
        """Only a drone's own writer may end its instance: drone 2's partition
        disposing drone 3's command and status instances is rejected, and
        nobody is declared lost."""
        scenario = scenario_variant(FORMATION, self.out / "formation-30s.yaml",
                                    {"duration_s:": "duration_s: 30"})
        run = self.out / "run"
        self.plant()
        for i in (1, 2, 3):
            self.drone(i)
        sup = self.supervisor(scenario, run, "--clock", "realtime", "--rate", str(RATE))
        self.wait_for_text(run / "events.log", " start\n", 30)
        rogue = subprocess.Popen([str(ROGUE), "--domain", str(self.domain), "--seconds", "5",
                                  "--command-partition", "drone/2", "--claim-id", "3",
                                  "--dispose"], env=self.env, text=True, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE)
        self.procs.append(rogue)
        out, err = rogue.communicate(timeout=60)
        self.assertEqual(rogue.returncode, 0, err)
        r = json.loads(out.strip().splitlines()[-1])
        self.assertGreater(r["disposed"], 200, r)
        self.assertEqual(self.wait(sup, 120), 0, self.read_log("supervisor.log"))
        s = summary(run)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(s["faults"]["lost_drones"], [])
        self.assertEqual(s["lost_drones"], 0)
        self.assertNotIn("drone 3 lost", self.read_log("plant.log"))
        # Rejected as coming from the wrong partition, on both ends: more than
        # the forged writes alone, so the forged ends were rejected too.
        print(f"\nforged ends: rogue wrote {r['commands_written']} commands and "
              f"{r['statuses_written']} statuses, disposed {r['disposed']} times; rejected: "
              f"plant {s['rejected_samples']['plant']}, supervisor "
              f"{s['rejected_samples']['supervisor']}")
        self.assertGreater(s["rejected_samples"]["plant"], r["commands_written"])
        self.assertGreater(s["rejected_samples"]["supervisor"], r["statuses_written"])
        self.assertIn("command for drone 3 written in drone 2's partition rejected",
                      self.read_log("plant.log"))
