# SPDX-License-Identifier: Apache-2.0
"""Faults injected into real runs, one test per row of the fault table (docs/faults.md).

Each test kills or stalls a real process mid-run and asserts the bounded
detection time (from the process logs' wall-clock stamps), the state the
swarm ends in, the metrics after the fault and a complete run folder whose
summary lists the events with their times. The measured times are printed
(`detected after ... s`) so a run of these tests gives the numbers of docs/faults.md.
"""

from __future__ import annotations

import csv
import datetime
import math
import re
import signal
import time
import unittest
from pathlib import Path

from shoal_system import SCENARIOS, ShoalTestCase, scenario_variant, summary

FORMATION = SCENARIOS / "paper-formation.yaml"
FORMATION_CA = SCENARIOS / "paper-formation-ca.yaml"  # collision avoidance on, d_in 4 m
LEASE_S = 0.5
# Detection within the lease, plus scheduling slack on a loaded 2-core machine.
DETECT_BOUND_S = LEASE_S + 1.0
STAMP = re.compile(r"^\[(\d\d):(\d\d):(\d\d)\.(\d\d\d)\]")


def time_of_day(t: float) -> float:
    d = datetime.datetime.fromtimestamp(t)
    return d.hour * 3600 + d.minute * 60 + d.second + d.microsecond * 1e-6


def logged_at(path: Path, text: str, since: float | None = None) -> float | None:
    """Wall-clock time of day (s) of the first log line containing `text`
    (at or after the time of day `since`, when given)."""
    if not path.is_file():
        return None
    for line in path.read_text(errors="replace").splitlines():
        if text in line:
            m = STAMP.match(line)
            if m:
                h, mi, s, ms = (int(g) for g in m.groups())
                at = h * 3600 + mi * 60 + s + ms * 1e-3
                # After `since` (modulo midnight; the log has ms resolution).
                if since is None or (at - since + 0.001) % 86400.0 < 43200.0:
                    return at
    return None


def after(t0_tod: float, t_tod: float | None) -> float:
    assert t_tod is not None
    return (t_tod - t0_tod) % 86400.0


def rows_by_id(run: Path) -> dict[int, list[dict]]:
    out: dict[int, list[dict]] = {}
    with open(run / "telemetry.csv") as f:
        for row in csv.DictReader(f):
            out.setdefault(int(row["id"]), []).append(row)
    return out


def distance(a: dict, b: dict) -> float:
    return math.dist((float(a["x"]), float(a["y"])), (float(b["x"]), float(b["y"])))


def with_faults(src: Path, dst: Path, faults: str, duration: float | None = None) -> Path:
    """A copy of a shipped scenario with a faults section (and a duration)."""
    text = src.read_text()
    if duration is not None:
        text = re.sub(r"^duration_s:.*$", f"duration_s: {duration}", text, flags=re.M)
    dst.write_text(text + f"faults: {faults}\n")
    return dst


