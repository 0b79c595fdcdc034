#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""make_swarm: a scenario for N drones in a formation shape.

    make_swarm.py --drones 30 --shape grid --out swarm-30.yaml

Slots (formation offsets delta_i, NED metres, fixed in the world frame) for
the shape, the leader at the front; a straight reference north; each drone
starting near its slot (seeded, reproducible). The sensing graph is a tree
and more: drones are ranked by their slot's distance from the leader's, and
each follower senses the (up to) two nearest drones ranked before it, so
every drone reaches the leader and through it the reference. The spacing
defaults to 8 m, beyond the collision-avoidance term's d_out (7 m), so the
repulsion is quiet once the formation has formed.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # deploy/: shoal_deploy
from shoal_deploy.version import add_version_flag  # noqa: E402

SHAPES = ("wedge", "line", "column", "grid", "circle")


def slots(shape: str, n: int, spacing: float) -> list[tuple[float, float]]:
    """n formation offsets, the leader's first, the formation heading north (+x)."""
    if shape == "line":  # abreast: side by side, east-west
        return [(0.0, (k - (n - 1) / 2) * spacing) for k in range(n)]
    if shape == "column":  # one behind the other
        return [(-k * spacing, 0.0) for k in range(n)]
    if shape == "wedge":  # a V pointing north: the leader at the apex
        out = [(0.0, 0.0)]
        k = 1
        while len(out) < n:
            for side in (1, -1):
                if len(out) < n:
                    # 0.8 back and 0.6 out per rank: neighbours on an arm are
                    # one spacing apart.
                    out.append((-0.8 * spacing * k, side * 0.6 * spacing * k))
            k += 1
        return out
    if shape == "grid":  # rows abreast, as square as it gets
        cols = math.ceil(math.sqrt(n))
        return [(-(k // cols) * spacing, (k % cols - (cols - 1) / 2) * spacing)
                for k in range(n)]
    if shape == "circle":  # the leader north on the ring
        radius = spacing / (2 * math.sin(math.pi / n)) if n > 1 else 0.0
        return [(radius * math.cos(2 * math.pi * k / n) - radius,
                 radius * math.sin(2 * math.pi * k / n)) for k in range(n)]
    raise ValueError(shape)


def sensing_graph(offsets: list[tuple[float, float]]) -> dict[int, list[int]]:
    """Follower index -> indices it senses (two nearest ranked before it)."""
    lead = offsets[0]
    order = sorted(range(1, len(offsets)), key=lambda i: (math.dist(offsets[i], lead), i))
    ranked = [0]
    graph = {}
    for i in order:
        nearest = sorted(ranked, key=lambda j: (math.dist(offsets[i], offsets[j]), j))[:2]
        graph[i] = sorted(nearest)
        ranked.append(i)
    return graph


def scenario_text(n: int, shape: str, spacing: float, duration_s: float, seed: int,
                  name: str) -> str:
    offsets = slots(shape, n, spacing)
    rng = random.Random(seed)
    graph = sensing_graph(offsets)
    speed = 0.2
    lines = [
        f"# {n} drones in a {shape} ({spacing:g} m spacing) following a straight reference",
        f"# north; made by deploy/scripts/make_swarm.py --drones {n} --shape {shape} "
        f"--spacing {spacing:g} --duration {duration_s:g} --seed {seed}.",
        f"name: {name}",
        f"seed: {seed}",
        f"duration_s: {duration_s:g}",
        "clock: lockstep",
        "rates: {control_hz: 100, camera_hz: 20, integration_step_s: 0.001, acoustic_hz: 2}",
        "model: bluerov1-3dof",
        "vehicles:",
    ]
    for k, (ox, oy) in enumerate(offsets):
        # Start within 1.5 m of the slot, facing roughly north.
        x0 = ox + rng.uniform(-1.5, 1.5)
        y0 = oy + rng.uniform(-1.5, 1.5)
        psi0 = rng.uniform(-0.3, 0.3)
        lead = "leader: true, " if k == 0 else ""
        lines.append(f"  - {{id: {k + 1}, {lead}initial: [{x0:.3f}, {y0:.3f}, {psi0:.3f}], "
                     f"offset: [{ox:.6g}, {oy:.6g}]}}")
    lines += ["graph:", "  reference: [1]", "  senses:"]
    for i in sorted(graph):
        lines.append(f"    {i + 1}: [{', '.join(str(j + 1) for j in graph[i])}]")
    length = speed * duration_s + 10.0
    lines += [
        f"reference: {{waypoints: [[0, 0], [{length:.1f}, 0]], speed_mps: {speed}, "
        "corner_radius_m: 2}",
        "controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}",
        "collision_avoidance: {enabled: true, d_in: 4, d_out: 7, sigma: 3, gain: 300}",
        "disturbance: {paper_eq33: true, current: [0, 0]}",
        "sensors:",
        "  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, "
        "noise_vel_mps: 0.0}",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="make_swarm", description=__doc__.split("\n\n")[0])
    add_version_flag(p)
    p.add_argument("--drones", type=int, required=True, help="number of drones (2-100)")
    p.add_argument("--shape", choices=SHAPES, default="wedge")
    p.add_argument("--spacing", type=float, default=8.0, help="metres between neighbours")
    p.add_argument("--duration", type=float, default=60.0, help="simulated seconds")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--name", help="scenario name (default: <shape>-<N>)")
    p.add_argument("--out", type=Path, help="file to write (default: standard output)")
    a = p.parse_args(argv)
    if not 2 <= a.drones <= 100:
        p.error(f"--drones {a.drones}: must be within 2-100")
    if not 4.0 <= a.spacing <= 30.0:
        p.error(f"--spacing {a.spacing}: must be within 4-30 m (the camera sees 40 m)")
    if not 1.0 <= a.duration <= 36000.0:
        p.error(f"--duration {a.duration}: must be within 1-36000 s")
    text = scenario_text(a.drones, a.shape, a.spacing, a.duration, a.seed,
                         a.name or f"{a.shape}-{a.drones}")
    if a.out is None:
        sys.stdout.write(text)
    else:
        a.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
