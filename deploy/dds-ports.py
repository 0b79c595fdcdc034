#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Keep the kernel from handing out DDS domains' fixed ports as ephemeral ones.

  dds-ports.py check            which domains' fixed ports the kernel may hand
                                out (exit 1 if any, 0 if none)
  dds-ports.py reserve          add them to net.ipv4.ip_local_reserved_ports
                                (root; what was reserved before stays)
  dds-ports.py reserve --persist
                                and write /etc/sysctl.d/60-shoal-dds-ports.conf
                                so the next boot reserves them too

Cyclone DDS binds two fixed ports per domain (7400 + 250 * domain and one
above); every other socket of every process takes an ephemeral port. For
domains 102-214 the fixed ports lie in Linux's ephemeral range 32768-60999:
if some socket holds one when a participant starts on that domain, the
participant fails ("failed to bind to ANY:<port>: address in use"). Reserving
the ports removes that chance; domains 0-101 and 215-232 never need it.
deploy/setup.sh runs `reserve --persist`. A network namespace has its own
port space and reservations: the launcher's emulated hosts start empty.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from shoal_deploy import dds_ports  # noqa: E402
from shoal_deploy.constants import EXIT_ERROR, EXIT_OK  # noqa: E402
from shoal_deploy.version import add_version_flag  # noqa: E402


def read(path: str) -> str:
    try:
        return Path(path).read_text()
    except OSError as e:
        raise dds_ports.PortsError(f"{path}: {e.strerror}") from None


def kernel_state() -> tuple[tuple[int, int], dds_ports.Ranges]:
    ephemeral = dds_ports.parse_port_range(read(dds_ports.PORT_RANGE_FILE))
    return ephemeral, dds_ports.parse_port_list(read(dds_ports.RESERVED_PORTS_FILE))


def check() -> int:
    ephemeral, reserved = kernel_state()
    exposed = dds_ports.exposed_domains(ephemeral, reserved)
    if not exposed:
        print(f"dds-ports: no domain's fixed ports are in the ephemeral range "
              f"{ephemeral[0]}-{ephemeral[1]} unreserved")
        return EXIT_OK
    print(f"dds-ports: domains {dds_ports.describe_domains(exposed)} have fixed ports in the "
          f"ephemeral range {ephemeral[0]}-{ephemeral[1]} that are not reserved "
          f"(deploy/dds-ports.py reserve)")
    return 1


def reserve(persist: bool) -> int:
    ephemeral, reserved = kernel_state()
    wanted = dds_ports.reservation(ephemeral, reserved)
    text = dds_ports.format_port_list(wanted)
    if wanted != reserved:
        try:
            Path(dds_ports.RESERVED_PORTS_FILE).write_text(text + "\n")
        except OSError as e:
            raise dds_ports.PortsError(
                f"{dds_ports.RESERVED_PORTS_FILE}: {e.strerror} (reserving ports needs root "
                f"and a writable /proc/sys)") from None
        now = dds_ports.parse_port_list(read(dds_ports.RESERVED_PORTS_FILE))
        if now != wanted:
            raise dds_ports.PortsError(f"{dds_ports.RESERVED_PORTS_FILE}: the kernel kept "
                                       f"{dds_ports.format_port_list(now)!r}, not {text!r}")
    added = sum(hi - lo + 1 for lo, hi in wanted) - sum(hi - lo + 1 for lo, hi in reserved)
    print(f"dds-ports: {added} ports newly reserved; net.ipv4.ip_local_reserved_ports now "
          f"keeps every domain's fixed ports out of the ephemeral range "
          f"{ephemeral[0]}-{ephemeral[1]}")
    if persist:
        conf = Path(dds_ports.SYSCTL_CONF)
        body = ("# Written by shoal's deploy/dds-ports.py: the fixed RTPS ports of DDS domains\n"
                "# (7400 + 250 * domain, and one above) that lie in the ephemeral port range,\n"
                "# so that no socket is handed one of them (and with them any ports that\n"
                "# were reserved when it ran).\n"
                f"net.ipv4.ip_local_reserved_ports = {text}\n")
        try:
            conf.write_text(body)
        except OSError as e:
            raise dds_ports.PortsError(f"{conf}: {e.strerror}") from None
        print(f"dds-ports: {conf} written (applied again at boot)")
    return EXIT_OK


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="dds-ports.py", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_version_flag(p)
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("check", help="which domains' fixed ports the kernel may hand out")
    r = sub.add_parser("reserve", help="reserve them (root)")
    r.add_argument("--persist", action="store_true",
                   help=f"also write {dds_ports.SYSCTL_CONF}")
    a = p.parse_args(argv)
    try:
        return check() if a.cmd == "check" else reserve(a.persist)
    except dds_ports.PortsError as e:
        print(f"dds-ports: {e}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
