# SPDX-License-Identifier: Apache-2.0
"""Dead peers, interrupts, concurrent runs and bad input: each has a defined outcome."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
import unittest

from shoal_system import (LAUNCHER, SCENARIOS, ShoalTestCase, alive_pids, interrupt,
                          scenario_variant, summary)

COMPLETE = SCENARIOS / "paper-complete.yaml"
FORMATION = SCENARIOS / "paper-formation.yaml"


def assert_csv_whole(test: unittest.TestCase, path) -> int:
    """Every row of telemetry.csv complete (nothing half-written); returns the row count."""
    text = path.read_text()
    test.assertTrue(text.endswith("\n"), "telemetry.csv ends in the middle of a row")
    rows = list(csv.reader(text.splitlines()))
    width = len(rows[0])
    for k, row in enumerate(rows):
        test.assertEqual(len(row), width, f"row {k} has {len(row)} fields")
    return len(rows) - 1


class Faults(ShoalTestCase):
    def start_all(self, ids=(1, 2, 3), plant_args=(), drone_args=()):
        self.plant(*plant_args)
        return {i: self.drone(i, *drone_args) for i in ids}

    def test_supervisor_fails_fast_when_a_drone_never_appears(self) -> None:
        self.start_all(ids=(1, 2))
        t0 = time.monotonic()
        sup = self.supervisor(FORMATION, self.out / "run", "--ready-timeout-s", "3")
        rc = self.wait(sup, 30)
        elapsed = time.monotonic() - t0
        log = self.read_log("supervisor.log")
        self.assertNotEqual(rc, 0)
        self.assertLess(elapsed, 15.0, "the supervisor took too long to give up")
        # It names who is missing (and only who is missing), in the log and
        # in the run folder, and everyone else goes home.
        s = summary(self.out / "run")
        self.assertEqual(s["result"], "failed")
        self.assertIn("drone 3 never appeared", s["reason"])
        self.assertNotIn("drone 1", s["reason"])
        self.assertNotIn("drone 2", s["reason"])
        self.assertNotIn("plant", s["reason"].split("never appeared")[0])
        self.assertIn(s["reason"], log)
        self.assertIsNone(s["min_pair_distance_m"])  # nothing flown, nothing made up
        for p in self.procs:
            self.wait(p, 30)

    def test_a_stalled_drone_gets_zero_thrust_then_flies_on(self) -> None:
        # Realtime at x5: 1 s of wall time is 5 s of run time, far past the
        # plant's 0.5 s thrust time-out.
        scenario = scenario_variant(FORMATION, self.out / "short.yaml", {"duration_s:":
                                                                          "duration_s: 30"})
        drones = self.start_all()
        sup = self.supervisor(scenario, self.out / "run", "--clock", "realtime", "--rate", "5")
        self.wait_for_text(self.out / "run" / "events.log", " start\n", 30)
        time.sleep(1.0)
        drones[2].send_signal(signal.SIGSTOP)
        time.sleep(1.0)
        drones[2].send_signal(signal.SIGCONT)
        # A 1 s stall outlasts the 500 ms lease: lost, then back (degraded, exit 4).
        self.assertEqual(self.wait(sup, 60), 4, self.read_log("supervisor.log"))
        plant_log = self.read_log("plant.log")
        self.assertIn("no command from drone 2 for 0.500 s: its thrust is zero until it answers "
                      "(time-out 1 of this run)", plant_log)
        self.assertIn("drone 2 answers again", plant_log)
        s = summary(self.out / "run")
        self.assertEqual(s["result"], "degraded", s["reason"])
        self.assertIn("1 drone(s) back after a stall", s["reason"])
        self.assertEqual(s["faults"]["lost_drones"], [])
        self.assertEqual(s["faults"]["returns"], 1)
        # In the telemetry: a stretch of at least 3 s of run time in which
        # drone 2's applied thrust is exactly zero, and thrust again after it.
        with open(self.out / "run" / "telemetry.csv") as f:
            rows = [r for r in csv.DictReader(f) if r["id"] == "2"]
        zero = [float(r["t_s"]) for r in rows
                if all(float(r[f"tau_applied_{a}"]) == 0.0 for a in ("x", "y", "n"))]
        self.assertGreater(len(zero), 300, "no zero-thrust stretch")
        self.assertGreater(max(zero) - min(zero), 3.0)
        after = [r for r in rows if float(r["t_s"]) > max(zero) + 1.0]
        self.assertTrue(after and any(float(r["tau_applied_x"]) != 0.0 for r in after))
        self.assertEqual(summary(self.out / "run")["collisions"], 0)

    def test_a_signal_to_the_plant_is_an_interruption(self) -> None:
        self.start_all()
        plant = self.procs[0]
        sup = self.supervisor(FORMATION, self.out / "run", "--clock", "realtime")
        self.wait_for_text(self.out / "run" / "events.log", " start\n", 30)
        time.sleep(1.0)
        interrupt(plant)
        self.assertEqual(self.wait(sup, 30), 130, self.read_log("supervisor.log"))
        s = summary(self.out / "run")
        self.assertEqual(s["result"], "interrupted")
        self.assertEqual(s["reason"], "interrupted: the plant was stopped by a signal")
        self.assertIn("plant: state 6 (interrupted)", (self.out / "run" / "events.log").read_text())
        self.assertGreater(assert_csv_whole(self, self.out / "run" / "telemetry.csv"), 3 * 50)

    def test_ctrl_c_keeps_what_was_recorded_and_leaves_no_process(self) -> None:
        run = self.out / "run"
        launcher = subprocess.Popen(
            [sys.executable, str(LAUNCHER), str(FORMATION), "--out", str(run), "--domain",
             str(self.domain), "--bin-dir", str(self.bin), "--no-plot", "--quiet", "--clock",
             "realtime"], env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        self.procs.append(launcher)
        self.wait_for_text(run / "events.log", " start\n", 30)
        time.sleep(2.0)
        interrupt(launcher)
        rc = self.wait(launcher, 30)
        output = launcher.stdout.read().decode(errors="replace")
        self.assertEqual(rc, 130, output)
        s = summary(run)
        self.assertEqual(s["result"], "interrupted")
        self.assertGreater(s["sim_time_s"], 1.0)
        rows = assert_csv_whole(self, run / "telemetry.csv")
        self.assertGreaterEqual(rows, 3 * 100)
        self.assertEqual(alive_pids(f"shoal-.* --domain {self.domain} "), [],
                         "a process outlived the launcher")

    def test_two_runs_on_one_domain_do_not_mix(self) -> None:
        short = scenario_variant(FORMATION, self.out / "short.yaml", {"duration_s:": "duration_s: 20"})
        self.start_all()
        a = self.supervisor(short, self.out / "a", "--clock", "realtime", "--rate", "2",
                            log="supervisor-a.log")
        self.wait_for_text(self.out / "a" / "events.log", " start\n", 30)
        time.sleep(1.0)
        # A second supervisor on the same domain finds nobody free for its run.
        b = self.supervisor(short, self.out / "b", "--ready-timeout-s", "3",
                            log="supervisor-b.log")
        self.assertNotEqual(self.wait(b, 30), 0)
        sb = summary(self.out / "b")
        self.assertIn("not ready for this run", sb["reason"])
        self.assertNotIn("never appeared", sb["reason"])
        for name in ("plant", "drone 1", "drone 2", "drone 3"):
            self.assertIn(name, sb["reason"])
        # ... and the first run is untouched by it.
        self.assertEqual(self.wait(a, 60), 0, self.read_log("supervisor-a.log"))
        sa = summary(self.out / "a")
        self.assertEqual(sa["result"], "ok")
        self.assertAlmostEqual(sa["sim_time_s"], 19.99, places=6)
        self.assertIn("CONFIGURE ignored", self.read_log("drone-1.log"))
        for p in self.procs:
            self.wait(p, 30)


class BadInput(ShoalTestCase):
    """Bad flags and bad files: a clear message naming what is wrong, never a crash or hang."""

    def run_cmd(self, argv, timeout=20) -> subprocess.CompletedProcess:
        r = subprocess.run([str(a) for a in argv], env=self.env, capture_output=True, text=True,
                           timeout=timeout, check=False)
        self.assertGreater(r.returncode, 0, r.stdout + r.stderr)  # an error, not a signal
        return r

    def test_scenario_with_an_unknown_key(self) -> None:
        bad = scenario_variant(FORMATION, self.out / "bad.yaml", {"seed:": "sede: 1"})
        r = self.run_cmd([self.bin / "shoal-supervisor", bad, "--out", self.out / "run",
                          "--domain", self.domain])
        self.assertEqual(r.returncode, 2)
        self.assertIn("bad.yaml:5", r.stderr)
        self.assertIn("sede", r.stderr)

    def test_truncated_scenario_through_the_launcher(self) -> None:
        text = FORMATION.read_text()
        cut = self.out / "cut.yaml"
        cut.write_text(text[: text.index("graph:") + 12])
        r = self.run_cmd([sys.executable, LAUNCHER, cut, "--out", self.out / "run",
                          "--domain", self.domain, "--bin-dir", self.bin])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("cut.yaml", r.stderr)
        self.assertFalse((self.out / "run" / "logs").exists(), "processes were started anyway")

    def test_non_finite_value_in_a_scenario(self) -> None:
        bad = scenario_variant(FORMATION, self.out / "nan.yaml", {"duration_s:": "duration_s: .nan"})
        r = self.run_cmd([self.bin / "shoal-supervisor", bad, "--print-vehicles"])
        self.assertIn("duration_s", r.stderr)

    def test_missing_scenario_file(self) -> None:
        r = self.run_cmd([self.bin / "shoal-supervisor", self.out / "nope.yaml", "--out",
                          self.out / "run"])
        self.assertIn("nope.yaml", r.stderr)

    def test_bad_flags(self) -> None:
        r = self.run_cmd([self.bin / "shoal-drone", "--id", "0"])
        self.assertIn("--id", r.stderr)
        r = self.run_cmd([self.bin / "shoal-drone", "--id", "two"])
        self.assertIn("--id", r.stderr)
        r = self.run_cmd([self.bin / "shoal-plant", "--domain", "999"])
        self.assertIn("--domain", r.stderr)
        r = self.run_cmd([self.bin / "shoal-supervisor", FORMATION, "--out", self.out / "run",
                          "--clock", "sometimes"])
        self.assertIn("--clock", r.stderr)
        r = self.run_cmd([sys.executable, LAUNCHER, FORMATION, "--domain", "500"])
        self.assertIn("--domain 500", r.stderr)

    # -- the DDS configuration: checked by the launcher before anything starts --
    def launcher_module(self):
        """deploy/launch.py as a module (its check_dds_config)."""
        import importlib
        deploy = str(LAUNCHER.parent)
        if deploy not in sys.path:
            sys.path.insert(0, deploy)
        return importlib.import_module("launch")

    def launch_refused(self, *args) -> subprocess.CompletedProcess:
        """The launcher with a bad DDS configuration: status 2, only its own
        one-line messages, and nothing started (no run folder, no logs)."""
        r = self.run_cmd([sys.executable, LAUNCHER, FORMATION, "--out", self.out / "run",
                          "--domain", self.domain, "--bin-dir", self.bin, *args])
        self.assertEqual(r.returncode, 2, r.stderr)
        lines = r.stderr.splitlines()
        self.assertTrue(lines, "no message")
        for line in lines:
            self.assertTrue(line.startswith("shoal-launch: "), line)
        self.assertFalse((self.out / "run").exists(), "processes were started anyway")
        return r

    def test_truncated_dds_config(self) -> None:
        text = (LAUNCHER.parent / "cyclonedds-loopback.xml").read_text()
        cut = text[: text.index("<NackDelay>")]
        (self.out / "cut.xml").write_text(cut)
        r = self.launch_refused("--dds-config", self.out / "cut.xml")
        end_line, end_column = cut.count("\n") + 1, len(cut.split("\n")[-1]) + 1
        self.assertIn(f"cut.xml:{end_line}:{end_column}: not well-formed XML: no element found",
                      r.stderr)

    def test_unknown_element_in_dds_config(self) -> None:
        text = (LAUNCHER.parent / "cyclonedds-loopback.xml").read_text()
        line = text[: text.index("<General>")].count("\n") + 1
        typo = self.out / "typo.xml"
        typo.write_text(text.replace("General>", "Genral>"))
        expected = f"typo.xml:{line}: //CycloneDDS/Domain/Genral: unknown element"
        r = self.launch_refused("--dds-config", typo)
        self.assertIn(expected, r.stderr)
        self.assertIn("did you mean General?", r.stderr)
        # The same file from the environment, as the launcher also honours it.
        self.env = dict(self.env, CYCLONEDDS_URI=f"file://{typo}")
        r = self.launch_refused()
        self.assertIn(expected, r.stderr)

    def test_missing_dds_config(self) -> None:
        r = self.launch_refused("--dds-config", self.out / "nope.xml")
        self.assertIn("nope.xml: no such file", r.stderr)

    def test_good_dds_configs_pass_and_cyclone_has_the_last_word(self) -> None:
        import ctypes.util
        launch = self.launcher_module()
        deploy = LAUNCHER.parent
        self.assertEqual(launch.check_dds_config(f"file://{deploy / 'cyclonedds-loopback.xml'}",
                                                 self.domain), [])
        # The one --netns uses (whose interfaces are the emulated hosts').
        self.assertEqual(launch.check_dds_config(f"file://{deploy / 'cyclonedds-network.xml'}",
                                                 self.domain, network_here=False), [])
        if not ctypes.util.find_library("ddsc"):
            self.skipTest("no Cyclone DDS library for python to load")
        # What only Cyclone's own parse finds (a value), with file and line.
        text = (deploy / "cyclonedds-loopback.xml").read_text()
        line = text[: text.index("<SocketReceiveBufferSize")].count("\n") + 1
        bad = self.out / "value.xml"
        bad.write_text(text.replace('max="4MiB"', 'max="4MiBB"'))
        problems = launch.check_dds_config(f"file://{bad}", self.domain)
        self.assertIn(f"{bad}:{line}: //CycloneDDS/Domain/Internal/SocketReceiveBufferSize[@max]: "
                      f"4MiBB: invalid value", problems)


if __name__ == "__main__":
    unittest.main()
