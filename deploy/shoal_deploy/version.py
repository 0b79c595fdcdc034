# SPDX-License-Identifier: Apache-2.0
"""What the deploy tools are: the project's version (the top-level
CMakeLists.txt's project(VERSION), as the executables report it) and the git
commit of this tree ("unknown" outside its own git checkout)."""

from __future__ import annotations

import argparse
import re
import subprocess
from pathlib import Path

from . import paths

_PROJECT = re.compile(r"^project\(shoal VERSION (\d+\.\d+\.\d+)\b", re.M)


def version(root: Path = paths.ROOT) -> str:
    """"0.1.0", or "unknown" when the CMakeLists.txt cannot be read."""
    try:
        m = _PROJECT.search((root / "CMakeLists.txt").read_text())
    except OSError:
        return "unknown"
    return m.group(1) if m else "unknown"


def git_commit(root: Path = paths.ROOT) -> str:
    """The commit of the tree at `root`, "-dirty" when tracked files differ,
    or "unknown" (not its own git checkout, or no git)."""
    def git(*args: str) -> subprocess.CompletedProcess | None:
        try:
            return subprocess.run(["git", "-C", str(root), *args], capture_output=True,
                                  text=True, timeout=10, check=False)
        except (OSError, subprocess.TimeoutExpired):
            return None

    top = git("rev-parse", "--show-toplevel")
    if top is None or top.returncode != 0 or Path(top.stdout.strip()).resolve() != root.resolve():
        return "unknown"
    head = git("rev-parse", "HEAD")
    if head is None or head.returncode != 0:
        return "unknown"
    dirty = git("diff-index", "--quiet", "HEAD", "--")
    return head.stdout.strip() + ("-dirty" if dirty is None or dirty.returncode != 0 else "")


def version_text(prog: str) -> str:
    """"shoal-launch 0.1.0 (shoal, commit 0123…)", as every --version prints it."""
    return f"{prog} {version()} (shoal, commit {git_commit()})"


def add_version_flag(parser: argparse.ArgumentParser) -> None:
    """--version on a tool's parser: prints version_text(prog) and exits 0."""

    class _Version(argparse.Action):
        def __init__(self, option_strings, dest, **kw):
            super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kw)

        def __call__(self, p, namespace, values, option_string=None):
            print(version_text(p.prog))
            p.exit(0)

    parser.add_argument("--version", action=_Version, help="print the version and exit")
