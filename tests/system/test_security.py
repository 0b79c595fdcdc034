# SPDX-License-Identifier: Apache-2.0
"""DDS Security: only the right process may command a drone (real processes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from shoal_system import LAUNCHER, LONG_LEASE, SCENARIOS, SOURCE, ShoalTestCase, summary

KEYSTORE = SOURCE / "deploy" / "keystore.py"
ROGUE = Path(os.environ.get("SHOAL_ROGUE", ""))
MISSION = SCENARIOS / "paper-formation.yaml"


class Secure(ShoalTestCase):
    def keystore(self, path: Path, *args: str) -> Path:
        r = subprocess.run([sys.executable, str(KEYSTORE), "make", str(path), "--drones", "1,2,3",
                            *args], capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        return path

    def start_run(self, out: Path, *args: str) -> subprocess.Popen:
        p = subprocess.Popen(
            [sys.executable, str(LAUNCHER), str(MISSION), "--out", str(out), "--domain",
             str(self.domain), "--bin-dir", str(self.bin), "--no-plot", "--quiet", *args],
            env=self.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.procs.append(p)
        # The intruders come once the supervisor records the flight.
        self.wait_for_text(out / "logs" / "supervisor.log", "[info] start", 60)
        return p

    def rogues(self, specs: dict[str, list[str]], seconds: float,
               run: subprocess.Popen | None = None) -> dict[str, dict]:
        """Runs the intruders side by side; their JSON reports by name. With
        `run`, checks that the run was still flying when they finished."""
        procs = {name: subprocess.Popen([str(ROGUE), "--domain", str(self.domain), "--seconds",
                                         str(seconds), *argv], env=self.env, text=True,
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
                 for name, argv in specs.items()}
        reports = {}
        for name, p in procs.items():
            out, err = p.communicate(timeout=seconds + 60)
            self.assertIn(p.returncode, (0, 3), f"{name}: {err}")
            reports[name] = json.loads(out.strip().splitlines()[-1])
        if run is not None:
            self.assertIsNone(run.poll(), "the run ended before the intruders did")
        return reports

    def finish(self, p: subprocess.Popen, timeout: float = 240) -> None:
        out, err = p.communicate(timeout=timeout)
        self.assertEqual(p.returncode, 0, err)

    def assert_harness_flight(self, run: Path) -> dict:
        s = summary(run)
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(s["misses"], 0)
        self.harness(MISSION, self.out / "harness")
        self.assert_same_flight(run, self.out / "harness")
        return s

    def test_a_secure_run_flies_as_the_plain_one_and_intruders_get_nothing(self) -> None:
        ks = self.keystore(self.out / "keystore")
        other = self.keystore(self.out / "other-ca")
        run = self.out / "secure"
        p = self.start_run(run, "--keystore", str(ks), "--clock", "lockstep")
        r = self.rogues({
            "no credentials": [],
            "another CA": ["--keystore", str(other), "--identity", "drone-2"],
            "drone 2 as drone 3": ["--keystore", str(ks), "--identity", "drone-2",
                                   "--listen-partition", "drone/3",
                                   "--command-partition", "drone/3"],
        }, seconds=4, run=p)
        self.finish(p)
        # Outsiders: discovery never completes, nothing in, nothing out.
        for name in ("no credentials", "another CA"):
            self.assertEqual(r[name]["received"],
                             {"measurements": 0, "commands": 0, "run_control": 0}, name)
            self.assertEqual(r[name]["command_writer_matched_readers"], 0, name)
            self.assertEqual(r[name]["status_writer_matched_readers"], 0, name)
            self.assertGreater(r[name]["commands_written"], 100, name)
            self.assertGreater(r[name]["statuses_written"], 100, name)
        # Drone 2's identity: nothing of drone 3's, no run control of its own.
        inside = r["drone 2 as drone 3"]
        for what in ("reader shoal/Measurement in drone/3", "writer shoal/ThrustCommand in drone/3",
                     "writer shoal/DroneStatus in drone/3", "reader shoal/ThrustCommand in drone/3",
                     "writer shoal/RunControl"):
            self.assertIn("Not Allowed By Security", inside["refused"].get(what, ""), what)
        self.assertEqual(inside["received"]["measurements"], 0)
        # Not one of their samples reached the plant or the supervisor (which
        # count any sample from a wrong partition, whatever run it claims),
        # and the flight is exactly the plain one.
        s = self.assert_harness_flight(run)
        self.assertEqual(s["rejected_samples"], {"plant": 0, "supervisor": 0})
        for name in ("plant", "supervisor", "drone-1", "drone-2", "drone-3"):
            self.assertIn(f"DDS Security: identity /O=shoal/CN=shoal-{name} from",
                          (run / "logs" / f"{name}.log").read_text())

    def test_a_drone_cannot_speak_for_another_even_with_its_own_key(self) -> None:
        ks = self.keystore(self.out / "keystore")
        run = self.out / "secure"
        p = self.start_run(run, "--keystore", str(ks), "--clock", "lockstep")
        own = self.rogues({"drone 2 claiming 3": [
            "--keystore", str(ks), "--identity", "drone-2", "--listen-partition", "drone/2",
            "--claim-id", "3"]}, seconds=4, run=p)["drone 2 claiming 3"]
        self.finish(p)
        # In its own partition it is drone 2 (the threat model: a stolen key
        # is that drone): it reads drone 2's measurements, not the commands,
        # and may not send run control ...
        self.assertIn("writer shoal/RunControl", own["refused"])
        self.assertNotIn("writer shoal/ThrustCommand in drone/2", own["refused"])
        self.assertGreater(own["received"]["measurements"], 0)
        self.assertEqual(own["received"]["commands"], 0)
        self.assertGreaterEqual(own["command_writer_matched_readers"], 1)
        # ... and its commands and FAILSAFE statuses for drone 3 reach the
        # plant and the supervisor and are rejected there (the writer's
        # partition says drone 2): the flight is untouched.
        self.assertGreaterEqual(own["status_writer_matched_readers"], 1)
        s = self.assert_harness_flight(run)
        self.assertGreater(s["rejected_samples"]["plant"], 0)
        self.assertGreater(s["rejected_samples"]["supervisor"], 0)
        self.assertIn("status for drone 3 written in drone 2's partition rejected",
                      (run / "events.log").read_text())
        self.assertIn("command for drone 3 written in drone 2's partition rejected",
                      (run / "logs" / "plant.log").read_text())

    def test_without_security_an_intruder_reads_and_injects(self) -> None:
        # The control experiment: the same intruder against a plain run.
        run = self.out / "plain"
        p = self.start_run(run, "--clock", "realtime", "--rate", "10")
        r = self.rogues({"no credentials": []}, seconds=4, run=p)["no credentials"]
        # Its full-surge commands reach drone 3's thrusters: the flight may
        # show it (a yaw limit cycle, a close pass), which fails the run for
        # a reason of the flight, never of the machine.
        out, err = p.communicate(timeout=240)
        self.assertIn(p.returncode, (0, 3), err)
        if p.returncode == 3:
            self.assertLessEqual(set(summary(run)["failed_by"]),
                                 {"unstable", "below_d_in", "collision"}, summary(run)["reason"])
        self.assertGreater(r["received"]["measurements"], 100)
        self.assertGreater(r["received"]["commands"], 100)
        self.assertEqual(r["received"]["run_control"], 1)
        self.assertEqual(r["refused"], {})
        self.assertGreaterEqual(r["command_writer_matched_readers"], 1)
        self.assertGreaterEqual(r["status_writer_matched_readers"], 1)
        rejected = summary(run)["rejected_samples"]
        self.assertGreater(rejected["plant"], 0)
        self.assertGreater(rejected["supervisor"], 0)

    def test_the_launcher_makes_a_keystore_for_the_scenario(self) -> None:
        run = self.out / "run"
        # The long lease: a supervisor that decrypts every topic to record it
        # was once starved past the default 500 ms on a loaded machine.
        r = self.launch(MISSION, run, "--secure", "--clock", "lockstep", *LONG_LEASE,
                        timeout=240)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("with DDS Security", r.stderr)
        check = subprocess.run([sys.executable, str(KEYSTORE), "check", str(run / "keystore")],
                               capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(check.returncode, 0, check.stderr)
        self.assertFalse((run / "keystore" / "ca").exists(), "CA keys left in the run folder")
        self.assertEqual(summary(run)["result"], "ok")
        high = subprocess.run(
            [sys.executable, str(LAUNCHER), str(MISSION), "--out", str(self.out / "high"),
             "--domain", "231", "--bin-dir", str(self.bin), "--secure", "--no-plot"],
            env=self.env, capture_output=True, text=True, timeout=60, check=False)
        self.assertNotEqual(high.returncode, 0)
        self.assertIn("domain 231 is above 230", high.stderr)
        # A keystore without this scenario's drones is refused before anything starts.
        small = self.out / "small"
        m = subprocess.run([sys.executable, str(KEYSTORE), "make", str(small), "--drones", "1"],
                           capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(m.returncode, 0, m.stderr)
        r = self.launch(MISSION, self.out / "refused", "--keystore", str(small))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("no identity for drone-2, drone-3", r.stderr)


class BadCredentials(ShoalTestCase):
    """Every credential problem stops the process at start-up and names the file."""

    def start_drone(self, keystore: Path, *args: str) -> subprocess.CompletedProcess:
        t0 = time.monotonic()
        r = subprocess.run([str(self.bin / "shoal-drone"), "--id", "2", "--domain",
                            str(self.domain), "--keystore", str(keystore), *args],
                           env=self.env, capture_output=True, text=True, timeout=30, check=False)
        self.assertLess(time.monotonic() - t0, 10.0)
        return r

    def refused(self, keystore: Path, file: str, why: str, *args: str) -> None:
        r = self.start_drone(keystore, *args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn(str(keystore / file), r.stdout + r.stderr)
        self.assertIn(why, r.stdout + r.stderr)

    def make(self, name: str, *args: str) -> Path:
        ks = self.out / name
        r = subprocess.run([sys.executable, str(KEYSTORE), "make", str(ks), "--drones", "2", *args],
                           capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        return ks

    def check_fails(self, ks: Path, file: str) -> None:
        r = subprocess.run([sys.executable, str(KEYSTORE), "check", str(ks)],
                           capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(str(ks / file), r.stderr)

    def test_bad_credentials_stop_the_process_with_the_file_named(self) -> None:
        # A good keystore starts (the drone waits for a run, so it is stopped).
        good = self.make("good")
        p = self.spawn([self.bin / "shoal-drone", "--id", "2", "--domain", self.domain,
                        "--keystore", good], "good.log")
        self.wait_for_text(self.out / "good.log", "waiting for run control", 30)
        p.terminate()
        self.assertEqual(self.wait(p, 10), 130)

        tampered = self.make("tampered")
        doc = tampered / "governance.p7s"
        doc.write_text(doc.read_text().replace("<allow_unauthenticated_participants>false",
                                               "<allow_unauthenticated_participants>true"))
        self.refused(tampered, "governance.p7s", "signature does not verify")
        self.check_fails(tampered, "governance.p7s")

        unsigned = self.make("unsigned")
        (unsigned / "drone-2" / "permissions.p7s").write_text(
            (unsigned / "drone-2" / "permissions.xml").read_text())
        self.refused(unsigned, "drone-2/permissions.p7s", "not an S/MIME signed document")
        self.check_fails(unsigned, "drone-2/permissions.p7s")

        expired = self.make("expired", "--days", "-1")
        self.refused(expired, "drone-2/cert.pem", "certificate has expired")
        self.check_fails(expired, "drone-2/cert.pem")

        # Valid for 30 days: refused with a margin of 40.
        self.refused(good, "drone-2/cert.pem", "within the margin", "--keystore-margin-h", "960")

        shared = self.make("shared-key")
        os.chmod(shared / "drone-2" / "key.pem", 0o644)
        self.refused(shared, "drone-2/key.pem", "readable by group or others")
        self.check_fails(shared, "drone-2/key.pem")

        foreign = self.make("foreign")
        other = self.make("other")
        (foreign / "drone-2" / "cert.pem").write_bytes((other / "drone-2" / "cert.pem").read_bytes())
        self.refused(foreign, "drone-2/cert.pem", "does not verify against")

        swapped = self.make("swapped-key")
        (swapped / "drone-2" / "key.pem").write_bytes((swapped / "plant" / "key.pem").read_bytes())
        self.refused(swapped, "drone-2/key.pem", "is not the key of")

        # An encrypted key is refused at once: no pass-phrase prompt to hang on.
        locked = self.make("encrypted-key")
        key = locked / "drone-2" / "key.pem"
        enc = subprocess.run(["openssl", "pkey", "-in", str(key), "-aes256", "-passout",
                              "pass:secret"], capture_output=True, check=True).stdout
        key.write_bytes(enc)
        self.refused(locked, "drone-2/key.pem", "not an unencrypted PEM private key")

        r = self.start_drone(self.out / "nowhere")
        self.assertEqual(r.returncode, 2)
        self.assertIn("nowhere: No such file or directory", r.stderr + r.stdout)
        r = subprocess.run([str(self.bin / "shoal-drone"), "--id", "5", "--domain",
                            str(self.domain), "--keystore", str(good)], env=self.env,
                           capture_output=True, text=True, timeout=30, check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn(str(good / "drone-5" / "key.pem") + ": missing", r.stderr + r.stdout)

    def test_the_keystore_tool_refuses_bad_requests(self) -> None:
        for argv, why in ((["make", str(self.out / "a"), "--drones", "1,1"], "distinct"),
                          (["make", str(self.out / "b"), "--drones", "x"], "drone ids"),
                          (["make", str(self.out / "c"), "--drones", "1", "--domains", "231"],
                           "0-230"),
                          (["make", str(self.out / "d"), "--drones", "1", "--days", "0"],
                           "--days 0")):
            r = subprocess.run([sys.executable, str(KEYSTORE), *argv], capture_output=True,
                               text=True, timeout=60, check=False)
            self.assertEqual(r.returncode, 2, argv)
            self.assertIn(why, r.stderr, argv)
        ks = self.make("once")
        again = subprocess.run([sys.executable, str(KEYSTORE), "make", str(ks), "--drones", "2"],
                               capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(again.returncode, 1)
        self.assertIn("not empty", again.stderr)
        for key in (ks / "ca" / "identity_ca.key", ks / "ca" / "permissions_ca.key",
                    ks / "drone-2" / "key.pem"):
            self.assertEqual(key.stat().st_mode & 0o777, 0o600, key)
        self.assertEqual((ks / "ca").stat().st_mode & 0o777, 0o700)
