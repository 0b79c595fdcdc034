#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""shoal-compose: a scenario as a container swarm, one container per process.

  compose.py image                      build the shoal image (podman or docker)
  compose.py generate SCENARIO DIR      write DIR/compose.yaml for the scenario
  compose.py run DIR                    bring the swarm up, wait for the run, bring it down

`generate` writes a self-contained folder: compose.yaml (one service for the
plant, one for the supervisor, one per drone, each running its own
executable; with --view also one for shoal-view, published on the host),
scenario.yaml (a copy: every container reads the same file at
/etc/shoal/scenario.yaml), cyclonedds.xml (mounted into every container) and
runs/ (mounted at /runs: the supervisor writes the run folder there). The
file is plain docker-compose (version 3.8): `docker compose up` runs it where
a Docker engine is, `podman-compose up` where podman is.

`run` is what a user types after `generate`: it starts the services
detached (printing the viewer's URL when there is one), waits for the
supervisor to end, keeps every service's log in the
run folder (logs/<service>.log), reports a service that ended badly, brings
the swarm down (containers and network removed, also after a failure or
Ctrl-C) and draws the figures on the host. Exit status: the supervisor's (0
run ok, 2 bad scenario, 3 run failed), 1 when the swarm could not be run or
another service failed while the run was reported ok.
"""

from __future__ import annotations

import argparse
import ipaddress
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from shoal_deploy import keystore, paths, runs
from shoal_deploy import version
from shoal_deploy.version import add_version_flag
from shoal_deploy.constants import (CLEAN_EXITS, CONTAINER_STOP_GRACE_S, EXIT_ERROR,
                                    EXIT_GRACE_S, EXIT_INTERRUPTED, EXIT_OK, MAX_DOMAIN)

DOCKERFILE = paths.CONTAINERS / "Dockerfile"
CONTAINERS_CONF = paths.CONTAINERS / "containers.conf"
BASE_IMAGE_SCRIPT = paths.CONTAINERS / "base-image.sh"
DEFAULT_IMAGE = "shoal:latest"
BASE_IMAGE = "shoal-debian:bookworm"
# The unprivileged user the image runs as (Dockerfile's SHOAL_UID).
IMAGE_UID = 10001
KEYSTORE_IN_CONTAINER = "/etc/shoal/keystore"
SCENARIO_IN_CONTAINER = "/etc/shoal/scenario.yaml"
DDS_CONFIG_IN_CONTAINER = "/etc/shoal/cyclonedds.xml"
# shoal-view in its container: every interface of the container's own
# network, published on the host at the --view address.
VIEW_PORT_IN_CONTAINER = 8765
DEFAULT_VIEW = "127.0.0.1:8765"


class ComposeError(Exception):
    """Something the user can fix: named, no traceback."""


# --- engines ---------------------------------------------------------------

def container_env() -> dict[str, str]:
    env = dict(os.environ)
    # podman on a machine without systemd needs runc, cgroupfs and larger
    # ulimits (deploy/containers/containers.conf). A CONTAINERS_CONF already
    # set is kept (podman then reads that file instead of this one).
    env.setdefault("CONTAINERS_CONF", str(CONTAINERS_CONF))
    return env


def engine() -> str:
    """podman where it is installed (no daemon needed), else docker."""
    for name in ("podman", "docker"):
        if shutil.which(name):
            return name
    raise ComposeError("neither podman nor docker is installed "
                       "(Debian: apt-get install podman podman-compose)")


def compose_cmd(eng: str) -> list[str]:
    if eng == "podman":
        if not shutil.which("podman-compose"):
            raise ComposeError("podman-compose is not installed (apt-get install podman-compose)")
        return ["podman-compose"]
    r = subprocess.run(["docker", "compose", "version"], capture_output=True, check=False)
    if r.returncode == 0:
        return ["docker", "compose"]
    if shutil.which("docker-compose"):
        return ["docker-compose"]
    raise ComposeError("neither 'docker compose' nor docker-compose is installed")


def run_checked(argv: list[str], what: str, **kw) -> subprocess.CompletedProcess:
    r = subprocess.run(argv, env=container_env(), check=False, **kw)
    if r.returncode != 0:
        detail = ""
        if kw.get("capture_output"):
            detail = (r.stderr or r.stdout or "")
            detail = detail.decode(errors="replace") if isinstance(detail, bytes) else detail
            detail = "\n" + "\n".join("    " + l for l in detail.strip().splitlines()[-15:])
        raise ComposeError(f"{what} failed (exit status {r.returncode}): "
                           f"{' '.join(argv)}{detail}")
    return r


# --- image -----------------------------------------------------------------

def build_image(image: str, base: str | None, quiet: bool) -> None:
    eng = engine()
    if base is None:
        if eng == "podman":
            # No registry here: a Debian root filesystem from debootstrap.
            run_checked(["bash", str(BASE_IMAGE_SCRIPT), BASE_IMAGE], "making the base image")
            base = BASE_IMAGE
        else:
            base = "debian:bookworm"
    argv = [eng, "build", "-f", str(DOCKERFILE), "--build-arg", f"BASE_IMAGE={base}",
            "--build-arg", f"SHOAL_UID={IMAGE_UID}",
            "--build-arg", f"SHOAL_GIT_COMMIT={version.git_commit()}", "-t", image,
            str(paths.ROOT)]
    if quiet:
        argv.insert(2, "-q")
    print(f"shoal-compose: building {image} from {base} with {eng}", file=sys.stderr, flush=True)
    t0 = time.monotonic()
    run_checked(argv, f"building {image}", capture_output=quiet)
    print(f"shoal-compose: {image} built in {time.monotonic() - t0:.0f} s", file=sys.stderr,
          flush=True)


# --- generate --------------------------------------------------------------

def vehicle_ids(scenario: Path, bin_dir: Path) -> list[int]:
    """Vehicle ids, leader first: from the supervisor's validating loader when
    it is built here, else from the YAML (the supervisor in the swarm
    validates the file again before anything starts)."""
    supervisor = paths.find_binary(bin_dir, "shoal-supervisor")
    if supervisor is not None:
        try:
            return runs.vehicle_ids(supervisor, scenario)
        except runs.ScenarioRefused as e:
            raise ComposeError(str(e)) from None
    import yaml  # python3-yaml; only needed without a local build
    try:
        doc = yaml.safe_load(scenario.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise ComposeError(f"{scenario}: {e}") from e
    vehicles = doc.get("vehicles") if isinstance(doc, dict) else None
    if not isinstance(vehicles, list) or not vehicles:
        raise ComposeError(f"{scenario}: 'vehicles' must be a non-empty list")
    ids, leaders = [], []
    for k, v in enumerate(vehicles):
        vid = v.get("id") if isinstance(v, dict) else None
        if not isinstance(vid, int) or isinstance(vid, bool) or vid < 1:
            raise ComposeError(f"{scenario}: vehicles[{k}].id must be a positive integer")
        if vid in ids:
            raise ComposeError(f"{scenario}: vehicles[{k}].id {vid} is used twice")
        ids.append(vid)
        if v.get("leader") is True:
            leaders.append(vid)
    return leaders + [i for i in ids if i not in leaders]


def project_name(folder: Path) -> str:
    name = re.sub(r"[^a-z0-9]+", "-", folder.resolve().name.lower()).strip("-")
    return f"shoal-{name or 'swarm'}"


def quote(s: str) -> str:
    """A YAML double-quoted scalar."""
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def flow(items: list[str]) -> str:
    return "[" + ", ".join(quote(i) for i in items) + "]"


def compose_text(project: str, ids: list[int], image: str, domain: int, run_name: str,
                 clock: str | None, rate: float, ready_timeout_s: float,
                 scenario_name: str, secure: bool = False,
                 lease_ms: float | None = None,
                 view: tuple[str, int] | None = None) -> str:
    common = ["--domain", str(domain)]
    if lease_ms is not None:
        common += ["--lease-ms", f"{lease_ms:g}"]
    if secure:
        common += ["--keystore", KEYSTORE_IN_CONTAINER]
    mounts = [f"./scenario.yaml:{SCENARIO_IN_CONTAINER}:ro",
              f"./cyclonedds.xml:{DDS_CONFIG_IN_CONTAINER}:ro"]
    lines = [
        f"# shoal swarm for scenario '{scenario_name}': {len(ids)} drones, one container per",
        "# process. Made by deploy/compose.py generate; run it with",
        "#   deploy/compose.py run <this folder>",
        "# or by hand: podman-compose up / docker compose up.",
        'version: "3.8"',
        "",
        "services:",
    ]

    def service(name: str, command: list[str], restart: str, extra_mounts=(),
                depends: list[str] = (), ports: list[str] = ()) -> None:
        if secure:
            # The shared public files and this service's own identity only:
            # no container holds another process's key.
            ks = KEYSTORE_IN_CONTAINER
            extra_mounts = [*extra_mounts,
                            *[f"./keystore/{f}:{ks}/{f}:ro" for f in keystore.SHARED_FILES],
                            f"./keystore/{name}:{ks}/{name}:ro"]
        lines.append(f"  {name}:")
        lines.append(f"    image: {quote(image)}")
        lines.append(f"    container_name: {quote(f'{project}-{name}')}")
        lines.append(f"    command: {flow(command)}")
        lines.append("    environment:")
        lines.append(f"      CYCLONEDDS_URI: {quote('file://' + DDS_CONFIG_IN_CONTAINER)}")
        lines.append(f"    volumes: {flow([*mounts, *extra_mounts])}")
        lines.append(f"    restart: {quote(restart)}")
        lines.append("    stop_signal: SIGINT")
        lines.append(f"    stop_grace_period: {CONTAINER_STOP_GRACE_S}s")
        if depends:
            lines.append(f"    depends_on: {flow(list(depends))}")
        if ports:
            lines.append(f"    ports: {flow(list(ports))}")
        lines.append("")

    service("plant", ["shoal-plant", *common], "no")
    for i in ids:
        # A drone that crashes comes back (the compose restart policy); the
        # others end with the run (exit 0) and stay down.
        service(f"drone-{i}", ["shoal-drone", "--id", str(i), *common], "on-failure")
    sup = ["shoal-supervisor", SCENARIO_IN_CONTAINER, "--out", f"/runs/{run_name}", *common,
           "--ready-timeout-s", f"{ready_timeout_s:g}", "--no-progress"]
    if clock:
        sup += ["--clock", clock]
    if clock == "realtime" or rate != 1.0:
        sup += ["--rate", f"{rate:g}"]
    service("supervisor", sup, "no", extra_mounts=["./runs:/runs"],
            depends=["plant", *[f"drone-{i}" for i in ids]])
    if view:
        # A read-only observer; it serves until the swarm comes down.
        addr, port = view
        service("view", ["shoal-view", *common, "--listen", f"0.0.0.0:{VIEW_PORT_IN_CONTAINER}"],
                "no", ports=[f"{addr}:{port}:{VIEW_PORT_IN_CONTAINER}"])
    return "\n".join(lines)


def make_keystore(ks: Path, ids: list[int], domain: int) -> None:
    """A new keystore for the swarm, each identity readable by the image's user.

    The services run as IMAGE_UID and their keys are 0600, so each identity
    folder goes to that user: by chown as root, or through podman's user
    namespace (`podman unshare chown`) for a rootless engine. The CA keys are
    not kept: the swarm does not need them.
    """
    why = keystore.domain_problem(domain)
    if why:
        raise ComposeError(f"--secure: {why}")
    try:
        keystore.make_run_keystore(ks, ids, domain)
    except keystore.KeystoreError as e:
        raise ComposeError(f"--secure: {e}") from None
    identities = [d for d in ks.iterdir() if (d / "key.pem").is_file()]
    if os.geteuid() == 0:
        for d in identities:
            for f in (d, *d.iterdir()):
                os.chown(f, IMAGE_UID, IMAGE_UID)
        return
    if shutil.which("podman") is None:
        raise ComposeError("--secure as a user needs podman (its user namespace gives the keys "
                           f"to the image's user {IMAGE_UID}); or run as root")
    u = subprocess.run(["podman", "unshare", "chown", "-R", f"{IMAGE_UID}:{IMAGE_UID}",
                        *map(str, identities)], capture_output=True, text=True, check=False,
                       env=container_env())
    if u.returncode != 0:
        raise ComposeError(f"--secure: cannot give the keys to the image's user {IMAGE_UID}: "
                           f"{u.stderr.strip()}")


def parse_view(text: str) -> tuple[str, int]:
    """--view ADDR:PORT: where the host publishes the viewer (an IPv4
    address of the host and a port 1-65535; the URL must be known, so not 0)."""
    addr, sep, port = text.rpartition(":")
    try:
        ipaddress.IPv4Address(addr)
    except ValueError:
        raise ComposeError(f"--view {text}: expected ADDR:PORT with an IPv4 address, "
                           f"e.g. {DEFAULT_VIEW}") from None
    if not sep or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ComposeError(f"--view {text}: the port must be within 1-65535")
    return addr, int(port)


def view_url(view: tuple[str, int]) -> str:
    addr, port = view
    host = "127.0.0.1" if addr == "0.0.0.0" else addr
    return f"http://{host}:{port}/"


def generate(a: argparse.Namespace) -> int:
    scenario = a.scenario.resolve()
    if not scenario.is_file():
        raise ComposeError(f"scenario {a.scenario}: no such file")
    if not 0 <= a.domain <= MAX_DOMAIN:
        raise ComposeError(f"--domain {a.domain}: must be within 0-{MAX_DOMAIN}")
    if not 0.01 <= a.rate <= 1000.0:
        raise ComposeError(f"--rate {a.rate}: must be within 0.01-1000")
    dds_config = (a.dds_config or paths.NETWORK_DDS_CONFIG).resolve()
    if not dds_config.is_file():
        raise ComposeError(f"--dds-config {a.dds_config}: no such file")
    view = parse_view(a.view) if a.view else None
    ids = vehicle_ids(scenario, a.bin_dir.resolve())
    folder = a.folder.resolve()
    compose = folder / "compose.yaml"
    if compose.exists() and not a.force:
        raise ComposeError(f"{compose} exists (pass --force to overwrite)")
    run_name = a.run_name or scenario.stem
    if not re.fullmatch(r"[A-Za-z0-9._-]+", run_name):
        raise ComposeError(f"--run-name {run_name!r}: use letters, digits, '.', '_' and '-'")
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "runs").mkdir(exist_ok=True)
    if scenario != (folder / "scenario.yaml").resolve():
        shutil.copyfile(scenario, folder / "scenario.yaml")
    if dds_config != (folder / "cyclonedds.xml").resolve():
        shutil.copyfile(dds_config, folder / "cyclonedds.xml")
    if a.secure:
        make_keystore(folder / "keystore", ids, a.domain)
    text = compose_text(project_name(folder), ids, a.image, a.domain, run_name, a.clock, a.rate,
                        a.ready_timeout_s, scenario.stem, a.secure, a.lease_ms, view)
    tmp = compose.with_suffix(".yaml.tmp")
    tmp.write_text(text)
    tmp.replace(compose)
    print(f"shoal-compose: {compose}: plant, {len(ids)} drones, supervisor "
          f"(run folder runs/{run_name}){', viewer at ' + view_url(view) if view else ''}"
          f"{', DDS Security (keystore/)' if a.secure else ''}", file=sys.stderr)
    return EXIT_OK


# --- run -------------------------------------------------------------------

def read_services(compose: Path) -> tuple[list[str], str]:
    """Service names and the supervisor's run folder name, from our own file."""
    text = compose.read_text()
    services = re.findall(r"^  ([A-Za-z0-9_.-]+):\s*$", text, flags=re.M)
    m = re.search(r'"--out", "/runs/([^"]+)"', text)
    if "supervisor" not in services or not m:
        raise ComposeError(f"{compose}: not a file made by compose.py generate "
                           f"(no supervisor service with --out /runs/...)")
    return services, m.group(1)


