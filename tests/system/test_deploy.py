# SPDX-License-Identifier: Apache-2.0
"""The local launcher's deployment features: drones respawned when they die."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
import unittest

from shoal_system import (LAUNCHER, LONG_LEASE, SCENARIOS, ShoalTestCase, alive_pids,
                          pair_distances, summary)

COMPLETE = SCENARIOS / "paper-complete.yaml"
SIDE_M = 10.0  # the paper triangle's side


class Respawn(ShoalTestCase):
    def start_launcher(self, out, *args: str) -> subprocess.Popen:
        log = open(self.out / "launcher.log", "wb")
        p = subprocess.Popen(
            [sys.executable, str(LAUNCHER), str(COMPLETE), "--out", str(out), "--domain",
             str(self.domain), "--bin-dir", str(self.bin), "--no-plot", "--quiet",
             "--clock", "realtime", "--rate", "10", *args],
            env=self.env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()
        self.procs.append(p)
        return p

    def drone_pid(self, drone_id: int) -> int:
        pids = alive_pids(f"shoal-drone --id {drone_id} --domain {self.domain} ")
        self.assertEqual(len(pids), 1, f"drone {drone_id} processes: {pids}")
        return pids[0]

    def kill_running_drone(self, run, drone_id: int, starts: int) -> None:
        """kill -9 drone_id once its `starts`-th process is flying, 2 s later."""
        log = run / "logs" / f"drone-{drone_id}.log"
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            text = log.read_text(errors="replace") if log.is_file() else ""
            if text.count(": start\n") + text.count("in progress, joining") >= starts:
                break
            time.sleep(0.05)
        else:
            self.fail(f"drone {drone_id} process {starts} never flew:\n{text}")
        time.sleep(2.0)
        os.kill(self.drone_pid(drone_id), signal.SIGKILL)

    def test_a_killed_drone_is_started_again_and_rejoins(self) -> None:
        run = self.out / "run"
        p = self.start_launcher(run, "--respawn", "2")
        self.kill_running_drone(run, 2, 1)
        t_kill = time.time()
        rc = self.wait(p, 120)
        out = self.read_log("launcher.log")
        # Completed degraded (exit 4): a drone was lost for a while.
        self.assertEqual(rc, 4, out)
        self.assertIn("drone 2 ended early (killed by SIGKILL); starting it again in 0.5 s "
                      "(1 of 2)", out)
        self.assertIn("drone 2 was started again 1 time (after killed by SIGKILL)", out)
        log = (run / "logs" / "drone-2.log").read_text()
        # One log, both processes: the second one joined the run in progress.
        self.assertIn("--- shoal-launch: started again (1 of 2) after killed by SIGKILL ---", log)
        second = log.split("started again")[1]
        self.assertIn("in progress, joining disarmed", second)
        self.assertIn("arm requested by the supervisor", second)
        s = summary(run)
        self.assertEqual(s["result"], "degraded", s["reason"])
        self.assertIn("1 drone(s) rejoined", s["reason"])
        self.assertEqual(s["faults"]["rejoins"], 1)
        self.assertEqual(s["faults"]["lost_drones"], [])
        self.assertEqual(s["collisions"], 0)
        # Up disarmed, armed once its data was fresh, then flying again.
        events = (run / "events.log").read_text()
        order = ["drone 2: a new process (restarted)",
                 "drone 2: DISARMED (joined the run in progress, disarmed)",
                 "drone 2: DISARMED (fresh data, ready to arm)",
                 "drone 2: armed after rejoining (fresh data)",
                 "drone 2: RUNNING (armed by the supervisor)"]
        at = [events.find(e) for e in order]
        self.assertTrue(all(a >= 0 for a in at), events)
        self.assertEqual(at, sorted(at), events)
        armed = next(e for e in s["events"] if e["what"] == order[-1])
        restarted = next(e for e in s["events"] if e["what"] == order[0])
        print(f"\nrestarted drone: new process seen {restarted['wall_s']:.2f} s into the run, "
              f"flying again {armed['wall_s'] - restarted['wall_s']:.2f} s later "
              f"(kill at {t_kill:.0f})")
        # With its adaptive state from scratch it takes its slot again: over
        # the last 15 s every side of the triangle is within 0.3 m of 10 m
        # (the formation grows back from 250 s, once its full-size tail is
        # past the narrow area, and is whole again by 285 s; 0.11 m here).
        d = pair_distances(run)
        last = max(d)
        worst = max(abs(x - SIDE_M) for t, xs in d.items() if t > last - 15 for x in xs)
        self.assertLess(worst, 0.3)
        self.assertEqual(alive_pids(f"--domain {self.domain} "), [])

    def test_respawns_are_bounded(self) -> None:
        run = self.out / "run"
        p = self.start_launcher(run, "--respawn", "1")
        self.kill_running_drone(run, 3, 1)
        self.kill_running_drone(run, 3, 2)
        rc = self.wait(p, 120)
        out = self.read_log("launcher.log")
        # The second death is final: reported, and the run completed degraded
        # (the plant zeroes a lost drone's thrust, the others fly on).
        self.assertEqual(rc, 4, out)
        self.assertIn("supervisor exit status 4", out)
        s = summary(run)
        self.assertEqual(s["result"], "degraded", s["reason"])
        self.assertEqual(s["faults"]["lost_drones"], [3])
        self.assertIn("drone 3 ended early (killed by SIGKILL); starting it again in 0.5 s "
                      "(1 of 1)", out)
        self.assertIn("drone 3 ended early (killed by SIGKILL) (no respawns left)", out)
        self.assertEqual(out.count("starting it again"), 1)
        self.assertTrue((run / "summary.json").is_file())
        self.assertEqual(alive_pids(f"--domain {self.domain} "), [])


class LargeSwarm(ShoalTestCase):
    """30 drones, 32 processes on one machine: the launcher's lockstep run is
    the harness's flight (DDS discovery beyond the 9-participant limit of
    unicast loopback, the plant waiting for 30 commands per step)."""

    def test_thirty_drones_in_lockstep_match_the_harness(self) -> None:
        scenario = self.out / "grid-30.yaml"
        r = subprocess.run([sys.executable, str(SCENARIOS.parent / "scripts" / "make_swarm.py"),
                            "--drones", "30", "--shape", "grid", "--duration", "30", "--out",
                            str(scenario)], capture_output=True, text=True, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        run = self.launch(scenario, self.out / "run", *LONG_LEASE, timeout=240)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.harness(scenario, self.out / "harness")
        s, h = summary(self.out / "run"), summary(self.out / "harness")
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(len(s["drones"]), 30)
        self.assertEqual(s["misses"], 0)
        self.assertEqual(s["collisions"], 0)
        self.assertEqual(s["converged_time_s"], h["converged_time_s"])
        self.assert_same_flight(self.out / "run", self.out / "harness")


class SystemdUnit(ShoalTestCase):
    """deploy/systemd/shoal-drone@.service, checked by systemd's own verifier."""

    UNIT = SCENARIOS.parent / "systemd" / "shoal-drone@.service"

    def test_unit_verifies_and_runs_the_drone(self) -> None:
        if not shutil.which("systemd-analyze"):
            self.skipTest("systemd-analyze is not installed")
        text = self.UNIT.read_text()
        self.assertIn("Restart=on-failure", text)
        self.assertIn("ExecStart=/usr/local/bin/shoal-drone --id %i ", text)
        # The installed path, pointed at this build for the check.
        unit = self.out / "shoal-drone@.service"
        unit.write_text(text.replace("/usr/local/bin/shoal-drone", str(self.bin / "shoal-drone")))
        r = subprocess.run(["systemd-analyze", "verify", f"{unit}"], capture_output=True,
                           text=True, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stderr.strip(), "")
        # The command line it runs (the unit's defaults substituted) starts a
        # drone that waits for run control and stops cleanly on KillSignal.
        exec_line = next(l for l in text.splitlines() if l.startswith("ExecStart="))
        argv = (exec_line.removeprefix("ExecStart=").replace("%i", "2")
                .replace("${SHOAL_DOMAIN}", str(self.domain)).replace("$SHOAL_DRONE_ARGS", "")
                .replace("/usr/local/bin/shoal-drone", str(self.bin / "shoal-drone")).split())
        p = self.spawn(argv, "drone.log")
        self.wait_for_text(self.out / "drone.log", "waiting for run control", 20)
        p.send_signal(signal.SIGINT)
        self.assertEqual(self.wait(p, 20), 130)
        self.assertIn("\nSuccessExitStatus=130\n", text)
        self.assertIn("\nKillSignal=SIGINT\n", text)


if __name__ == "__main__":
    unittest.main()
