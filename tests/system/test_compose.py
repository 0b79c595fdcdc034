# SPDX-License-Identifier: Apache-2.0
"""Container swarms: the compose files the generator writes, validated by
docker-compose and run for real with podman + podman-compose (one container
per process, the image built from this tree). Where this machine cannot run
containers the swarm tests are skipped, saying why."""

from __future__ import annotations

import filecmp
import json
import os
import shutil
import subprocess
import sys
import time
import unittest
import urllib.request
from pathlib import Path

import yaml

from shoal_system import (LONG_LEASE, SCENARIOS, SOURCE, ShoalTestCase, scenario_variant,
                          summary)

COMPOSE = SOURCE / "deploy" / "compose.py"
IMAGE = "shoal:latest"
NODE = shutil.which("node") or "node"
WS_LIVE = SOURCE / "tests" / "node" / "ws_live.mjs"
sys.path.insert(0, str(SOURCE / "deploy"))
from shoal_deploy import version  # noqa: E402

ENV = dict(os.environ, CONTAINERS_CONF=str(SOURCE / "deploy" / "containers" / "containers.conf"))
# Outcomes that depend on the flight alone, not on the processes' timing.
OUTCOMES = ("converged_time_s", "collisions", "min_pair_distance_m", "min_obstacle_distance_m",
            "min_wall_distance_m", "passage_pair_distance_m", "pair_error_rms_m",
            "pair_error_max_m", "steps")


def compose(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(COMPOSE), *map(str, args)], env=ENV,
                          capture_output=True, text=True, timeout=timeout, check=False)


def podman(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["podman", *args], env=ENV, capture_output=True, text=True,
                          timeout=120, check=False)


def why_no_containers() -> str | None:
    """None when podman can run a container here, else the reason."""
    for tool in ("podman", "podman-compose", "debootstrap"):
        if not shutil.which(tool):
            return f"{tool} is not installed (deploy/setup.sh installs it)"
    if os.geteuid() != 0:
        return "the base image is made with debootstrap, which needs root"
    r = podman("info", "--format", "{{.Host.OCIRuntime.Name}}")
    if r.returncode != 0:
        return f"podman cannot start here: {r.stderr.strip()}"
    return None


class ContainerImage(unittest.TestCase):
    """The setup step of the swarm tests (a ctest fixture): the image."""

    def test_image_builds(self) -> None:
        reason = why_no_containers()
        if reason:
            self.skipTest(reason)
        r = compose("image", "--quiet", timeout=1700)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(podman("image", "exists", IMAGE).returncode, 0)
        # Runs as the unprivileged user, with the four executables.
        r = podman("run", "--rm", IMAGE, "sh", "-c",
                   "id -u; for b in shoal-plant shoal-drone shoal-supervisor shoal-view; do "
                   "$b --help >/dev/null || echo broken $b; done")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.split(), ["10001"])
        # Built from this tree: --version names its commit (passed in, as the
        # build context holds no .git).
        r = podman("run", "--rm", IMAGE, "shoal-plant", "--version")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(r.stdout.strip().endswith(f"commit {version.git_commit(SOURCE)})"),
                        r.stdout)


