# SPDX-License-Identifier: Apache-2.0
"""Watching and replaying runs: run.mcap read by Foxglove's own readers, a
live shoal-view with a Foxglove WebSocket client and a browser, replay, and
bad input. Every client here is not shoal's: @mcap/core, @foxglove/ws-protocol,
@foxglove/omgidl-serialization (tests/node) and Debian's chromium."""

from __future__ import annotations

import json
import re
import shutil
import socket
import subprocess
import threading
import time
import unittest
from pathlib import Path

from shoal_system import (LONG_LEASE, SCENARIOS, SOURCE, ShoalTestCase, interrupt,
                          scenario_variant, summary)

NODE_DIR = SOURCE / "tests" / "node"
NODE = shutil.which("node") or "node"
URL_LINE = re.compile(r"shoal-view: (http://\S+)/")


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

    def viewer(self, *args: str, log: str = "view.log") -> tuple[subprocess.Popen, str]:
        """shoal-view on a free port; returns it and its base URL."""
        p = self.spawn([self.bin / "shoal-view", "--listen", "127.0.0.1:0", *args], log)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            m = URL_LINE.search(self.read_log(log)) if (self.out / log).exists() else None
            if m:
                return p, m.group(1)
            if p.poll() is not None:
                self.fail(f"shoal-view ended ({p.returncode}): {self.read_log(log)}")
            time.sleep(0.05)
        self.fail(f"shoal-view printed no URL: {self.read_log(log)}")


