# SPDX-License-Identifier: Apache-2.0
"""Helpers for the multi-process tests: real shoal processes over real DDS.

ctest sets SHOAL_BIN_DIR (the executables), SHOAL_PROBE (discovery_probe),
SHOAL_TEST_DOMAIN (this test's own DDS domain), SHOAL_TEST_OUT (a folder of
its own) and SHOAL_SOURCE_DIR. Every process started here is killed when the
test ends, passed or not.
"""

from __future__ import annotations

import csv
import ctypes
import filecmp
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import unittest
from collections import defaultdict
from pathlib import Path


def _die_with_parent() -> None:
    """preexec_fn: the child is killed when the test process dies (a ctest timeout)."""
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG


def _env_path(name: str) -> Path:
    value = os.environ.get(name)
    if not value:
        raise unittest.SkipTest(f"{name} is not set: run this test through ctest")
    return Path(value)


SOURCE = Path(os.environ.get("SHOAL_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCENARIOS = SOURCE / "deploy" / "scenarios"
LAUNCHER = SOURCE / "deploy" / "launch.py"
DDS_CONFIG = SOURCE / "deploy" / "cyclonedds-loopback.xml"


class ShoalTestCase(unittest.TestCase):
    """Knows the test's binaries, domain and folder; reaps its processes."""

    def setUp(self) -> None:
        self.bin = _env_path("SHOAL_BIN_DIR")
        self.domain = int(os.environ["SHOAL_TEST_DOMAIN"])
        base = _env_path("SHOAL_TEST_OUT")
        self.out = base / self._testMethodName
        shutil.rmtree(self.out, ignore_errors=True)
        self.out.mkdir(parents=True)
        self.env = dict(os.environ, CYCLONEDDS_URI=f"file://{DDS_CONFIG}")
        self.procs: list[subprocess.Popen] = []
        self.addCleanup(self._reap)

    def _reap(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()

    # -- processes ---------------------------------------------------------
    def spawn(self, argv: list[str], log: str) -> subprocess.Popen:
        """Starts a process with stdout+stderr into out/<log>."""
        f = open(self.out / log, "wb")
        p = subprocess.Popen([str(a) for a in argv], env=self.env, stdout=f,
                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             preexec_fn=_die_with_parent)
        f.close()
        self.procs.append(p)
        return p

    def plant(self, *args: str) -> subprocess.Popen:
        return self.spawn([self.bin / "shoal-plant", "--domain", self.domain, *args], "plant.log")

    def drone(self, drone_id: int, *args: str) -> subprocess.Popen:
        return self.spawn([self.bin / "shoal-drone", "--id", drone_id, "--domain", self.domain,
                           *args], f"drone-{drone_id}.log")

    def supervisor(self, scenario: Path, out: Path, *args: str,
                   log: str = "supervisor.log") -> subprocess.Popen:
        return self.spawn([self.bin / "shoal-supervisor", scenario, "--out", out, "--domain",
                           self.domain, "--no-progress", *args], log)

    def launch(self, scenario: Path, out: Path, *args: str,
               timeout: float = 120.0) -> subprocess.CompletedProcess:
        """A whole run through the launcher (every process), waited for."""
        return subprocess.run(
            [sys.executable, str(LAUNCHER), str(scenario), "--out", str(out), "--domain",
             str(self.domain), "--bin-dir", str(self.bin), "--no-plot", "--quiet", *args],
            env=self.env, capture_output=True, text=True, timeout=timeout, check=False)

    def harness(self, scenario: Path, out: Path, code: int = 0) -> None:
        """The same scenario through the in-process harness (shoal-sim); it
        exits with its verdict's code as the supervisor does (3: failed)."""
        r = subprocess.run([str(self.bin / "shoal-sim"), str(scenario), "--out", str(out)],
                           capture_output=True, text=True, timeout=120, check=False)
        self.assertEqual(r.returncode, code, r.stdout + r.stderr)

    def assert_same_flight(self, run: Path, harness: Path) -> None:
        """The lockstep run's telemetry.csv is the harness's, byte for byte.

        When it is not, the message says why: lockstep misses, lost drones or
        recorder gaps from the run's summary, and the first differing row.
        """
        a, b = run / "telemetry.csv", harness / "telemetry.csv"
        if filecmp.cmp(a, b, shallow=False):
            return
        why = []
        try:
            s = summary(run)
            why.append(", ".join(f"{k} {s.get(k)}" for k in
                                 ("result", "steps", "misses", "lost_drones", "truth_gaps",
                                  "telemetry_gaps", "rejected_samples")))
            why += [e["what"] for e in s.get("events", [])
                    if any(w in e["what"] for w in ("miss", "lost", "gap", "stale", "late"))][:10]
        except (OSError, ValueError, KeyError) as e:
            why.append(f"no readable summary.json ({e})")
        with open(a) as fa, open(b) as fb:
            for n, (la, lb) in enumerate(zip(fa, fb), start=1):
                if la != lb:
                    why += [f"first difference at line {n}:", f"  run:     {la.rstrip()}",
                            f"  harness: {lb.rstrip()}"]
                    break
            else:
                why.append(f"one file is a prefix of the other ({a.stat().st_size} vs "
                           f"{b.stat().st_size} bytes)")
        self.fail(f"{a} is not the harness's flight:\n" + "\n".join(why))

    def wait(self, p: subprocess.Popen, timeout: float) -> int:
        try:
            return p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.fail(f"{p.args[0]} still running after {timeout} s (hang)")

    def wait_for_text(self, path: Path, text: str, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if path.is_file() and text in path.read_text(errors="replace"):
                return
            time.sleep(0.02)
        self.fail(f"'{text}' did not appear in {path} within {timeout} s")

    def read_log(self, name: str) -> str:
        return (self.out / name).read_text(errors="replace")


# Byte-identity tests compare a lockstep run with the harness: a process
# descheduled for longer than the liveliness lease (500 ms by default) on a
# loaded 2-core machine would be lost and come back, and the flight would
# differ. A lease beyond the plant's 2 s step time-out keeps the old
# tolerance there; the fault tests use the default lease.
LONG_LEASE = ("--lease-ms", "3000")


def summary(run: Path) -> dict:
    with open(run / "summary.json") as f:
        return json.load(f)


def scenario_variant(src: Path, dst: Path, replacements: dict[str, str]) -> Path:
    """A copy of a shipped scenario with some lines replaced (prefix -> line)."""
    lines = src.read_text().splitlines()
    out = []
    for line in lines:
        for prefix, new in replacements.items():
            if line.lstrip().startswith(prefix):
                line = line[: len(line) - len(line.lstrip())] + new
        out.append(line)
    dst.write_text("\n".join(out) + "\n")
    return dst


def pair_distances(run: Path) -> dict[float, list[float]]:
    """Time -> every pairwise distance, from telemetry.csv."""
    pos: dict[float, list[tuple[float, float]]] = defaultdict(list)
    with open(run / "telemetry.csv") as f:
        for row in csv.DictReader(f):
            pos[float(row["t_s"])].append((float(row["x"]), float(row["y"])))
    out = {}
    for t, ps in pos.items():
        out[t] = [math.dist(ps[i], ps[j]) for i in range(len(ps)) for j in range(i + 1, len(ps))]
    return out


def alive_pids(pattern: str) -> list[int]:
    r = subprocess.run(["pgrep", "-f", pattern], capture_output=True, text=True, check=False)
    return [int(x) for x in r.stdout.split()]


def interrupt(p: subprocess.Popen) -> None:
    p.send_signal(signal.SIGINT)
