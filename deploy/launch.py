#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""shoal-launch: one run of a scenario as separate processes on this machine.

Starts one shoal-plant, one shoal-drone per vehicle of the scenario and one
shoal-supervisor, all on one DDS domain of their own, with the single-machine
Cyclone DDS configuration (deploy/cyclonedds-loopback.xml) unless
CYCLONEDDS_URI or --dds-config says otherwise. Each process logs into
<run folder>/logs/. Ctrl-C (SIGINT) or SIGTERM is passed on to every process,
so the supervisor still writes the run folder with what it recorded; a second
Ctrl-C kills them. With --respawn N a drone process that dies during the run
(crash, kill -9, failure exit) is started again, up to N times with a backoff
(0.5 s, 1 s, 2 s, ... at most 8 s); the new process joins the run in progress
from the run control, with its controller's initial adaptive state, and its
output goes on in the same log.

With --netns every process runs on an emulated host of its own: a network
namespace with one interface on a bridge (deploy/netns.py), discovery by
multicast or, with --discovery unicast, by a peer list; --loss and
--link-loss drop packets on the bridge (nftables). The namespaces are deleted
when the launcher ends. No process outlives the launcher: each child gets
PR_SET_PDEATHSIG, and stragglers are terminated, then killed, at the end.

Before any process starts, the DDS configuration the processes would get is
checked (check_dds_config): every file must exist and be readable, be
well-formed XML, have the root CycloneDDS and only elements Cyclone knows at
its first levels; then Cyclone DDS itself parses it (a DDS domain created and
deleted at once in a helper process, no participant). Each problem is one
line, file:line[:column]: what; the launcher then exits with status 2.

Exit status: the supervisor's (0 run ok, 2 bad scenario or flags, 3 run
failed, 4 completed degraded, 130 interrupted), 2 for a bad DDS
configuration, 1 when the launcher itself fails or some other process
crashed while the run was reported ok.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import json
import os
import random
import re
import signal
import subprocess
import sys
import time
import xml.parsers.expat
from pathlib import Path

import netns
from shoal_deploy import children, dds_ports, keystore, paths, runs
from shoal_deploy.children import Child
from shoal_deploy.version import add_version_flag
from shoal_deploy.constants import (AUTO_DOMAINS, CLEAN_EXITS, EXIT_BAD_INPUT, EXIT_ERROR,
                                    EXIT_GRACE_S, EXIT_INTERRUPTED, EXIT_OK, MAX_DOMAIN,
                                    TERM_GRACE_S)

RESPAWN_BACKOFF_S = (0.5, 8.0)  # first delay, cap; doubles after each respawn
# The elements Cyclone DDS (0.10, Debian's) takes under //CycloneDDS/Domain
# (its configuration reference; it has no ThreadPool any more). It also takes
# them directly under //CycloneDDS, as settings moved to Domain, with a warning.
DDS_DOMAIN_ELEMENTS = ("Compatibility", "Discovery", "General", "Internal", "Partitioning",
                       "Security", "SharedMemory", "SSL", "Sizing", "TCP", "Threads", "Tracing")
DDS_CHECK_TIMEOUT_S = 20.0  # Cyclone's own parse takes milliseconds


class Interrupted(Exception):
    """Ctrl-C before every process was started: start no more."""


class LaunchError(Exception):
    """A problem found before any process was started (bad flag, missing binary)."""


class BadScenario(LaunchError):
    """The scenario does not load: exit status 2, like the supervisor's."""


class BadDdsConfig(LaunchError):
    """Problems with the DDS configuration, one line each (exit status 2)."""

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = problems