class ComposeFiles(ShoalTestCase):
    """The generator, with or without a container engine."""

    def test_every_shipped_scenario_gives_a_valid_compose_file(self) -> None:
        if not shutil.which("docker-compose"):
            self.fail("docker-compose is not installed (deploy/setup.sh installs it)")
        for scenario in sorted(SCENARIOS.glob("*.yaml")):
            folder = self.out / scenario.stem
            r = compose("generate", scenario, folder, "--bin-dir", self.bin)
            self.assertEqual(r.returncode, 0, r.stderr)
            v = subprocess.run(["docker-compose", "-f", str(folder / "compose.yaml"), "config",
                                "-q"], capture_output=True, text=True, check=False)
            self.assertEqual(v.returncode, 0, f"{scenario.name}: {v.stderr}")
            # One service per process, each running its own executable.
            cfg = subprocess.run(["docker-compose", "-f", str(folder / "compose.yaml"),
                                  "config", "--services"], capture_output=True, text=True,
                                 check=True).stdout.split()
            ids = subprocess.run([str(self.bin / "shoal-supervisor"), str(scenario),
                                  "--print-vehicles"], capture_output=True, text=True,
                                 check=True).stdout.split()
            self.assertEqual(sorted(cfg), sorted(["plant", "supervisor",
                                                  *[f"drone-{i}" for i in ids]]))
            self.assertTrue(filecmp.cmp(scenario, folder / "scenario.yaml", shallow=False))
            text = (folder / "compose.yaml").read_text()
            self.assertEqual(text.count('restart: "on-failure"'), len(ids))

    def test_a_secure_compose_file_gives_each_service_only_its_own_key(self) -> None:
        folder = self.out / "secure"
        r = compose("generate", SCENARIOS / "paper-formation.yaml", folder, "--secure",
                    "--view", "127.0.0.1:9765", "--bin-dir", self.bin)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("viewer at http://127.0.0.1:9765/", r.stderr)
        v = subprocess.run(["docker-compose", "-f", str(folder / "compose.yaml"), "config"],
                           capture_output=True, text=True, check=False)
        self.assertEqual(v.returncode, 0, v.stderr)
        cfg = yaml.safe_load(v.stdout)["services"]
        names = ["plant", "supervisor", "drone-1", "drone-2", "drone-3", "view"]
        self.assertEqual(sorted(cfg), sorted(names))
        # The viewer: shoal-view on the container's network, published on
        # the host at the address asked for, and nothing else published.
        self.assertEqual(cfg["view"]["command"][0], "shoal-view")
        self.assertIn("0.0.0.0:8765", cfg["view"]["command"])
        ports = cfg["view"]["ports"][0]
        published = ports if isinstance(ports, str) else \
            f"{ports['host_ip']}:{ports['published']}:{ports['target']}"
        # docker-compose writes the protocol it defaults to.
        self.assertIn(published, ("127.0.0.1:9765:8765", "127.0.0.1:9765:8765/tcp"))
        self.assertEqual([n for n, svc in cfg.items() if svc.get("ports")], ["view"])
        for name, svc in cfg.items():
            self.assertIn("/etc/shoal/keystore", svc["command"])
            mounts = " ".join(str(m) for m in svc["volumes"])
            keys = [n for n in names if f"/etc/shoal/keystore/{n}" in mounts]
            self.assertEqual(keys, [name], name)
            self.assertIn("governance.p7s", mounts)
            self.assertNotIn("/keystore/ca", mounts)  # the CA keys stay on the host
        check = subprocess.run([sys.executable, str(SOURCE / "deploy" / "keystore.py"), "check",
                                str(folder / "keystore")], capture_output=True, text=True,
                               check=False)
        self.assertEqual(check.returncode, 0, check.stderr)

    def test_bad_input_is_refused_with_a_reason(self) -> None:
        r = compose("generate", self.out / "nope.yaml", self.out / "a", "--bin-dir", self.bin)
        self.assertEqual(r.returncode, 1)
        self.assertIn("no such file", r.stderr)
        bad = self.out / "bad.yaml"
        bad.write_text((SCENARIOS / "paper-formation.yaml").read_text()
                       .replace("graph:", "graph:\n  nonsense: 1\n", 1))
        r = compose("generate", bad, self.out / "b", "--bin-dir", self.bin)
        self.assertEqual(r.returncode, 1)
        self.assertIn("nonsense", r.stderr)
        self.assertFalse((self.out / "b" / "compose.yaml").exists())
        r = compose("generate", SCENARIOS / "paper-formation.yaml", self.out / "c", "--bin-dir",
                    self.bin)
        self.assertEqual(r.returncode, 0, r.stderr)
        r = compose("generate", SCENARIOS / "paper-formation.yaml", self.out / "c", "--bin-dir",
                    self.bin)
        self.assertEqual(r.returncode, 1)
        self.assertIn("exists (pass --force", r.stderr)
        r = compose("generate", SCENARIOS / "paper-formation.yaml", self.out / "d",
                    "--run-name", "../x", "--bin-dir", self.bin)
        self.assertEqual(r.returncode, 1)
        self.assertIn("--run-name", r.stderr)
        r = compose("run", self.out / "nothing-here")
        self.assertEqual(r.returncode, 1)
        self.assertIn("no such file", r.stderr)
        for view, why in (("localhost:8765", "IPv4 address"), ("127.0.0.1:0", "1-65535"),
                          ("127.0.0.1:70000", "1-65535"), ("127.0.0.1", "IPv4 address"),
                          ("10.0.0.1:x", "1-65535")):
            r = compose("generate", SCENARIOS / "paper-formation.yaml", self.out / "e",
                        "--view", view, "--bin-dir", self.bin)
            self.assertEqual(r.returncode, 1, view)
            self.assertIn(f"--view {view}: ", r.stderr)
            self.assertIn(why, r.stderr)
            self.assertFalse((self.out / "e" / "compose.yaml").exists())