class McapRecording(ViewTestCase):
    def test_run_mcap_read_by_foxglove_readers(self):
        """A lockstep run with a viewer attached, and to the viewer a Foxglove
        client and one that never reads: the stuck client loses frames (the
        server's own account) and the flight is the harness's. run.mcap opens
        in @mcap/core and decodes with Foxglove's omgidl CDR reader, one
        message per step and drone, bit-equal to telemetry.csv."""
        scenario = self.short_mission("mission", 60)
        view, url = self.viewer("--domain", str(self.domain), *LONG_LEASE)
        run = self.out / "run"
        clients = subprocess.Popen(
            [NODE, str(NODE_DIR / "ws_live.mjs"), url.replace("http://", "ws://"), "--count", "100",
             "--timeout-s", "200", "--stuck-s", "200"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            r = self.launch(scenario, run, *LONG_LEASE, timeout=240)
            out, err = clients.communicate(timeout=240)
        finally:
            clients.kill()
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(clients.returncode, 0, out + err)
        self.assertIsNone(view.poll(), "the viewer ended during the run")
        stuck = json.loads(out.splitlines()[-1])["stuck"]
        # Subscribed to every channel of the run (4 per drone and the rest),
        # it was sent what its socket took, then its queue filled and dropped.
        self.assertGreaterEqual(stuck["subscriptions"], 4 * 3, stuck)
        self.assertGreater(stuck["dropped"], 0, stuck)
        print(f"stuck client: {stuck}")
        self.harness(scenario, self.out / "harness")
        self.assert_same_flight(run, self.out / "harness")
        s = summary(run)
        self.assertEqual(s["mcap"]["error"], "")
        self.assertEqual(s["mcap"]["undecodable"], 0)
        out = json.loads(self.node("check_run_mcap.mjs", run, timeout=240).stdout.splitlines()[-1])
        self.assertEqual(out["steps"], s["steps"])
        self.assertEqual(out["drones"], 3)
        # Every row compared, but those of steps the summary names as
        # missing from the record (a recorder that fell behind a writer's
        # history on a loaded machine; none on a quiet one).
        self.assertEqual(out["rows_compared"] + out["rows_short"], 3 * s["steps"])
        if out["rows_short"]:
            self.assertTrue(s["mcap"]["short_channels"], s["mcap"])
        short = s["mcap"]["short_channels"]
        self.assertLessEqual(sum(s["steps"] - n for n in short.values()), s["steps"] // 100,
                             f"the record lacks more than 1 step in 100: {short}")
        self.assertLess(out["mcap_bytes"], out["csv_bytes"])
        print(f"run.mcap: {out}")
        # The in-process harness's run.mcap: the view channels alone, every
        # drone of every frame where its (and so the run's) CSV has it.
        sim = json.loads(self.node("check_run_mcap.mjs", self.out / "harness",
                                   timeout=240).stdout.splitlines()[-1])
        self.assertEqual(sim["steps"], s["steps"])
        self.assertGreaterEqual(sim["view_frames"], s["steps"] // 10)
        self.assertGreaterEqual(sim["rows_compared"], 3 * (s["steps"] // 10))
        print(f"shoal-sim's run.mcap: {sim}")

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
        r = subprocess.run([str(self.bin / "shoal-sim"), str(scenario), "--out",
                            str(self.out / "sim"), "--no-mcap"], capture_output=True, text=True,
                           timeout=120, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue((self.out / "sim" / "telemetry.csv").is_file())
        self.assertFalse((self.out / "sim" / "run.mcap").exists())


class LiveView(ViewTestCase):
    def test_foxglove_client_and_a_client_that_never_reads(self):
        """A realtime run watched by a Foxglove WebSocket client that decodes
        100 GroundTruth messages with increasing stamps, beside a client that
        never reads: the run keeps its command timing."""
        scenario = self.short_mission("live", 8, clock="realtime")
        view, url = self.viewer("--domain", str(self.domain))
        run = self.out / "run"
        launcher = {}
        # A quarter of real time: 40 ms of wall clock per step, of which a
        # command has the first 20 ms (the plant's window) — the margin of a
        # machine that also runs a recording supervisor, the viewer, the
        # clients and three drones on two cores (one command in 3600 came
        # late at half real time, a 10 ms window).
        t = threading.Thread(target=lambda: launcher.update(
            r=self.launch(scenario, run, "--rate", "0.25", timeout=240)))
        t.start()
        # The stuck client stays past the run's end (32 s of wall clock),
        # unless its queue overflows first.
        out = self.node("ws_live.mjs", url.replace("http://", "ws://"), "--count", "100",
                        "--timeout-s", "120", "--stuck-s", "45", timeout=180)
        t.join()
        self.assertEqual(launcher["r"].returncode, 0, launcher["r"].stderr)
        got = json.loads(out.stdout.splitlines()[-1])
        self.assertEqual(got["messages"], 100)
        self.assertEqual(got["vehicles"], 3)
        self.assertGreaterEqual(got["stuck"]["subscriptions"], 4 * 3, got["stuck"])
        s = summary(run)
        # The viewer's effect on the run is shown exactly in lockstep
        # (view_mcap: the harness's flight beside a stuck client). Here the
        # wall clock rules, and on a shared 2-core machine a stall of a few
        # tens of milliseconds now and then is the host's, whoever watches:
        # at most one late command (or miss) in 500, and the rest in time.
        commands = 3 * s["steps"]
        self.assertLessEqual(s.get("late_commands", 0), commands // 500, s)
        self.assertLessEqual(s["misses"], commands // 500, s)
        self.assertGreaterEqual(s["delivery"]["commands_in_time_fraction"], 0.998, s)
        self.assertIsNone(view.poll(), "the viewer ended")

    def test_page_draws_the_swarm_and_a_lost_drone(self):
        """Debian's chromium on the built-in page during a realtime run: a
        marker per drone that moves; a killed drone shows as lost."""
        scenario = self.short_mission("page", 40, clock="realtime")
        view, url = self.viewer("--domain", str(self.domain))
        run = self.out / "run"
        sup = self.supervisor(scenario, run)
        self.plant()
        drones = {i: self.drone(i) for i in (1, 2, 3)}
        shot = self.out / "page.png"
        page = subprocess.Popen([NODE, str(NODE_DIR / "page_live.mjs"), url + "/", "--drones", "3",
                                 "--lost", "3", "--screenshot", str(shot), "--timeout-s", "120"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.procs.append(page)
        lines = []
        for line in page.stdout:
            lines.append(line)
            if line.startswith("kill 3"):
                drones[3].kill()
                break
        rest, err = page.communicate(timeout=150)
        self.assertEqual(page.returncode, 0, "".join(lines) + rest + err)
        got = json.loads(rest.splitlines()[-1])
        self.assertEqual(got["lost"], "lost")
        self.assertTrue(shot.stat().st_size > 10_000)
        interrupt(sup)
        self.wait(sup, 60)


class Replay(ViewTestCase):
    def recorded(self, seconds: int = 20) -> Path:
        scenario = self.short_mission("replayed", seconds)
        run = self.out / "run"
        r = self.launch(scenario, run, *LONG_LEASE, timeout=180)
        self.assertEqual(r.returncode, 0, r.stderr)
        return run / "run.mcap"

    def test_replay_to_a_foxglove_client(self):
        mcap = self.recorded()
        # 20 s of run at 2x: 10 s to connect and see 100 of its 2000 steps.
        view, url = self.viewer("--replay", str(mcap), "--speed", "2", "--exit-at-end")
        out = self.node("ws_live.mjs", url.replace("http://", "ws://"), "--count", "100",
                        "--timeout-s", "60", timeout=90)
        self.assertEqual(json.loads(out.stdout.splitlines()[-1])["messages"], 100)
        self.assertEqual(self.wait(view, 60), 0, self.read_log("view.log"))

    def test_page_of_a_replay_pauses_and_plays(self):
        """Debian's chromium on the page of a real replay: the controls pause
        the run's clock and play it again at another speed."""
        # 120 s of run at 1x: the page has that long to open before the end.
        mcap = self.recorded(120)
        view, url = self.viewer("--replay", str(mcap))
        shot = self.out / "replay.png"
        out = self.node("page_replay.mjs", url + "/", "--drones", "3", "--screenshot", shot,
                        "--timeout-s", "90", timeout=120)
        got = json.loads(out.stdout.splitlines()[-1])
        self.assertEqual(got["drones"], 3)
        self.assertGreater(got["step"], got["paused_step"])
        self.assertEqual(got["speed"], 4)
        self.assertTrue(shot.stat().st_size > 10_000)
        interrupt(view)
        self.wait(view, 60)

    def test_bad_replay_files_and_a_port_in_use(self):
        mcap = self.recorded()
        data = mcap.read_bytes()
        cut = self.out / "cut.mcap"
        cut.write_bytes(data[: len(data) // 2])
        flipped = bytearray(data)
        flipped[len(data) // 3] ^= 0xFF  # inside a chunk's compressed records
        bad = self.out / "flipped.mcap"
        bad.write_bytes(bytes(flipped))
        for f in (cut, bad):
            r = subprocess.run([str(self.bin / "shoal-view"), "--replay", str(f), "--listen",
                                "127.0.0.1:0"], capture_output=True, text=True, timeout=60)
            self.assertNotEqual(r.returncode, 0, f"{f.name}: {r.stdout}{r.stderr}")
            self.assertRegex(r.stdout + r.stderr, r"offset \d+", f.name)
            self.assertIn(f.name, r.stdout + r.stderr)
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            s.listen()
            port = s.getsockname()[1]
            r = subprocess.run([str(self.bin / "shoal-view"), "--replay", str(mcap), "--listen",
                                f"127.0.0.1:{port}"], capture_output=True, text=True, timeout=60)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(f"127.0.0.1:{port}", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