def dds_config_problems(path: Path) -> list[str]:
    """The launcher's own checks of one Cyclone DDS configuration file, each
    problem as "file:line[:column]: what": the file exists and is readable, is
    well-formed XML (expat's message, column from 1), its root is CycloneDDS,
    and the elements under CycloneDDS and under CycloneDDS/Domain are ones
    Cyclone knows (DDS_DOMAIN_ELEMENTS; names in any case, as Cyclone reads
    them). Deeper elements, attributes and values are left to Cyclone's parse
    (cyclone_config_problems)."""
    name = str(path)
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        return [f"{name}: no such file"]
    except IsADirectoryError:
        return [f"{name}: is a folder, not a configuration file"]
    except OSError as e:
        return [f"{name}: cannot read it: {e.strerror or e}"]

    problems: list[str] = []
    stack: list[str] = []
    known = {n.lower(): n for n in DDS_DOMAIN_ELEMENTS}
    parser = xml.parsers.expat.ParserCreate()

    def unknown(line: int, tag: str, choices: list[str]) -> str:
        close = difflib.get_close_matches(tag.lower(), [c.lower() for c in choices], n=1)
        hint = ""
        if close:
            hint = " (did you mean " + next(c for c in choices if c.lower() == close[0]) + "?)"
        return f"{name}:{line}: //{'/'.join(stack)}: unknown element{hint}"

    def start(tag: str, _attrs) -> None:
        line = parser.CurrentLineNumber
        stack.append(tag)
        under = [t.lower() for t in stack[:-1]]
        if not under:
            if tag.lower() != "cyclonedds":
                problems.append(f"{name}:{line}: <{tag}>: the root element of a Cyclone DDS "
                                f"configuration file is <CycloneDDS>")
        elif under == ["cyclonedds"]:
            if tag.lower() != "domain" and tag.lower() not in known:
                problems.append(unknown(line, tag, ["Domain", *DDS_DOMAIN_ELEMENTS]))
        elif under == ["cyclonedds", "domain"]:
            if tag.lower() not in known:
                problems.append(unknown(line, tag, list(DDS_DOMAIN_ELEMENTS)))

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda _tag: stack.pop()
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as e:
        # The one slip Cyclone's own parser lets through: "--" in a comment.
        lines = data.split(b"\n")
        before = b"\n".join(lines[:e.lineno - 1] + [lines[e.lineno - 1][:e.offset]])
        hint = ""
        if before.rfind(b"<!--") > before.rfind(b"-->"):
            hint = " (in a comment: XML allows \"--\" in a comment only in its closing \"-->\")"
        problems.append(f"{name}:{e.lineno}:{e.offset + 1}: not well-formed XML: "
                        f"{xml.parsers.expat.ErrorString(e.code)}{hint}")
    return problems


def dds_config_files(uri: str) -> list[Path] | None:
    """The files a CYCLONEDDS_URI value names (comma-separated, each a path or
    a file:// URI, as Cyclone reads it); None when it also holds inline XML or
    a variable the launcher cannot expand, which only Cyclone's parse checks."""
    if "<" in uri:
        return None
    files = []
    for item in uri.split(","):
        item = item.strip()
        if not item:
            continue
        if item[:7].lower() == "file://":
            item = item[7:]
        item = os.path.expandvars(item)
        if "$" in item:
            return None
        files.append(Path(item))
    return files


# Run by cyclone_config_problems in a helper process: Cyclone DDS parses the
# configuration as the processes will (a domain, created and deleted; no
# participant, nothing sent). Exit 0 accepted, 1 refused (Cyclone says why on
# stderr), 3 no Cyclone DDS library to ask.
_CYCLONE_CHECK = r"""
import ctypes, ctypes.util, sys
lib = None
for name in (ctypes.util.find_library("ddsc"), "libddsc.so.0debian", "libddsc.so.0"):
    try:
        lib = ctypes.CDLL(name) if name else None
    except OSError:
        continue
    if lib is not None:
        break
if lib is None:
    sys.exit(3)
lib.dds_create_domain.restype = ctypes.c_int32
lib.dds_create_domain.argtypes = [ctypes.c_uint32, ctypes.c_char_p]
lib.dds_delete.argtypes = [ctypes.c_int32]
handle = lib.dds_create_domain(int(sys.argv[2]), sys.argv[1].encode())
if handle < 0:
    sys.exit(1)
lib.dds_delete(handle)
"""
# Cyclone's log lines: "<time> [<domain>] <thread>: <message>".
_CYCLONE_LOG_LINE = re.compile(r"^\d+\.\d+ \[\d+\]\s+[^:]*: (.*)$")
# Its configuration messages: "config: <path>: <what> (<input> line <n>)", the
# input named only when it changes.
_CYCLONE_CONFIG_LINE = re.compile(r"^config: (.*?)(?: \((?:(\S+) )?line (\d+)\))?$")
_CYCLONE_UNKNOWN = re.compile(r"^(/|//\S*): ([^\s:]+): unknown (element|attribute)$")
_CYCLONE_WARNING = re.compile(r"settings moved to|deprecated")


