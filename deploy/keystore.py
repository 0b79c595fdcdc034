#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""shoal-keystore: the DDS Security credentials of a swarm.

  keystore.py make DIR (--drones 1,2,3 | --scenario S) [--days 30] [--domains 0-230]
  keystore.py check DIR [--margin-days 1]

`make` writes, with Debian's openssl:

  DIR/identity_ca.pem      the run's identity CA (authenticates participants)
  DIR/permissions_ca.pem   the permissions CA (signs governance and permissions)
  DIR/governance.p7s       one governance document for the domain, signed
  DIR/<name>/cert.pem      the identity certificate of process <name>
  DIR/<name>/key.pem       its private key (mode 0600)
  DIR/<name>/permissions.p7s  what <name> may publish and subscribe, signed
  DIR/ca/*.key             the two CAs' private keys (mode 0600, in a 0700
                           folder): keep them off the vehicles

for <name> in plant, supervisor, view, drone-<id>. Governance: no unauthenticated
participant, discovery and liveliness encrypted, every topic's data
encrypted and its submessages signed, read and write access control on.
Permissions (default deny): drone N publishes ThrustCommand, AcousticOut,
DroneTelemetry and DroneStatus only in its partition drone/N and reads only
Measurement and ArmCommand in drone/N and RunControl; only the plant
publishes Measurement and GroundTruth; only the supervisor publishes
RunControl and ArmCommand. The supervisor reads every topic (it records
run.mcap); the viewer (shoal-view) reads every topic and publishes nothing.

`check` verifies every signature and certificate against its CA, that no
certificate or permissions grant ends within the margin, and that no private
key is readable by others (exit 1, naming the file).
"""

from __future__ import annotations

import argparse
import datetime
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from shoal_deploy import paths, runs
from shoal_deploy import keystore as run_keystore
from shoal_deploy.constants import EXIT_ERROR, EXIT_OK, MAX_SECURE_DOMAIN
from shoal_deploy.keystore import KeystoreError
from shoal_deploy.version import add_version_flag

ORG = "shoal"
CURVE = "prime256v1"

# Who may do what (topic names without the "shoal/" prefix). "drone/{id}" is
# the process's own partition; None is the default partition.
DRONE_PUBLISH = [(["ThrustCommand", "AcousticOut", "DroneTelemetry", "DroneStatus"], "drone/{id}")]
DRONE_SUBSCRIBE = [(["Measurement", "ArmCommand"], "drone/{id}"), (["RunControl"], None)]
PLANT_PUBLISH = [(["Measurement"], "drone/*"), (["GroundTruth", "PlantStatus"], None)]
PLANT_SUBSCRIBE = [(["ThrustCommand", "AcousticOut"], "drone/*"),
                   (["RunControl", "RecorderStatus"], None)]
SUPERVISOR_PUBLISH = [(["ArmCommand"], "drone/*"), (["RunControl", "RecorderStatus"], None)]
# The supervisor records every topic into run.mcap; the viewer only reads.
ALL_DRONE_TOPICS = ["Measurement", "ThrustCommand", "AcousticOut", "DroneTelemetry", "DroneStatus",
                    "ArmCommand"]
ALL_RUN_TOPICS = ["GroundTruth", "PlantStatus", "RunControl", "RecorderStatus"]
SUPERVISOR_SUBSCRIBE = [(ALL_DRONE_TOPICS, "drone/*"), (ALL_RUN_TOPICS, None)]
VIEW_PUBLISH: list = []
VIEW_SUBSCRIBE = [(ALL_DRONE_TOPICS, "drone/*"), (ALL_RUN_TOPICS, None)]


def openssl(*args: str, stdin: bytes | None = None) -> bytes:
    r = subprocess.run(["openssl", *args], input=stdin, capture_output=True, check=False)
    if r.returncode != 0:
        raise KeystoreError(f"openssl {args[0]}: {r.stderr.decode(errors='replace').strip()}")
    return r.stdout


def subject(cn: str) -> str:
    """The subject as openssl -subj takes it, and as the permissions name it."""
    return f"/O={ORG}/CN={cn}"


def subject_name(cn: str) -> str:
    return f"CN={cn},O={ORG}"


def private(path: Path) -> None:
    os.chmod(path, 0o600)


def make_ca(ca_dir: Path, out: Path, name: str, cn: str, days: int) -> None:
    key = ca_dir / f"{name}.key"
    openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", f"ec_paramgen_curve:{CURVE}",
            "-nodes", "-keyout", str(key), "-out", str(out / f"{name}.pem"), "-days", str(days),
            "-subj", subject(cn), "-addext", "basicConstraints=critical,CA:TRUE",
            "-addext", "keyUsage=critical,keyCertSign,cRLSign,digitalSignature")
    private(key)


def make_identity(out: Path, name: str, days: int) -> None:
    d = out / name
    d.mkdir(mode=0o700, exist_ok=True)
    key, csr = d / "key.pem", d / "request.csr"
    openssl("req", "-new", "-newkey", "ec", "-pkeyopt", f"ec_paramgen_curve:{CURVE}", "-nodes",
            "-keyout", str(key), "-out", str(csr), "-subj", subject(f"shoal-{name}"))
    private(key)
    openssl("x509", "-req", "-in", str(csr), "-CA", str(out / "identity_ca.pem"), "-CAkey",
            str(out / "ca" / "identity_ca.key"), "-CAcreateserial", "-CAserial",
            str(out / "ca" / "identity_ca.srl"), "-days", str(days), "-out", str(d / "cert.pem"))
    csr.unlink()


def sign(out: Path, xml: str, dest: Path) -> None:
    with tempfile.NamedTemporaryFile("w", suffix=".xml", dir=dest.parent, delete=False) as f:
        f.write(xml)
    try:
        openssl("smime", "-sign", "-text", "-in", f.name, "-out", str(dest), "-signer",
                str(out / "permissions_ca.pem"), "-inkey", str(out / "ca" / "permissions_ca.key"))
    finally:
        os.unlink(f.name)
    dest.with_suffix(".xml").write_text(xml)  # the readable text beside the signed one


def domains_xml(lo: int, hi: int) -> str:
    return f"<domains><id_range><min>{lo}</min><max>{hi}</max></id_range></domains>"


def governance(lo: int, hi: int) -> str:
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      {domains_xml(lo, hi)}
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def rules(kind: str, entries, drone_id: int | None) -> str:
    text = ""
    for topics, partition in entries:
        names = "".join(f"<topic>shoal/{t}</topic>" for t in topics)
        parts = ""
        if partition is not None:
            parts = f"<partitions><partition>{partition.format(id=drone_id)}</partition></partitions>"
        text += f"\n        <{kind}><topics>{names}</topics>{parts}</{kind}>"
    return text


def permissions(name: str, publish, subscribe, drone_id, lo, hi, start, end) -> str:
    fmt = "%Y-%m-%dT%H:%M:%S"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="shoal-{name}">
      <subject_name>{subject_name(f"shoal-{name}")}</subject_name>
      <validity><not_before>{start.strftime(fmt)}</not_before><not_after>{end.strftime(fmt)}</not_after></validity>
      <allow_rule>
        {domains_xml(lo, hi)}{rules("publish", publish, drone_id)}{rules("subscribe", subscribe, drone_id)}
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def parse_ids(text: str) -> list[int]:
    try:
        ids = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected comma-separated drone ids") from None
    if not ids or any(not 0 <= i <= 9999 for i in ids) or len(set(ids)) != len(ids):
        raise argparse.ArgumentTypeError(f"'{text}': ids must be distinct, within 0-9999")
    return ids


def parse_domains(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"(\d+)(?:-(\d+))?", text.strip())
    if not m:
        raise argparse.ArgumentTypeError(f"'{text}': expected a domain id or a range like "
                                         f"0-{MAX_SECURE_DOMAIN}")
    lo = int(m.group(1))
    hi = int(m.group(2)) if m.group(2) else lo
    if not 0 <= lo <= hi <= MAX_SECURE_DOMAIN:
        raise argparse.ArgumentTypeError(
            f"'{text}': domains must be within 0-{MAX_SECURE_DOMAIN} (the documents' limit), "
            f"low to high")
    return lo, hi


def scenario_ids(scenario: Path, supervisor: Path) -> list[int]:
    try:
        return runs.vehicle_ids(supervisor, scenario)
    except runs.ScenarioRefused as e:
        raise KeystoreError(str(e)) from None


def make(out: Path, ids: list[int], days: int, domains: tuple[int, int], force: bool) -> None:
    if out.exists() and any(out.iterdir()):
        if not force:
            raise KeystoreError(f"{out} is not empty (use --force to replace it)")
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    ca = out / "ca"
    ca.mkdir(mode=0o700, exist_ok=True)
    ca_days = max(days, 1) + 1  # the CAs outlive what they sign (valid even for --days -1)
    make_ca(ca, out, "identity_ca", "shoal identity CA", ca_days)
    make_ca(ca, out, "permissions_ca", "shoal permissions CA", ca_days)
    lo, hi = domains
    sign(out, governance(lo, hi), out / "governance.p7s")
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    start, end = now - datetime.timedelta(minutes=5), now + datetime.timedelta(days=days)
    grants = [(run_keystore.PLANT, PLANT_PUBLISH, PLANT_SUBSCRIBE, None),
              (run_keystore.SUPERVISOR, SUPERVISOR_PUBLISH, SUPERVISOR_SUBSCRIBE, None),
              (run_keystore.VIEW, VIEW_PUBLISH, VIEW_SUBSCRIBE, None)]
    grants += [(run_keystore.drone_identity(i), DRONE_PUBLISH, DRONE_SUBSCRIBE, i) for i in ids]
    for name, pub, sub, drone_id in grants:
        make_identity(out, name, days)
        sign(out, permissions(name, pub, sub, drone_id, lo, hi, start, end),
             out / name / "permissions.p7s")
    print(f"shoal-keystore: {out}: 2 CAs, governance for domains {lo}-{hi}, "
          f"{len(grants)} identities (plant, supervisor, view, drones {','.join(map(str, ids))}), "
          f"valid {days} days", file=sys.stderr)


def end_of(cert: Path) -> datetime.datetime:
    text = openssl("x509", "-in", str(cert), "-noout", "-enddate").decode().strip()
    return datetime.datetime.strptime(text.split("=", 1)[1], "%b %d %H:%M:%S %Y %Z").replace(
        tzinfo=datetime.timezone.utc)


def check(out: Path, margin_days: float) -> list[str]:
    """Every problem of the keystore, one line each (empty: all good)."""
    problems = []
    limit = datetime.datetime.now(datetime.timezone.utc) + datetime.timedelta(days=margin_days)
    for f in run_keystore.SHARED_FILES:
        if not (out / f).is_file():
            problems.append(f"{out / f}: missing")
    if problems:
        return problems
    names = sorted(p.name for p in out.iterdir() if (p / "cert.pem").is_file())
    if not names:
        problems.append(f"{out}: no identity (no <name>/cert.pem)")
    for ca in ("identity_ca.pem", "permissions_ca.pem"):
        if end_of(out / ca) < limit:
            problems.append(f"{out / ca}: expires {end_of(out / ca):%Y-%m-%d %H:%M} UTC, "
                            f"within the margin of {margin_days:g} days")
    docs = [out / "governance.p7s", *[out / n / "permissions.p7s" for n in names]]
    for doc in docs:
        try:
            text = openssl("smime", "-verify", "-in", str(doc), "-CAfile",
                           str(out / "permissions_ca.pem"), "-text").decode(errors="replace")
        except KeystoreError as e:
            problems.append(f"{doc}: not signed by {out / 'permissions_ca.pem'} ({e})")
            continue
        if doc.name == "permissions.p7s":
            m = re.search(r"<not_after>\s*(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2})", text)
            if not m:
                problems.append(f"{doc}: no <validity><not_after> in the grant")
            else:
                end = datetime.datetime.strptime(m.group(1), "%Y-%m-%dT%H:%M:%S").replace(
                    tzinfo=datetime.timezone.utc)
                if end < limit:
                    problems.append(f"{doc}: the grant ends {end:%Y-%m-%d %H:%M} UTC, within "
                                    f"the margin of {margin_days:g} days")
    for n in names:
        cert, key = out / n / "cert.pem", out / n / "key.pem"
        try:
            openssl("verify", "-CAfile", str(out / "identity_ca.pem"), str(cert))
        except KeystoreError as e:
            problems.append(f"{cert}: not issued by {out / 'identity_ca.pem'} ({e})")
            continue
        if end_of(cert) < limit:
            problems.append(f"{cert}: expires {end_of(cert):%Y-%m-%d %H:%M} UTC, within the "
                            f"margin of {margin_days:g} days")
        if not key.is_file():
            problems.append(f"{key}: missing")
        elif key.stat().st_mode & 0o077:
            problems.append(f"{key}: readable by others (mode {key.stat().st_mode & 0o777:o}); "
                            f"chmod 600")
    return problems


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="shoal-keystore", description=__doc__.split("\n\n")[0])
    add_version_flag(p)
    sub = p.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("make", help="make a keystore")
    m.add_argument("dir", type=Path)
    who = m.add_mutually_exclusive_group(required=True)
    who.add_argument("--drones", type=parse_ids, help="drone ids, comma-separated")
    who.add_argument("--scenario", type=Path, help="take the drone ids from a scenario")
    m.add_argument("--days", type=int, default=30, help="validity of certificates and "
                   "permissions (default 30; -1 makes them expired, for tests)")
    m.add_argument("--domains", type=parse_domains, default=(0, MAX_SECURE_DOMAIN),
                   help=f"DDS domain id or range the documents allow (default "
                        f"0-{MAX_SECURE_DOMAIN}; Cyclone's security documents stop at "
                        f"{MAX_SECURE_DOMAIN})")
    m.add_argument("--supervisor", type=Path, default=paths.SUPERVISOR,
                   help="shoal-supervisor, to read --scenario")
    m.add_argument("--force", action="store_true", help="replace a non-empty DIR")
    c = sub.add_parser("check", help="verify a keystore")
    c.add_argument("dir", type=Path)
    c.add_argument("--margin-days", type=float, default=1.0,
                   help="fail when something expires within this many days (default 1)")
    a = p.parse_args(argv)
    try:
        if a.cmd == "make":
            if not -1 <= a.days <= 3650 or a.days == 0:
                p.error(f"--days {a.days}: must be within 1-3650 (or -1)")
            ids = a.drones if a.drones else scenario_ids(a.scenario, a.supervisor)
            make(a.dir.resolve(), ids, a.days, a.domains, a.force)
            return EXIT_OK
        problems = check(a.dir.resolve(), a.margin_days)
        for line in problems:
            print(f"shoal-keystore: {line}", file=sys.stderr)
        if not problems:
            print(f"shoal-keystore: {a.dir}: every signature and certificate verifies, nothing "
                  f"expires within {a.margin_days:g} days", file=sys.stderr)
        return EXIT_ERROR if problems else EXIT_OK
    except (KeystoreError, OSError) as e:
        print(f"shoal-keystore: {e}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
