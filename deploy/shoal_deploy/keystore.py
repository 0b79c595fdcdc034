# SPDX-License-Identifier: Apache-2.0
"""The DDS Security keystore of a run, as the launchers use it.

deploy/keystore.py makes and checks keystores; this is what the launcher,
the compose swarm and the benchmarks share around it: the files every
process reads, the names of the identities, and a new keystore for one run
without its CA keys.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from . import constants, paths

# The public files every process reads: the two CAs and the governance.
SHARED_FILES = ("identity_ca.pem", "permissions_ca.pem", "governance.p7s")
# A process's identity folder (<keystore>/<name>: cert.pem, key.pem,
# permissions.p7s) is named as the process: plant, supervisor, drone-<id>.
PLANT, SUPERVISOR, VIEW = "plant", "supervisor", "view"


class KeystoreError(Exception):
    """A keystore could not be made, or cannot serve a run (names why)."""


def drone_identity(drone_id: int) -> str:
    return f"drone-{drone_id}"


def identities(ids: list[int]) -> list[str]:
    """Every identity a run of these drones needs."""
    return [PLANT, SUPERVISOR, VIEW, *[drone_identity(i) for i in ids]]


def missing_identities(keystore: Path, ids: list[int]) -> list[str]:
    """The identities of a run that keystore lacks (no <name>/cert.pem)."""
    return [n for n in identities(ids) if not (keystore / n / "cert.pem").is_file()]


def domain_problem(domain: int) -> str | None:
    """Why a secure run cannot use this domain, or None."""
    if domain > constants.MAX_SECURE_DOMAIN:
        return (f"domain {domain} is above {constants.MAX_SECURE_DOMAIN}, where Cyclone's DDS "
                f"Security documents stop; pick --domain 0-{constants.MAX_SECURE_DOMAIN}")
    return None


def make_run_keystore(keystore: Path, ids: list[int], domain: int) -> None:
    """A new keystore for one run (deploy/keystore.py make, replacing what
    is there), for these drones on this domain. The run needs no CA key:
    they are removed. KeystoreError with the tool's message on failure."""
    r = subprocess.run([sys.executable, str(paths.KEYSTORE_TOOL), "make", str(keystore),
                        "--drones", ",".join(map(str, ids)), "--domains", str(domain),
                        "--force"], capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise KeystoreError(r.stderr.strip())
    shutil.rmtree(keystore / "ca")