def cyclone_config_problems(uri: str, domain: int, label: str,
                            network_here: bool = True) -> list[str]:
    """Cyclone DDS's own verdict on a CYCLONEDDS_URI value for this domain, each
    problem as "file:line: what" from its messages. Any trace output goes to
    /dev/null during the check. A refusal that is not about the configuration
    (an interface that is not there) is reported as label: ... only when the
    processes will run in this network namespace (network_here). Without a
    Cyclone DDS library for python to load, there is nothing to ask: []."""
    env = {k: v for k, v in os.environ.items() if k != "CYCLONEDDS_URI"}
    quiet = "<Tracing><OutputFile>/dev/null</OutputFile></Tracing>"
    try:
        r = subprocess.run([sys.executable, "-c", _CYCLONE_CHECK, f"{uri},{quiet}", str(domain)],
                           env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                           timeout=DDS_CHECK_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return [f"{label}: Cyclone DDS did not finish reading it within "
                f"{DDS_CHECK_TIMEOUT_S:g} s"]
    if r.returncode != 1:
        return []
    problems: list[str] = []
    other: list[str] = []
    source = label
    for raw in r.stderr.splitlines():
        m = _CYCLONE_LOG_LINE.match(raw)
        text = (m.group(1) if m else raw).strip()
        c = _CYCLONE_CONFIG_LINE.match(text)
        if not c:
            if text:
                other.append(text)
            continue
        what, where, line = c.groups()
        if _CYCLONE_WARNING.search(what):
            continue
        if where:
            source = where[7:] if where[:7].lower() == "file://" else where
            if source.startswith("CYCLONEDDS_URI+"):
                source = "CYCLONEDDS_URI"
        u = _CYCLONE_UNKNOWN.match(what)
        if u:
            path = u.group(1).rstrip("/") or "/"
            what = (f"{path}/{u.group(2)}: unknown element" if u.group(3) == "element"
                    else f"{path}[@{u.group(2)}]: unknown attribute")
        problems.append(f"{source}:{line}: {what}" if line else f"{source}: {what}")
    if problems:
        return problems
    if not network_here:
        return []
    hints = [h for h in map(dds_ports.bind_failure_hint, other) if h]
    return [f"{label}: Cyclone DDS does not start with it: "
            f"{'; '.join(other) or 'it gives no reason'}" + "".join(f" ({h})" for h in hints)]


def check_dds_config(uri: str, domain: int, network_here: bool = True) -> list[str]:
    """Every problem with a CYCLONEDDS_URI value (one line each; [] when it is
    good): the launcher's checks of each file it names (dds_config_problems),
    then, if those pass, Cyclone DDS's own parse (cyclone_config_problems)."""
    files = dds_config_files(uri)
    problems = [p for f in files or [] for p in dds_config_problems(f)]
    if problems:
        return problems
    label = ", ".join(map(str, files)) if files else f"CYCLONEDDS_URI={uri}"
    return cyclone_config_problems(uri, domain, label, network_here)


def find_binary(bin_dir: Path, name: str) -> Path:
    path = paths.find_binary(bin_dir, name)
    if path is None:
        raise LaunchError(f"{name} not found in {bin_dir} (build first: deploy/build.sh, "
                          f"or pass --bin-dir)")
    return path


def vehicle_ids(supervisor: Path, scenario: Path) -> list[int]:
    """The scenario's vehicle ids, as the supervisor's validated loader reads them."""
    try:
        ids = runs.vehicle_ids(supervisor, scenario)
    except runs.ScenarioRefused as e:
        raise BadScenario(str(e)) from None
    if not ids:
        raise LaunchError(f"{scenario}: no vehicles")
    return ids


DEFAULT_VIEW = "127.0.0.1:8765"
VIEW_START_S = 15.0  # for shoal-view to listen


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="shoal-launch",
        description="Run a scenario as separate processes: one shoal-plant, one shoal-drone "
                    "per vehicle, one shoal-supervisor, on an isolated DDS domain.")
    add_version_flag(p)
    p.add_argument("scenario", type=Path, help="scenario YAML file")
    p.add_argument("--out", type=Path,
                   help="run folder (default: runs/<scenario>-<date>-<time> in the current "
                        "directory)")
    p.add_argument("--domain", type=int,
                   help=f"DDS domain id 0-{MAX_DOMAIN} (default: a random one in "
                        f"{AUTO_DOMAINS.start}-{AUTO_DOMAINS.stop - 1})")
    p.add_argument("--clock", choices=["lockstep", "realtime"],
                   help="override the scenario's clock")
    p.add_argument("--rate", type=float, default=1.0,
                   help="realtime: simulated seconds per wall-clock second (default 1)")
    p.add_argument("--bin-dir", type=Path, default=paths.BIN_DIR,
                   help="where shoal-plant, shoal-drone and shoal-supervisor are "
                        "(default: build/bin)")
    p.add_argument("--dds-config", type=Path,
                   help="Cyclone DDS XML configuration (default: $CYCLONEDDS_URI if set, "
                        "else deploy/cyclonedds-loopback.xml)")
    p.add_argument("--xmit-loss", type=float, metavar="PERCENT",
                   help="drop this share of every outgoing DDS packet, in every process "
                        "(Cyclone's Internal/Test/XmitLossiness): a really lossy transport")
    p.add_argument("--log-level", default="info",
                   choices=["trace", "debug", "info", "warn", "error", "critical", "off"])
    p.add_argument("--ready-timeout-s", type=float, default=30.0,
                   help="supervisor: wait this long for the plant and every drone")
    p.add_argument("--step-timeout-s", type=float, default=2.0,
                   help="plant, lockstep: wall-clock wait for each drone's command")
    p.add_argument("--lease-ms", type=float, default=None,
                   help="liveliness lease of every process (ms, default theirs: 500): a peer "
                        "silent this long is lost")
    n = p.add_argument_group("emulated hosts (root)")
    n.add_argument("--netns", action="store_true",
                   help="run every process in a network namespace of its own, joined by a "
                        "bridge (DDS configuration: deploy/cyclonedds-network.xml or "
                        "--dds-config; $CYCLONEDDS_URI is not used)")
    n.add_argument("--discovery", choices=["multicast", "unicast"], default="multicast",
                   help="--netns: SPDP multicast, or unicast to every host's address "
                        "(participant index auto)")
    n.add_argument("--loss", type=float, default=0.0, metavar="PERCENT",
                   help="--netns: drop this share of the packets on every link (nftables)")
    n.add_argument("--link-loss", action="append", default=[], metavar="HOST,HOST=PERCENT",
                   help="--netns: drop this share of the packets between two hosts, both "
                        "ways (hosts: plant, supervisor, drone-<id>); repeatable")
    n.add_argument("--netns-tag", metavar="TAG",
                   help="--netns: name the namespaces shoal-TAG-<host> (1-8 lowercase letters "
                        "or digits; default: from the launcher's pid)")
    sec = p.add_argument_group("DDS Security")
    sec.add_argument("--secure", action="store_true",
                     help="run with DDS Security: make a keystore for this scenario's processes "
                          "in <out>/keystore (deploy/keystore.py) unless --keystore names one")
    sec.add_argument("--keystore", type=Path,
                     help="run with DDS Security with the identities in this keystore "
                          "(implies --secure)")
    p.add_argument("--respawn", type=int, default=0, metavar="N",
                   help="start a drone process that dies during the run again, up to N times "
                        "per drone, with a backoff (default 0: never)")
    p.add_argument("--no-plot", action="store_true", help="do not draw the figures")
    p.add_argument("--no-mcap", action="store_true",
                   help="the supervisor records no run.mcap (for measuring what it costs)")
    p.add_argument("--view", nargs="?", const=DEFAULT_VIEW, metavar="ADDR:PORT",
                   help="also start shoal-view: the run live in a browser and in Foxglove "
                        f"(default {DEFAULT_VIEW}); it prints the URL")
    p.add_argument("--quiet", action="store_true",
                   help="do not echo the supervisor's output (it is still logged)")
    a = p.parse_args(argv)
    if a.domain is not None and not 0 <= a.domain <= MAX_DOMAIN:
        p.error(f"--domain {a.domain}: must be within 0-{MAX_DOMAIN}")
    if not 0.01 <= a.rate <= 1000.0:
        p.error(f"--rate {a.rate}: must be within 0.01-1000")
    if not a.scenario.is_file():
        p.error(f"scenario {a.scenario}: no such file")
    if a.xmit_loss is not None and not 0.0 <= a.xmit_loss <= 100.0:
        p.error(f"--xmit-loss {a.xmit_loss}: must be within 0-100 %")
    if not a.netns and (a.loss or a.link_loss or a.discovery != "multicast" or a.netns_tag):
        p.error("--discovery, --loss, --link-loss and --netns-tag need --netns")
    if not 0.0 <= a.loss <= 100.0:
        p.error(f"--loss {a.loss}: must be within 0-100 %")
    try:
        a.links = [netns.parse_link_loss(spec) for spec in a.link_loss]
    except netns.NetnsError as e:
        p.error(str(e))
    if a.netns and a.discovery == "unicast" and a.dds_config is not None:
        p.error("--discovery unicast writes its own DDS configuration; drop --dds-config")
    if not 0 <= a.respawn <= 100:
        p.error(f"--respawn {a.respawn}: must be within 0-100")
    if a.keystore is not None:
        if not a.keystore.is_dir():
            p.error(f"--keystore {a.keystore}: no such folder")
        a.secure = True
    return a


