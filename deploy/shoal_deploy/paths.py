# SPDX-License-Identifier: Apache-2.0
"""The repository's folders and files, as the deploy scripts find them.

Everything is relative to the checkout this package lives in, so a script
works from any current directory; run folders are the exception: they go
under runs/ of the current directory, where the user ran the command.
"""

from __future__ import annotations

import datetime
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent  # deploy/shoal_deploy/ -> the checkout
DEPLOY = ROOT / "deploy"
SCRIPTS = DEPLOY / "scripts"
SCENARIOS = DEPLOY / "scenarios"
CONTAINERS = DEPLOY / "containers"
# The sweep results shipped with the sources (docs/experiments.md).
SHIPPED_RESULTS = DEPLOY / "results"

# deploy/build.sh builds into build/; the executables land in build/bin.
BUILD = ROOT / "build"
BIN_DIR = BUILD / "bin"
# The three processes of a distributed run.
RUN_BINARIES = ("shoal-plant", "shoal-drone", "shoal-supervisor")
SUPERVISOR = BIN_DIR / "shoal-supervisor"

# The deploy tools that call one another.
LAUNCHER = DEPLOY / "launch.py"
KEYSTORE_TOOL = DEPLOY / "keystore.py"
PLOT_RUN = SCRIPTS / "plot_run.py"
PLOT_SWEEP = SCRIPTS / "plot_sweep.py"
MAKE_SWARM = SCRIPTS / "make_swarm.py"

# Cyclone DDS configurations: every process on this machine (loopback), or
# on hosts of their own (a network interface, multicast discovery).
LOOPBACK_DDS_CONFIG = DEPLOY / "cyclonedds-loopback.xml"
NETWORK_DDS_CONFIG = DEPLOY / "cyclonedds-network.xml"

# Run folders, in the current directory.
RUNS = Path("runs")


def find_binary(bin_dir: Path, name: str) -> Path | None:
    """bin_dir/name when it is an executable file, else None."""
    path = bin_dir / name
    return path if path.is_file() and os.access(path, os.X_OK) else None


def stamped_run_folder(name: str) -> Path:
    """runs/<name>-<date>-<time> (local time, to the second): a new run's
    default folder."""
    return RUNS / f"{name}-{datetime.datetime.now():%Y%m%d-%H%M%S}"
