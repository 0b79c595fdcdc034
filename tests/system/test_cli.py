# SPDX-License-Identifier: Apache-2.0
"""The command-line conventions of every executable and deploy tool, run as a
user runs them: `--version` prints the project's version and the commit the
binary was built from (the tree's own git HEAD in a checkout), `--help` ends
with 0, and a bad flag, a value out of range or a missing file ends with 2
and says what was wrong. None of them reaches DDS."""

from __future__ import annotations

import re
import subprocess
import sys
import unittest

from shoal_system import SOURCE, ShoalTestCase

sys.path.insert(0, str(SOURCE / "deploy"))
from shoal_deploy import version  # noqa: E402

EXECUTABLES = ("shoal-plant", "shoal-drone", "shoal-supervisor", "shoal-view", "shoal-sim")
TOOLS = {"shoal-launch": "launch.py", "shoal-compose": "compose.py", "shoal-sweep": "sweep.py",
         "shoal-keystore": "keystore.py", "shoal-bench": "bench.py",
         "dds-ports.py": "dds-ports.py", "make_swarm": "scripts/make_swarm.py",
         "plot_run.py": "scripts/plot_run.py", "plot_sweep.py": "scripts/plot_sweep.py"}
VERSION_LINE = re.compile(r"^(\S+) (\d+\.\d+\.\d+) \(shoal, commit ([0-9a-f]{40}(?:-dirty)?|unknown)\)$")
PYTHON = "/usr/bin/python3"  # Debian's, with matplotlib for the figure scripts
SCENARIO = SOURCE / "deploy" / "scenarios" / "paper-complete.yaml"


class CommandLine(ShoalTestCase):
    def run_cmd(self, argv: list[str]) -> subprocess.CompletedProcess:
        return subprocess.run([str(a) for a in argv], capture_output=True, text=True,
                              timeout=60, check=False, stdin=subprocess.DEVNULL)

    def expected_commit(self) -> str | None:
        """The tree's HEAD when the source is its own checkout, else None
        (then the binaries say "unknown")."""
        c = version.git_commit(SOURCE)
        return None if c == "unknown" else c.removesuffix("-dirty")

    def check_version(self, argv: list[str], prog: str) -> None:
        r = self.run_cmd([*argv, "--version"])
        self.assertEqual(r.returncode, 0, r.stderr)
        m = VERSION_LINE.match(r.stdout.strip())
        self.assertIsNotNone(m, f"{prog} --version: {r.stdout!r}")
        self.assertEqual(m.group(1), prog)
        self.assertEqual(m.group(2), version.version(SOURCE))
        head = self.expected_commit()
        if head is None:
            self.assertEqual(m.group(3), "unknown")
        else:
            self.assertEqual(m.group(3).removesuffix("-dirty"), head, prog)

    def check_bad(self, argv: list[str], *named: str) -> None:
        r = self.run_cmd(argv)
        self.assertEqual(r.returncode, 2, f"{argv}: {r.stdout}{r.stderr}")
        for text in named:
            self.assertIn(text, r.stderr, argv)

    def test_every_executable(self) -> None:
        for prog in EXECUTABLES:
            with self.subTest(prog):
                exe = self.bin / prog
                self.check_version([exe], prog)
                r = self.run_cmd([exe, "--help"])
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn("--version", r.stdout)
                # Named when it is the only fault (shoal-sim needs its scenario too).
                extra = [SCENARIO] if prog in ("shoal-sim", "shoal-supervisor") else []
                self.check_bad([exe, *extra, "--no-such-flag"], "--no-such-flag")
        missing = self.out / "missing.yaml"
        self.check_bad([self.bin / "shoal-supervisor", missing], str(missing))
        self.check_bad([self.bin / "shoal-sim", missing], str(missing))
        self.check_bad([self.bin / "shoal-view", "--replay", self.out / "missing.mcap"],
                       "missing.mcap")
        self.check_bad([self.bin / "shoal-plant", "--domain", "999"], "--domain")
        self.check_bad([self.bin / "shoal-drone", "--id", "0"], "--id")
        self.check_bad([self.bin / "shoal-drone", "--id", "x"], "--id")

    def test_every_tool(self) -> None:
        for prog, script in TOOLS.items():
            with self.subTest(prog):
                path = SOURCE / "deploy" / script
                self.check_version([PYTHON, path], prog)
                # argparse names the first fault: a missing argument, or the flag.
                self.check_bad([PYTHON, path, "--no-such-flag"], f"{prog}: error: ")
        self.check_bad([PYTHON, SOURCE / "deploy" / "launch.py", SCENARIO, "--no-such-flag"],
                       "unrecognized arguments: --no-such-flag")
        missing = self.out / "missing.yaml"
        self.check_bad([PYTHON, SOURCE / "deploy" / "launch.py", missing, "--bin-dir", self.bin],
                       str(missing))


if __name__ == "__main__":
    unittest.main()