class ComposeSwarm(ShoalTestCase):
    """Real swarms: podman-compose up, the run, down."""

    def setUp(self) -> None:
        super().setUp()
        reason = why_no_containers()
        if reason:
            self.skipTest(reason)
        if podman("image", "exists", IMAGE).returncode != 0:
            self.fail(f"{IMAGE} does not exist: system:container_image builds it")

    def left_behind(self, project: str) -> list[str]:
        names = podman("ps", "-a", "--format", "{{.Names}}").stdout.split()
        nets = podman("network", "ls", "--format", "{{.Name}}").stdout.split()
        return [n for n in names + nets if n.startswith(project)]

    def run_swarm(self, scenario: Path, name: str, *gen_args: str) -> tuple[Path, str]:
        folder = self.out / name
        project = f"shoal-{name}"
        r = compose("generate", scenario, folder, "--domain", self.domain, "--bin-dir",
                    self.bin, *gen_args)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.addCleanup(self.force_down, project)
        return folder, project

    def force_down(self, project: str) -> None:
        for n in self.left_behind(project):
            podman("rm", "-f", n)
            podman("network", "rm", "-f", n)

    def test_three_drone_swarm_flies_like_the_local_run(self) -> None:
        folder, project = self.run_swarm(SCENARIOS / "paper-complete.yaml", "test-swarm-3",
                                         *LONG_LEASE)
        r = compose("run", folder, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        run = folder / "runs" / "paper-complete"
        self.harness(SCENARIOS / "paper-complete.yaml", self.out / "harness")
        s, h = summary(run), summary(self.out / "harness")
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(s["mode"], "distributed")
        for key in OUTCOMES:
            self.assertEqual(s[key], h[key], key)
        # Lockstep in containers is the same flight, to the last digit.
        self.assert_same_flight(run, self.out / "harness")
        for service in ("plant", "supervisor", "drone-1", "drone-2", "drone-3"):
            self.assertGreater((run / "logs" / f"{service}.log").stat().st_size, 0, service)
        self.assertTrue((run / "trajectories.png").is_file())
        self.assertEqual(self.left_behind(project), [])

    def test_a_secure_swarm_flies_like_the_plain_one(self) -> None:
        folder, project = self.run_swarm(SCENARIOS / "paper-formation.yaml", "test-swarm-sec",
                                         *LONG_LEASE,
                                         "--secure")
        r = compose("run", folder, "--quiet", "--no-plot")
        self.assertEqual(r.returncode, 0, r.stderr)
        run = folder / "runs" / "paper-formation"
        self.harness(SCENARIOS / "paper-formation.yaml", self.out / "harness")
        self.assertEqual(summary(run)["result"], "ok")
        self.assert_same_flight(run, self.out / "harness")
        for service in ("plant", "supervisor", "drone-1", "drone-2", "drone-3"):
            self.assertIn("DDS Security: identity", (run / "logs" / f"{service}.log").read_text())
        self.assertEqual(self.left_behind(project), [])

    def test_ten_drone_swarm_from_a_generated_file(self) -> None:
        folder, project = self.run_swarm(SCENARIOS / "wedge-10.yaml", "test-swarm-10",
                                         *LONG_LEASE)
        r = compose("run", folder, "--quiet", "--no-plot")
        self.assertEqual(r.returncode, 0, r.stderr)
        s = summary(folder / "runs" / "wedge-10")
        self.harness(SCENARIOS / "wedge-10.yaml", self.out / "harness")
        h = summary(self.out / "harness")
        self.assertEqual(s["result"], "ok", s["reason"])
        self.assertEqual(len(s["drones"]), 10)
        self.assertEqual(s["lost_drones"], 0)
        for key in OUTCOMES:
            self.assertEqual(s[key], h[key], key)
        self.assertEqual(self.left_behind(project), [])

    def test_a_crashed_drone_container_restarts_and_rejoins(self) -> None:
        folder, project = self.run_swarm(SCENARIOS / "paper-complete.yaml", "test-swarm-rt",
                                         "--clock", "realtime", "--rate", "10")
        log = open(self.out / "compose-run.log", "w")
        p = subprocess.Popen([sys.executable, str(COMPOSE), "run", str(folder), "--quiet",
                              "--no-plot"], env=ENV, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(p)
        drone = f"{project}-drone-2"
        # Once the run is under way, the drone process crashes (kill -9 from
        # outside: a crash, not a stop, so the restart policy applies).
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            logs = podman("logs", drone)
            if ": start" in logs.stdout + logs.stderr:
                break
            time.sleep(0.2)
        else:
            self.fail("drone 2 never started flying")
        time.sleep(2.0)
        pid = int(podman("inspect", "-f", "{{.State.Pid}}", drone).stdout)
        os.kill(pid, 9)
        rc = self.wait(p, 180)
        out = (self.out / "compose-run.log").read_text()
        # Completed degraded (exit 4): drone 2 was gone for a while.
        self.assertEqual(rc, 4, out)
        self.assertIn("drone-2 was restarted 1 time by its restart policy", out)
        run = folder / "runs" / "paper-complete"
        s = summary(run)
        self.assertEqual(s["result"], "degraded", s["reason"])
        self.assertEqual(s["faults"]["rejoins"], 1)
        self.assertEqual(s["collisions"], 0)
        events = (run / "events.log").read_text()
        self.assertIn("drone 2: DISARMED (joined the run in progress, disarmed)", events)
        self.assertIn("drone 2: RUNNING (armed by the supervisor)", events)
        self.assertIn("in progress, joining disarmed", (run / "logs" / "drone-2.log").read_text())
        self.assertEqual(self.left_behind(project), [])

    def test_a_swarm_with_a_viewer_is_watched_from_the_host(self) -> None:
        """compose --view: a Foxglove client (@foxglove/ws-protocol, not
        shoal's) on the host, through the port the swarm publishes, decodes
        GroundTruth from the view container during a realtime run."""
        scenario = scenario_variant(SCENARIOS / "paper-complete.yaml", self.out / "short.yaml",
                                    {"duration_s:": "duration_s: 10"})
        port = 18000 + self.domain
        folder, project = self.run_swarm(scenario, "test-swarm-view", "--clock", "realtime",
                                         "--rate", "0.25", "--view", f"127.0.0.1:{port}")
        url = f"http://127.0.0.1:{port}/"
        log_path = self.out / "compose-run.log"
        log = open(log_path, "w")
        p = subprocess.Popen([sys.executable, str(COMPOSE), "run", str(folder), "--quiet",
                              "--no-plot"], env=ENV, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(p)
        self.wait_for_text(log_path, f"shoal-compose: shoal-view: {url}", 180)
        deadline = time.monotonic() + 60
        while True:  # the container listens a moment after it starts
            try:
                with urllib.request.urlopen(url + "api/clients", timeout=5) as r:
                    self.assertEqual(json.load(r), [])
                break
            except OSError:
                if time.monotonic() > deadline or p.poll() is not None:
                    self.fail(f"no viewer at {url}: {log_path.read_text()}")
                time.sleep(0.5)
        ws = subprocess.run([NODE, str(WS_LIVE), f"ws://127.0.0.1:{port}/", "--count", "100",
                             "--timeout-s", "60", "--stuck-s", "1"], capture_output=True,
                            text=True, timeout=120, check=False)
        self.assertEqual(ws.returncode, 0, ws.stdout + ws.stderr)
        got = json.loads(ws.stdout.splitlines()[-1])
        self.assertEqual(got["messages"], 100)
        self.assertEqual(got["vehicles"], 3)
        rc = self.wait(p, 240)
        out = log_path.read_text()
        self.assertEqual(rc, 0, out)
        run = folder / "runs" / "short"
        self.assertEqual(summary(run)["result"], "ok", summary(run)["reason"])
        self.assertIn("shoal-view", (run / "logs" / "view.log").read_text())
        self.assertEqual(self.left_behind(project), [])


if __name__ == "__main__":
    unittest.main()