class Launcher:
    def __init__(self, args: argparse.Namespace):
        self.args = args
        self.children: list[Child] = []
        self.viewer: Child | None = None
        self.supervisor: Child | None = None
        self.interrupts = 0
        self.env: dict[str, str] = {}
        self.hosts: netns.Hosts | None = None

    def on_signal(self, signum, _frame) -> None:
        self.interrupts += 1
        sig = signal.SIGINT if self.interrupts == 1 else signal.SIGKILL
        if self.interrupts == 1:
            print(f"\nshoal-launch: {signal.Signals(signum).name}, stopping every process "
                  f"(again to kill)", file=sys.stderr, flush=True)
        self.stop_all(sig)

    def start(self, child: Child, env: dict[str, str], echo: bool) -> None:
        if self.interrupts:
            raise Interrupted()
        self.env = env
        self.spawn(child, echo, append=False)
        self.children.append(child)

    def spawn(self, child: Child, echo: bool, append: bool) -> None:
        child.start(self.env, echo, append)

    def ended_early(self, c: Child) -> bool:
        """Whether a process that ended before the supervisor did so badly."""
        rc = c.proc.returncode
        return not (rc == EXIT_OK or (rc == EXIT_INTERRUPTED and self.interrupts))

    def maybe_respawn(self, c: Child) -> bool:
        """Schedules or performs a respawn of a drone that died; whether it did."""
        now = time.monotonic()
        if c.respawn_at is None:
            if (not c.respawnable or self.interrupts or c.respawns >= self.args.respawn
                    or not self.ended_early(c)):
                return False
            first, cap = RESPAWN_BACKOFF_S
            delay = min(cap, first * 2 ** c.respawns)
            c.exits.append(c.describe_exit())
            tail = c.tail()
            print(f"shoal-launch: {c.name} ended early ({c.describe_exit()}); starting it again "
                  f"in {delay:g} s ({c.respawns + 1} of {self.args.respawn}); log {c.log_path}"
                  + (f"\n{tail}" if tail else ""), file=sys.stderr, flush=True)
            c.respawn_at = now + delay
            return True
        if self.interrupts:
            c.respawn_at = None
            return False
        if now >= c.respawn_at:
            c.respawn_at = None
            c.respawns += 1
            c.cpu_before_s += c.cpu_s
            c.cpu_s = 0.0
            with open(c.log_path, "ab") as log:
                log.write(f"--- shoal-launch: started again ({c.respawns} of "
                          f"{self.args.respawn}) after {c.exits[-1]} ---\n".encode())
            self.spawn(c, False, append=True)
            if self.interrupts:  # a Ctrl-C between the check above and the start
                c.proc.send_signal(signal.SIGINT)
        return True

    def report_exit(self, c: Child) -> None:
        if c.reported:
            return
        c.reported = True
        rc = c.proc.returncode
        if c is self.supervisor or rc == 0:
            return
        if rc == EXIT_INTERRUPTED and (self.interrupts or c is self.viewer):
            return
        tail = c.tail()
        spent = (" (no respawns left)"
                 if c.respawnable and self.args.respawn and c.respawns >= self.args.respawn
                 else "")
        print(f"shoal-launch: {c.name} ended early ({c.describe_exit()}){spent}; log {c.log_path}"
              + (f"\n{tail}" if tail else ""), file=sys.stderr, flush=True)

    def run(self) -> int:
        a = self.args
        bin_dir = a.bin_dir.resolve()
        plant = find_binary(bin_dir, "shoal-plant")
        drone = find_binary(bin_dir, "shoal-drone")
        supervisor = find_binary(bin_dir, "shoal-supervisor")
        scenario = a.scenario.resolve()
        domain = a.domain if a.domain is not None else random.choice(AUTO_DOMAINS)

        env = dict(os.environ)
        if a.dds_config is not None:
            env["CYCLONEDDS_URI"] = f"file://{a.dds_config.resolve()}"
        elif a.netns:
            env["CYCLONEDDS_URI"] = f"file://{paths.NETWORK_DDS_CONFIG}"
        elif not env.get("CYCLONEDDS_URI"):
            env["CYCLONEDDS_URI"] = f"file://{paths.LOOPBACK_DDS_CONFIG}"
        # Checked before anything starts (and before the run folder exists);
        # --discovery unicast writes its own configuration below. Across
        # network namespaces, only the configuration itself is Cyclone's to
        # judge here: the interfaces are the emulated hosts'.
        if not (a.netns and a.discovery == "unicast"):
            problems = check_dds_config(env["CYCLONEDDS_URI"], domain, network_here=not a.netns)
            if problems:
                raise BadDdsConfig(problems)

        ids = vehicle_ids(supervisor, scenario)
        out = a.out
        if out is None:
            out = paths.stamped_run_folder(scenario.stem)
        out = out.resolve()
        logs = out / "logs"
        logs.mkdir(parents=True, exist_ok=True)

        hosts = contextlib.nullcontext()
        if a.netns:
            reason = netns.why_unavailable()
            if reason:
                raise LaunchError(f"--netns: {reason}")
            names = ["plant", *[f"drone-{i}" for i in ids], "supervisor"]
            tag = a.netns_tag or f"{os.getpid() % 100000:05d}{random.choice('abcdefghjk')}"
            try:
                hosts = netns.Hosts(names, tag, a.loss, a.links)
            except netns.NetnsError as e:
                raise LaunchError(f"--netns: {e}") from e
            if a.discovery == "unicast":
                uni = logs / "cyclonedds-unicast.xml"
                uni.write_text(hosts.unicast_config())
                env["CYCLONEDDS_URI"] = f"file://{uni}"
        if a.xmit_loss is not None:
            # Cyclone reads a list of configurations from CYCLONEDDS_URI; this
            # one adds the packet loss to whatever the first one says.
            lossy = logs / "cyclonedds-xmit-loss.xml"
            permille = round(a.xmit_loss * 10)
            lossy.write_text(
                '<CycloneDDS xmlns="https://cdds.io/config"><Domain id="any"><Internal><Test>'
                f'<XmitLossiness>{permille}</XmitLossiness></Test></Internal></Domain>'
                '</CycloneDDS>\n')
            env["CYCLONEDDS_URI"] = env["CYCLONEDDS_URI"] + f",file://{lossy}"
            print(f"shoal-launch: every process drops {permille} per mille of its outgoing "
                  f"DDS packets", file=sys.stderr, flush=True)
        self.keystore = None
        if a.secure:
            self.keystore = self.prepare_keystore(a, scenario, ids, domain, out)
        print(f"shoal-launch: {scenario.name}: plant, {len(ids)} drones, supervisor on DDS "
              f"domain {domain}{' with DDS Security' if self.keystore else ''}; logs in {logs}",
              file=sys.stderr, flush=True)
        try:
            with hosts:
                return self.run_on(hosts, a, env, plant, drone, supervisor, scenario, ids,
                                   domain, out)
        except netns.NetnsError as e:
            raise LaunchError(f"--netns: {e}") from e

    def prepare_keystore(self, a, scenario: Path, ids: list[int], domain: int,
                         out: Path) -> Path:
        """The keystore to run with: --keystore (checked to hold every identity), or a new one."""
        if a.keystore is not None:
            ks = a.keystore.resolve()
            missing = keystore.missing_identities(ks, ids)
            if missing:
                raise LaunchError(f"--keystore {ks}: no identity for {', '.join(missing)} "
                                  f"(make one with deploy/keystore.py make --scenario "
                                  f"{scenario})")
            return ks
        why = keystore.domain_problem(domain)
        if why:
            raise LaunchError(f"--secure: {why}")
        ks = out / "keystore"
        try:
            # The run needs no CA key: none is left in the run folder.
            keystore.make_run_keystore(ks, ids, domain)
        except keystore.KeystoreError as e:
            raise LaunchError(f"--secure: cannot make a keystore: {e}") from None
        return ks

    def run_on(self, hosts, a, env, plant, drone, supervisor, scenario, ids, domain,
               out) -> int:
        if isinstance(hosts, netns.Hosts):
            self.hosts = hosts
            loss = ""
            if a.loss:
                loss += f"; {a.loss:g} % loss on every link"
            for link in a.links:
                loss += f"; {link.percent:g} % loss between {link.a} and {link.b}"
            print(f"shoal-launch: {len(hosts.names)} emulated hosts (network namespaces "
                  f"shoal-{hosts.tag}-*, {netns.SUBNET}), {a.discovery} discovery{loss}",
                  file=sys.stderr, flush=True)
        try:
            self.start_all(a, env, plant, drone, supervisor, scenario, ids, domain, out)
        except Interrupted:
            print("shoal-launch: interrupted while starting; stopping what runs",
                  file=sys.stderr, flush=True)
            children.stop([c.proc for c in self.children], TERM_GRACE_S, signal.SIGINT)
            return EXIT_INTERRUPTED
        code = self.supervise(out)
        if self.hosts is not None:
            dropped = self.hosts.dropped()
            if dropped is not None:
                print(f"shoal-launch: the bridge dropped {dropped} packets", file=sys.stderr)
        return code

    def write_process_stats(self, out: Path) -> None:
        """logs/processes.json: CPU time and peak RSS of every process, and a line."""
        rows = [{"name": c.name, "cpu_s": round(c.cpu_before_s + c.cpu_s, 3),
                 "peak_rss_mb": round(c.peak_rss_kb / 1024, 2), "exit": c.describe_exit(),
                 "respawns": c.respawns} for c in self.children]
        try:
            (out / runs.LOGS / runs.PROCESSES).write_text(json.dumps(rows, indent=1) + "\n")
        except OSError as e:
            print(f"shoal-launch: cannot write processes.json: {e}", file=sys.stderr)
        drones = [r for r in rows if r["name"].startswith("drone")]
        parts = [f"{r['name']} {r['cpu_s']:.2f} s {r['peak_rss_mb']:.1f} MB" for r in rows
                 if not r["name"].startswith("drone")]
        if drones:
            cpu = [r["cpu_s"] for r in drones]
            rss = [r["peak_rss_mb"] for r in drones]
            parts.append(f"{len(drones)} drones {min(cpu):.2f}-{max(cpu):.2f} s "
                         f"{min(rss):.1f}-{max(rss):.1f} MB")
        print(f"shoal-launch: CPU time, peak RSS: {'; '.join(parts)}", file=sys.stderr)

    def wrap(self, host: str, argv: list[str]) -> list[str]:
        return self.hosts.wrap(host, argv) if self.hosts is not None else argv

    def stop_all(self, sig) -> None:
        children.signal_all([c.proc for c in self.children], sig)

    def start_all(self, a, env, plant, drone, supervisor, scenario, ids, domain, out) -> None:
        logs = out / "logs"
        common = ["--domain", str(domain), "--log-level", a.log_level]
        if a.lease_ms is not None:
            common += ["--lease-ms", f"{a.lease_ms:g}"]
        if self.keystore is not None:
            common += ["--keystore", str(self.keystore)]
        if a.view:
            # First, so it sees the run from its start; it only reads.
            viewer = find_binary(plant.parent, "shoal-view")
            self.viewer = Child("view", self.wrap("supervisor", [str(viewer), *common,
                                                                 "--listen", a.view]),
                                logs / "view.log")
            self.start(self.viewer, env, False)
            self.announce_view()
        self.start(Child("plant", self.wrap("plant", [str(plant), *common, "--step-timeout-s",
                                                       str(a.step_timeout_s)]),
                         logs / "plant.log"), env, False)
        for i in ids:
            self.start(Child(f"drone {i}", self.wrap(f"drone-{i}", [str(drone), "--id", str(i),
                                                                     *common]),
                             logs / f"drone-{i}.log", respawnable=True), env, False)
        sup_argv = [str(supervisor), str(scenario), "--out", str(out), *common,
                    "--ready-timeout-s", str(a.ready_timeout_s)]
        sup_argv += ["--rate", str(a.rate)]
        if a.clock:
            sup_argv += ["--clock", a.clock]
        if not a.no_plot:
            sup_argv += ["--plot", str(paths.PLOT_RUN)]
        if a.no_mcap:
            sup_argv.append("--no-mcap")
        if a.quiet or not sys.stderr.isatty():
            sup_argv.append("--no-progress")
        self.supervisor = Child("supervisor", self.wrap("supervisor", sup_argv),
                                logs / "supervisor.log")
        self.start(self.supervisor, env, not a.quiet)

    def announce_view(self) -> None:
        """Prints the viewer's URL once it listens (it prints it; port 0 picks
        one), or why it could not start: the run goes on without it."""
        deadline = time.monotonic() + VIEW_START_S
        while time.monotonic() < deadline:
            text = self.viewer.log_path.read_text(errors="replace") \
                if self.viewer.log_path.exists() else ""
            m = re.search(r"shoal-view: (http://\S+/)", text)
            if m:
                url = m.group(1)
                print(f"shoal-launch: watch the run at {url} (Foxglove: open connection, "
                      f"Foxglove WebSocket, {url.replace('http://', 'ws://')})",
                      file=sys.stderr, flush=True)
                return
            if self.viewer.poll() is not None:
                break
            time.sleep(0.05)
        print(f"shoal-launch: shoal-view did not start ({self.viewer.describe_exit()}); the run "
              f"goes on without it:\n{self.viewer.tail()}", file=sys.stderr, flush=True)
        self.viewer.reported = True

    def supervise(self, out: Path) -> int:
        # Until the supervisor ends, report any other process that ends.
        while self.supervisor.poll() is None:
            for c in self.children:
                if c.poll() is not None and not c.reported and not self.maybe_respawn(c):
                    self.report_exit(c)
            time.sleep(0.1)
        for t in self.supervisor.tee_threads:
            t.join(timeout=5.0)

        # The viewer serves until told: it goes with the run.
        if self.viewer is not None and self.viewer.poll() is None:
            children.stop([self.viewer.proc], TERM_GRACE_S, signal.SIGINT)
        # The supervisor sent STOP: the others leave by themselves, or are made to.
        stragglers = children.still_running(self.children, EXIT_GRACE_S)
        for c in stragglers:
            print(f"shoal-launch: {c.name} still running {EXIT_GRACE_S:.0f} s after the "
                  f"supervisor ended, terminating it", file=sys.stderr, flush=True)
        children.stop([c.proc for c in stragglers], TERM_GRACE_S)
        crashed = False
        for c in self.children:
            self.report_exit(c)
            # A process that had to be terminated, or that failed, spoils an ok
            # run; a drone started again just before the run ended may have
            # missed it and wait on: that one is not a failure.
            if c is self.viewer:
                continue
            if c is not self.supervisor and ((c in stragglers and not c.respawns)
                                             or (c not in stragglers
                                                 and c.proc.returncode not in CLEAN_EXITS)):
                crashed = True

        self.write_process_stats(out)
        code = self.supervisor.proc.returncode
        summary = out / runs.SUMMARY
        figures = sorted(out.glob("*.png"))
        print(f"shoal-launch: supervisor {self.supervisor.describe_exit()}; run folder {out}",
              file=sys.stderr)
        if summary.is_file():
            print(f"shoal-launch: summary {summary}", file=sys.stderr)
        if figures:
            print(f"shoal-launch: figures {', '.join(f.name for f in figures)} in {out}",
                  file=sys.stderr)
        for c in self.children:
            if c.respawns:
                print(f"shoal-launch: {c.name} was started again {c.respawns} time"
                      f"{'s' if c.respawns > 1 else ''} (after {', '.join(c.exits)})",
                      file=sys.stderr)
        sys.stderr.flush()
        if code < 0:
            return EXIT_ERROR
        if code == EXIT_OK and crashed:
            return EXIT_ERROR
        return code


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    launcher = Launcher(args)
    signal.signal(signal.SIGINT, launcher.on_signal)
    signal.signal(signal.SIGTERM, launcher.on_signal)
    try:
        return launcher.run()
    except BadDdsConfig as e:
        for problem in e.problems:
            print(f"shoal-launch: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BadScenario as e:
        print(f"shoal-launch: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except LaunchError as e:
        print(f"shoal-launch: {e}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