def read_view(compose: Path) -> tuple[str, int] | None:
    """The viewer's published address, from our own file (None: no viewer)."""
    m = re.search(rf'^    ports: \["([0-9.]+):(\d+):{VIEW_PORT_IN_CONTAINER}"\]$',
                  compose.read_text(), flags=re.M)
    return (m.group(1), int(m.group(2))) if m else None


def inspect_state(eng: str, container: str) -> tuple[str, int] | None:
    r = subprocess.run([eng, "inspect", "-f", "{{.State.Status}} {{.State.ExitCode}}", container],
                       capture_output=True, text=True, env=container_env(), check=False,
                       start_new_session=True)
    if r.returncode != 0:
        return None
    status, code = r.stdout.split()
    return status, int(code)


def restart_count(eng: str, container: str) -> int:
    r = subprocess.run([eng, "inspect", "-f", "{{.RestartCount}}", container],
                       capture_output=True, text=True, env=container_env(), check=False,
                       start_new_session=True)
    try:
        return int(r.stdout.strip())
    except ValueError:
        return 0


def run(a: argparse.Namespace) -> int:
    folder = a.folder.resolve()
    compose = folder / "compose.yaml"
    if not compose.is_file():
        raise ComposeError(f"{compose}: no such file (make it with: compose.py generate)")
    services, run_name = read_services(compose)
    view = read_view(compose) if "view" in services else None
    eng = engine()
    cmd = [*compose_cmd(eng), "-p", project_name(folder), "-f", str(compose)]
    project = project_name(folder)
    runs_dir = folder / "runs"
    out = runs_dir / run_name
    runs_dir.mkdir(exist_ok=True)
    if out.exists():
        raise ComposeError(f"{out} exists: move it away or generate with another --run-name")
    # The image runs as an unprivileged user that must write the run folder;
    # logs/ is the host's (the services' logs are copied there at the end).
    (out / "logs").mkdir(parents=True)
    if os.geteuid() == 0:
        os.chown(runs_dir, IMAGE_UID, IMAGE_UID)
        os.chown(out, IMAGE_UID, IMAGE_UID)
    else:
        runs_dir.chmod(0o1777)
        out.chmod(0o1777)

    interrupted = []

    # The engine's commands run in sessions of their own, so a Ctrl-C on the
    # terminal reaches only this process, which stops the supervisor (it
    # still writes the run folder) and brings the swarm down in order.
    def on_signal(signum, _frame):
        interrupted.append(signum)
        if len(interrupted) > 1:
            print("\nshoal-compose: still bringing the swarm down", file=sys.stderr, flush=True)
            return
        print(f"\nshoal-compose: {signal.Signals(signum).name}, stopping the swarm",
              file=sys.stderr, flush=True)
        subprocess.run([eng, "stop", "-t", str(CONTAINER_STOP_GRACE_S), f"{project}-supervisor"],
                       capture_output=True, env=container_env(), check=False,
                       start_new_session=True)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    code = EXIT_ERROR
    sup_code = None
    follow = None
    try:
        print(f"shoal-compose: {project}: starting {len(services)} services with {cmd[0]}",
              file=sys.stderr, flush=True)
        run_checked([*cmd, "up", "-d"], "starting the swarm", capture_output=True,
                    start_new_session=True)
        if view:
            print(f"shoal-compose: shoal-view: {view_url(view)} (the run live in a browser; "
                  f"Foxglove: ws://{view_url(view)[7:]})", file=sys.stderr, flush=True)
        sup = f"{project}-supervisor"
        if interrupted:  # during up: the supervisor may not have existed yet
            on_signal(interrupted[0], None)
        if not a.quiet:
            follow = subprocess.Popen([eng, "logs", "-f", sup], env=container_env(),
                                      start_new_session=True)
        while True:
            state = inspect_state(eng, sup)
            if state is None:
                raise ComposeError(f"container {sup} vanished")
            if state[0] in ("exited", "stopped", "dead"):
                code = sup_code = state[1]
                break
            time.sleep(0.5)
        if follow:
            try:
                follow.wait(timeout=10)
            except subprocess.TimeoutExpired:
                follow.kill()
        # The others leave by themselves after STOP; a drone may still restart.
        deadline = time.monotonic() + EXIT_GRACE_S
        bad = []
        # The viewer serves until the swarm comes down; only a viewer that
        # already failed is reported.
        pending = [s for s in services if s not in ("supervisor", "view")]
        if view:
            st = inspect_state(eng, f"{project}-view")
            if st is not None and st[0] in ("exited", "stopped", "dead") \
                    and st[1] not in CLEAN_EXITS:
                bad.append(("view", st[1]))
        while pending and time.monotonic() < deadline:
            still = []
            for s in pending:
                st = inspect_state(eng, f"{project}-{s}")
                if st is None or st[0] in ("exited", "stopped", "dead"):
                    if st is not None and st[1] not in CLEAN_EXITS:
                        bad.append((s, st[1]))
                else:
                    still.append(s)
            pending = still
            if pending:
                time.sleep(0.5)
        for s in pending:
            print(f"shoal-compose: {s} still running {EXIT_GRACE_S:.0f} s after the supervisor "
                  f"ended; it is stopped with the swarm", file=sys.stderr)
        for s, rc in bad:
            print(f"shoal-compose: {s} ended with exit status {rc}; log "
                  f"{out / 'logs' / (s + '.log')}", file=sys.stderr)
        for s in services:
            n = restart_count(eng, f"{project}-{s}")
            if n:
                print(f"shoal-compose: {s} was restarted {n} time{'s' if n > 1 else ''} by its "
                      f"restart policy; log {out / 'logs' / (s + '.log')}", file=sys.stderr)
        if code == EXIT_OK and (bad or pending):
            code = EXIT_ERROR
    except ComposeError:
        if not interrupted:
            raise
    finally:
        if follow and follow.poll() is None:
            follow.kill()
        logs = out / "logs"
        try:
            for s in services:
                with open(logs / f"{s}.log", "wb") as f:
                    subprocess.run([eng, "logs", f"{project}-{s}"], stdout=f,
                                   stderr=subprocess.STDOUT, env=container_env(), check=False,
                                   start_new_session=True)
        except OSError as e:
            print(f"shoal-compose: cannot keep the logs in {logs}: {e}", file=sys.stderr)
        down = subprocess.run([*cmd, "down"], capture_output=True, env=container_env(),
                              check=False, start_new_session=True)
        if down.returncode != 0:
            print(f"shoal-compose: bringing the swarm down failed:\n"
                  f"{down.stderr.decode(errors='replace')}", file=sys.stderr)
            code = code or EXIT_ERROR
        # podman-compose 1.0 leaves the project's network behind.
        nets = subprocess.run([eng, "network", "ls", "--format", "{{.Name}}"],
                              capture_output=True, text=True, env=container_env(), check=False,
                              start_new_session=True)
        for net in nets.stdout.split():
            if net.startswith(project + "_"):
                subprocess.run([eng, "network", "rm", "-f", net], capture_output=True,
                               env=container_env(), check=False, start_new_session=True)
        for s, h in old.items():
            signal.signal(s, h)

    summary = out / runs.SUMMARY
    if summary.is_file() and not a.no_plot:
        r = subprocess.run(["/usr/bin/python3", "-c", "import matplotlib"], capture_output=True,
                           check=False)
        if r.returncode == 0:
            subprocess.run(["/usr/bin/python3", str(paths.PLOT_RUN), str(out)], check=False,
                           stdout=subprocess.DEVNULL)
    sup = "did not end" if sup_code is None else f"exit status {sup_code}"
    print(f"shoal-compose: supervisor {sup}; run folder {out}", file=sys.stderr)
    if interrupted and code in (EXIT_OK, EXIT_ERROR):
        code = EXIT_INTERRUPTED
    return code


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="shoal-compose", description=__doc__.split("\n\n")[0])
    add_version_flag(p)
    sub = p.add_subparsers(dest="what", required=True)
    pi = sub.add_parser("image", help="build the shoal image")
    pi.add_argument("--tag", default=DEFAULT_IMAGE)
    pi.add_argument("--base", help="Debian 12 base image (default: debian:bookworm with docker; "
                                   f"{BASE_IMAGE} made by debootstrap with podman)")
    pi.add_argument("--quiet", action="store_true")
    pg = sub.add_parser("generate", help="write a compose folder for a scenario")
    pg.add_argument("scenario", type=Path)
    pg.add_argument("folder", type=Path)
    pg.add_argument("--image", default=DEFAULT_IMAGE)
    pg.add_argument("--domain", type=int, default=0, help="DDS domain id (default 0: the "
                    "compose network isolates the swarm)")
    pg.add_argument("--clock", choices=["lockstep", "realtime"], help="override the scenario's")
    pg.add_argument("--rate", type=float, default=1.0, help="realtime: simulated seconds per "
                    "wall-clock second")
    pg.add_argument("--run-name", help="run folder name under runs/ (default: the scenario's)")
    pg.add_argument("--ready-timeout-s", type=float, default=60.0)
    pg.add_argument("--lease-ms", type=float, default=None,
                    help="liveliness lease of every process (ms, default theirs: 500)")
    pg.add_argument("--dds-config", type=Path, help="Cyclone DDS XML for every container "
                    "(default: deploy/cyclonedds-network.xml)")
    pg.add_argument("--bin-dir", type=Path, default=paths.BIN_DIR,
                    help="a local build whose shoal-supervisor validates the scenario")
    pg.add_argument("--force", action="store_true", help="overwrite an existing compose.yaml")
    pg.add_argument("--view", nargs="?", const=DEFAULT_VIEW, metavar="ADDR:PORT",
                    help="also a shoal-view service, published on the host at ADDR:PORT "
                         f"(default {DEFAULT_VIEW}): the run live in a browser and in Foxglove")
    pg.add_argument("--secure", action="store_true",
                    help="DDS Security: make keystore/ in the folder (deploy/keystore.py) and "
                         "mount into each service the CAs, the governance and its own identity")
    pr = sub.add_parser("run", help="bring a generated swarm up, wait for its run, bring it down")
    pr.add_argument("folder", type=Path)
    pr.add_argument("--no-plot", action="store_true")
    pr.add_argument("--quiet", action="store_true", help="do not follow the supervisor's log")
    a = p.parse_args(argv)
    try:
        if a.what == "image":
            build_image(a.tag, a.base, a.quiet)
            return EXIT_OK
        if a.what == "generate":
            return generate(a)
        return run(a)
    except ComposeError as e:
        print(f"shoal-compose: {e}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
