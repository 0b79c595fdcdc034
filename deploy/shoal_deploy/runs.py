# SPDX-License-Identifier: Apache-2.0
"""Reading what a run leaves: its run folder, and the scenario's vehicles
as the supervisor's validating loader reads them."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

SUMMARY = "summary.json"
TELEMETRY = "telemetry.csv"
LOGS = "logs"
PROCESSES = "processes.json"  # in logs/: each process's CPU time and peak RSS (the launcher's)


class ScenarioRefused(Exception):
    """The supervisor does not accept the scenario (its message)."""


def vehicle_ids(supervisor: Path, scenario: Path) -> list[int]:
    """The scenario's vehicle ids, leader first, from `shoal-supervisor
    SCENARIO --print-vehicles`; ScenarioRefused with its message."""
    r = subprocess.run([str(supervisor), str(scenario), "--print-vehicles"],
                       capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise ScenarioRefused(r.stderr.strip() or f"cannot read {scenario}")
    return [int(x) for x in r.stdout.split()]


def read_summary(run: Path) -> dict | None:
    """run/summary.json, or None when the run did not get as far (missing,
    unreadable or not JSON)."""
    try:
        return json.loads((run / SUMMARY).read_text())
    except (OSError, ValueError):
        return None


def read_csv(path: Path) -> list[dict]:
    """The rows of a CSV file with a header line, as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def csv_header(path: Path) -> list[str]:
    """The header line of a CSV file ([] for an empty file)."""
    with open(path, newline="") as f:
        return next(csv.reader(f), [])