class Failsafes(ShoalTestCase):
    def start_all(self, ids=(1, 2, 3), plant_args=(), drone_args=()):
        self.plant(*plant_args)
        return {i: self.drone(i, *drone_args) for i in ids}

    def started(self, run: Path) -> None:
        self.wait_for_text(run / "events.log", " start\n", 30)

    def assert_run_folder(self, run: Path, drones: int) -> dict:
        s = summary(run)
        text = (run / "telemetry.csv").read_text()
        self.assertTrue(text.endswith("\n"), "telemetry.csv ends in the middle of a row")
        self.assertTrue((run / "scene.json").is_file())
        self.assertTrue((run / "events.log").is_file())
        for e in s["events"]:
            self.assertEqual(set(e), {"t_s", "wall_s", "what"})
            self.assertGreaterEqual(e["wall_s"], 0.0)
        self.assertEqual(len(s["drones"]), drones)
        return s

    def event(self, s: dict, text: str) -> dict:
        for e in s["events"]:
            if text in e["what"]:
                return e
        self.fail(f"no event {text!r} in {[e['what'] for e in s['events']]}")

    def test_a_killed_follower_is_lost_within_the_lease(self) -> None:
        run = self.out / "run"
        drones = self.start_all()
        sup = self.supervisor(FORMATION_CA, run)
        self.started(run)
        time.sleep(0.5)
        drones[3].kill()
        t_kill = time_of_day(time.time())
        rc = self.wait(sup, 120)
        self.assertEqual(rc, 4, self.read_log("supervisor.log"))
        plant_seen = after(t_kill, logged_at(self.out / "plant.log",
                                             "drone 3 lost: its command writer lost liveliness"))
        sup_seen = after(t_kill, logged_at(self.out / "supervisor.log", "drone 3 lost liveliness"))
        print(f"\nkilled follower: plant detected after {plant_seen:.3f} s, supervisor after "
              f"{sup_seen:.3f} s")
        self.assertLess(plant_seen, DETECT_BOUND_S)
        self.assertLess(sup_seen, DETECT_BOUND_S)

        s = self.assert_run_folder(run, 3)
        self.assertEqual(s["result"], "degraded")
        self.assertIn("drone(s) 3 lost", s["reason"])
        self.assertEqual(s["faults"]["lost_drones"], [3])
        self.assertEqual(s["faults"]["cut_off_from_reference"], [])
        self.assertLessEqual(s["misses"], 1)  # the lease ends the wait, not 3 step time-outs
        self.assertEqual(s["collisions"], 0)
        lost = self.event(s, "drone 3 lost liveliness")
        self.assertGreater(lost["t_s"], 0.0)
        self.event(s, "the sensing graph still reaches every live drone (lost: 3)")
        # The others flew the whole mission; the dead drone is in the record to
        # the end (ground truth only, thrust off) and nobody came closer than
        # d_in to anybody, the drifting hull included.
        rows = rows_by_id(run)
        self.assertAlmostEqual(s["sim_time_s"], 219.99, places=6)
        self.assertEqual(len(rows[3]), len(rows[1]))
        self.assertEqual(rows[3][-1]["mode"], "256")
        self.assertEqual(float(rows[3][-1]["tau_applied_x"]), 0.0)
        d_in = 4.0
        closest = min(distance(rows[i][k], rows[j][k]) for k in range(len(rows[1]))
                      for i, j in ((1, 2), (1, 3), (2, 3)) if float(rows[1][k]["t_s"]) > 1.0)
        print(f"killed follower: closest pair after the start {closest:.2f} m (d_in {d_in} m)")
        self.assertGreater(closest, d_in)
        # 1 and 2 converge again to their side of the triangle: |d1 - d2| = 10 m.
        tail = [distance(a, b) for a, b in zip(rows[1], rows[2]) if float(a["t_s"]) > 190.0]
        self.assertLess(max(abs(x - 10.0) for x in tail), 0.3)
        for i in (1, 2):
            self.assertEqual(self.wait(drones[i], 30), 0)

    def test_the_leader_killed_hands_over_to_its_successor(self) -> None:
        run = self.out / "run"
        # The dead leader's hull lies ahead of the formation: the sonar reports
        # it to the successor, whose detour may take the formation around it;
        # the followers' collision avoidance keeps them off it.
        with_detour = scenario_variant(FORMATION_CA, self.out / "detour.yaml", {
            "obstacle_avoidance:":
            "obstacle_avoidance: {enabled: true, r_in: 12, clearance: 3.3, ramp_length: 6}"})
        scenario = with_faults(with_detour, self.out / "succession.yaml",
                               "{leader_successors: [2]}")
        drones = self.start_all()
        # Realtime x10, killed at about t = 34 s: the hull is then left right
        # in front of drone 3's slot (the hardest case for the followers).
        sup = self.supervisor(scenario, run, "--clock", "realtime", "--rate", "10")
        self.started(run)
        time.sleep(3.4)
        drones[1].kill()
        t_kill = time_of_day(time.time())
        rc = self.wait(sup, 120)
        self.assertEqual(rc, 4, self.read_log("supervisor.log"))
        detected = after(t_kill, logged_at(self.out / "plant.log", "drone 1 lost"))
        took = after(t_kill, logged_at(self.out / "drone-2.log", "takes over the reference"))
        print(f"\nkilled leader: plant detected after {detected:.3f} s, drone 2 took over after "
              f"{took:.3f} s ({took - detected:.3f} s after detection)")
        self.assertLess(detected, DETECT_BOUND_S)
        self.assertLess(took - detected, 1.0)
        self.assertIn("drone 2 leads now", self.read_log("plant.log"))

        s = self.assert_run_folder(run, 3)
        self.assertEqual(s["result"], "degraded", s["reason"])
        self.assertIn("drone 2 led after a hand-over", s["reason"])
        self.assertEqual(s["faults"]["handovers"], 1)
        self.assertEqual(s["faults"]["leader"], 2)
        self.assertEqual(s["faults"]["lost_drones"], [1])
        self.event(s, "the leader (drone 1) is lost: drone 2 is its successor")
        hand = self.event(s, "hand-over: drone 2 leads in place of drone 1")
        lost = self.event(s, "drone 1 lost liveliness")
        self.assertLess(hand["wall_s"] - lost["wall_s"], 1.0)
        self.assertEqual(s["collisions"], 0)
        # The formation goes on: drone 2 tracks the reference at its own
        # offset (small consensus error), drone 3 keeps its side to drone 2.
        rows = rows_by_id(run)
        # (A realtime drone not scheduled in time skips a step: that row is
        # the truth alone, mode 256, and carries no controller state.)
        late_all = [r for r in rows[2] if float(r["t_s"]) > 190.0]
        late = [r for r in late_all if r["mode"] != "256"]
        self.assertGreater(len(late), 0.9 * len(late_all), "drone 2's telemetry is missing")
        worst_e = max(math.hypot(float(r["e_x"]), float(r["e_y"])) for r in late)
        print(f"killed leader: drone 2's consensus error over the last 30 s <= {worst_e:.3f} m")
        self.assertLess(worst_e, 0.5)
        self.assertTrue(all(int(r["mode"]) & 128 for r in late), "drone 2 does not lead")
        tail = [distance(a, b) for a, b in zip(rows[2], rows[3]) if float(a["t_s"]) > 190.0]
        self.assertLess(max(abs(x - 10.0) for x in tail), 0.3)
        for i in (2, 3):
            self.assertEqual(self.wait(drones[i], 30), 0)

    def test_the_leader_killed_without_a_successor_says_who_is_cut_off(self) -> None:
        run = self.out / "run"
        scenario = scenario_variant(FORMATION, self.out / "short.yaml",
                                    {"duration_s:": "duration_s: 60"})
        drones = self.start_all()
        sup = self.supervisor(scenario, run)
        self.started(run)
        time.sleep(0.3)
        drones[1].kill()
        rc = self.wait(sup, 120)
        self.assertEqual(rc, 3, self.read_log("supervisor.log"))
        s = self.assert_run_folder(run, 3)
        self.assertEqual(s["result"], "failed")
        self.assertIn("drone(s) 2, 3 cut off from the reference after the loss of 1", s["reason"])
        self.assertEqual(s["faults"]["cut_off_from_reference"], [2, 3])
        self.event(s, "the leader (drone 1) is lost and no successor is left")
        self.event(s, "drone(s) 2, 3 can no longer reach the reference (lost: 1)")
        self.assertIn("nobody has the reference", self.read_log("plant.log"))

    def test_a_killed_plant_puts_the_drones_in_failsafe_within_the_lease(self) -> None:
        run = self.out / "run"
        drones = self.start_all()
        plant = self.procs[0]
        sup = self.supervisor(FORMATION, run, "--clock", "realtime", "--stall-timeout-s", "5")
        self.started(run)
        time.sleep(1.5)
        plant.kill()
        t_kill = time_of_day(time.time())
        rc = self.wait(sup, 30)
        self.assertEqual(rc, 3)
        worst = 0.0
        for i in drones:
            seen = after(t_kill, logged_at(self.out / f"drone-{i}.log",
                                           "the plant lost liveliness: zero thrust"))
            worst = max(worst, seen)
        sup_seen = after(t_kill, logged_at(self.out / "supervisor.log",
                                           "the plant lost liveliness"))
        print(f"\nkilled plant: every drone in failsafe after <= {worst:.3f} s, supervisor "
              f"after {sup_seen:.3f} s")
        self.assertLess(worst, DETECT_BOUND_S)
        self.assertLess(sup_seen, DETECT_BOUND_S)
        s = self.assert_run_folder(run, 3)
        self.assertEqual(s["result"], "failed")
        self.assertIn("plant", s["reason"])
        self.assertGreater(s["sim_time_s"], 0.5)
        events = (run / "events.log").read_text()
        for i in drones:
            self.assertIn(f"drone {i}: FAILSAFE (the plant lost liveliness: zero thrust)", events)
        for i, d in drones.items():
            self.assertEqual(self.wait(d, 30), 0, f"drone {i} did not stop on STOP")

    def kill_supervisor_and_attach(self, scenario: Path, gap_s: float, kill_after_s: float = 2.0):
        """Kills the supervisor `kill_after_s` into a realtime x5 run, attaches
        a new one after `gap_s`; returns (drones, plant, new supervisor, kill time)."""
        drones = self.start_all(plant_args=("--stop-timeout-s", "10"))
        plant = self.procs[0]
        sup = self.supervisor(scenario, self.out / "run", "--clock", "realtime", "--rate", "5")
        self.started(self.out / "run")
        time.sleep(kill_after_s)
        sup.kill()
        t_kill = time_of_day(time.time())
        time.sleep(gap_s)
        attached = self.supervisor(scenario, self.out / "attached", "--attach", "--clock",
                                   "realtime", "--rate", "5", log="supervisor-attached.log")
        return drones, plant, attached, t_kill

    def test_a_killed_supervisor_the_mission_goes_on_and_a_new_one_attaches(self) -> None:
        scenario = scenario_variant(FORMATION, self.out / "short.yaml",
                                    {"duration_s:": "duration_s: 40"})
        drones, plant, attached, t_kill = self.kill_supervisor_and_attach(scenario, 1.0)
        self.assertEqual(self.wait(attached, 60), 0, self.read_log("supervisor-attached.log"))
        seen = max(after(t_kill, logged_at(self.out / f"drone-{i}.log",
                                           "the supervisor lost liveliness: the mission goes on"))
                   for i in drones)
        print(f"\nkilled supervisor: every drone knew after <= {seen:.3f} s")
        self.assertLess(seen, DETECT_BOUND_S)
        plant_seen = after(t_kill, logged_at(self.out / "plant.log", "the supervisor is gone"))
        print(f"killed supervisor: the plant knew after {plant_seen:.3f} s")
        self.assertLess(plant_seen, DETECT_BOUND_S)
        self.assertIn("its run control lost liveliness): the run goes on",
                      self.read_log("plant.log"))
        s = self.assert_run_folder(self.out / "attached", 3)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertGreater(s["attached_at_step"], 0)
        self.assertAlmostEqual(s["sim_time_s"], 39.99, places=6)
        # The writers' histories (2048 samples) reach back before the attach:
        # nothing of the last 20 s before it is lost, the gap included.
        rows = rows_by_id(self.out / "attached")
        first = min(int(r["step"]) for r in rows[1])
        print(f"killed supervisor: attached at step {s['attached_at_step']}, recorded from step "
              f"{first}")
        self.assertLess(first, s["attached_at_step"] - 400)
        self.assertEqual(max(int(r["step"]) for r in rows[1]), 3999)
        # A realtime drone that was not scheduled in time skips a step (its
        # measurement is replaced by the next one) and writes no telemetry
        # for it. Every measurement a drone used from its first recorded
        # step on is in the recording: only those before it (pushed out of
        # its writer's history before the new supervisor's reader matched)
        # can be missing.
        used = {d["id"]: d["measurements"] for d in s["drones"]}
        for i, r in rows.items():
            steps = [int(x["step"]) for x in r if x["mode"] != "256"]
            self.assertTrue(steps, f"drone {i}: no telemetry recorded at all")
            print(f"killed supervisor: drone {i} recorded from step {min(steps)}, "
                  f"{used[i]} measurements used, {len(steps)} recorded")
            self.assertLess(min(steps), s["attached_at_step"] - 400, f"drone {i}")
            self.assertLessEqual(len(steps), used[i], f"drone {i}")
            self.assertLessEqual(used[i] - len(steps), min(steps),
                                 f"drone {i}: {used[i]} measurements used, {len(steps)} recorded "
                                 f"from step {min(steps)}; "
                                 + (self.out / "attached" / "events.log").read_text())
        self.assertEqual(self.wait(plant, 30), 0)
        for i, d in drones.items():
            self.assertEqual(self.wait(d, 30), 0, f"drone {i}")

    def test_hold_policy_the_leader_holds_until_a_supervisor_is_back(self) -> None:
        scenario = with_faults(FORMATION, self.out / "hold.yaml", "{on_supervisor_loss: hold}",
                               duration=70)
        # Killed at about t = 40 s (the formation has converged), 15 s of
        # hold: within the 20 s the writers' histories give the new supervisor.
        drones, plant, attached, _ = self.kill_supervisor_and_attach(scenario, 3.0, 8.0)
        self.assertEqual(self.wait(attached, 60), 0, self.read_log("supervisor-attached.log"))
        self.assertIn("holding the reference (policy hold)", self.read_log("drone-1.log"))
        self.assertIn("a supervisor is back", self.read_log("drone-1.log"))
        rows = rows_by_id(self.out / "attached")[1]
        held = [r for r in rows if int(r["mode"]) & 64]
        self.assertTrue(held, "the leader never held the reference")
        t_held = [float(r["t_s"]) for r in held]
        print(f"\nhold policy: the leader held from {min(t_held):.2f} s to {max(t_held):.2f} s")
        self.assertGreater(max(t_held) - min(t_held), 10.0)
        # Standing still by the end of the hold, and on its way again after.
        end = [r for r in held if float(r["t_s"]) > max(t_held) - 1.0]
        speed = max(math.hypot(float(r["u"]), float(r["v"])) for r in end)
        self.assertLess(speed, 0.05)
        later = [r for r in rows if float(r["t_s"]) > max(t_held) + 8.0]
        self.assertTrue(later)
        self.assertGreater(max(math.hypot(float(r["u"]), float(r["v"])) for r in later), 0.15)
        self.assertEqual(self.wait(plant, 30), 0)
        for i, d in drones.items():
            self.assertEqual(self.wait(d, 30), 0, f"drone {i}")

    def test_a_stalled_plant_makes_the_drones_stale_then_they_resume(self) -> None:
        run = self.out / "run"
        scenario = scenario_variant(FORMATION, self.out / "short.yaml",
                                    {"duration_s:": "duration_s: 15"})
        drones = self.start_all()
        plant = self.procs[0]
        sup = self.supervisor(scenario, run, "--clock", "realtime")
        self.started(run)
        time.sleep(3.0)
        t_stop = time_of_day(time.time())
        plant.send_signal(signal.SIGSTOP)
        time.sleep(0.2)  # well inside the 500 ms lease: stale, not lost
        plant.send_signal(signal.SIGCONT)
        self.assertEqual(self.wait(sup, 60), 0, self.read_log("supervisor.log"))
        worst = 0.0
        for i in drones:
            seen = after(t_stop, logged_at(self.out / f"drone-{i}.log", "no measurement for",
                                           since=t_stop))
            worst = max(worst, seen)
            back = logged_at(self.out / f"drone-{i}.log", "fresh data again", since=t_stop + seen)
            self.assertIsNotNone(back, f"drone {i} never resumed")
        print(f"\nstalled plant: every drone stale after <= {worst:.3f} s (limit 3 periods, "
              f"0.030 s)")
        self.assertLess(worst, 0.25)
        s = self.assert_run_folder(run, 3)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(s["collisions"], 0)
        # The summary's events: each drone STALE at the stall (about 3 s into
        # the run), then RUNNING again.
        for i in drones:
            stale = [e for e in s["events"]
                     if e["what"].startswith(f"drone {i}: STALE (no measurement for")]
            self.assertTrue(any(2.0 < e["t_s"] < 6.0 for e in stale), stale)
            self.event(s, f"drone {i}: RUNNING (fresh data again)")


if __name__ == "__main__":
    unittest.main()
