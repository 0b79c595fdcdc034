#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Plot the figures of one shoal run (Pham et al. 2020, Figures 5, 6, A1-A3).

Usage: plot_run.py RUN_DIR [--format png|svg|pdf]

Reads, from RUN_DIR:

* telemetry.csv -- one row per control step and drone (x north, y east in
  metres NED, psi in rad, body velocities u, v in m/s and r in rad/s, the
  command tau and its terms u_c, u_nn, u_r, u_ca, the adaptation c, |W|, S,
  the leader's formation_scale, detour flag and mode bits); newer runs add
  z (depth, m, down), phi, theta (roll, pitch, rad), w (heave, m/s), tau_z,
  tau_applied_z and e_z at the end (zeros for the 3-DOF model) -- all seven
  or none -- after them the obstacle-repulsion term u_oa_x, u_oa_y,
  u_oa_n (all three or none), and after those the formation offset each
  drone's error e_i was measured against at that step, delta_x, delta_y
  (delta_i(t): its slot of the formation schedule times its formation
  scale, NED m, the frame of x, y) and delta_z (its depth offset, m, down;
  0 for 3-DOF) -- all three or none;
* scene.json -- waypoints, obstacles (centre, radius and, optionally, a drift
  velocity [vx, vy] in m/s NED: the centre at time t is centre + t*velocity),
  passages, vehicles (id, leader, nominal offset delta_i, optional
  depth_offset), optional formation_changes ([{at_s, duration_s, offsets}],
  the offsets per vehicle in the order of "vehicles"), optional model
  ("bluerov1-3dof", "bluerov2-heavy-6dof") and the collision-avoidance
  distances; a scene without the optional keys is read as before they
  existed (fixed obstacles, fixed offsets, no depth). The offsets are
  checked, not used: the desired distances come from telemetry.csv;
* summary.json (optional) -- scenario name, minimum pair distance and
  convergence time, used for the figure titles; the closest approach below
  d_in (min_pair_below_d_in), marked on the distances; the start of the
  attitude judgement (attitude_from_s) and an early end (diverged), marked
  on the attitude figure.

and writes into RUN_DIR:

1. distances         pairwise distances d_ij(t) (3-D when the drones have a
                     depth z), the desired distance |delta_i - delta_j|
                     from the delta columns of both drones' rows of the
                     same step (sqrt(dx^2 + dy^2 + dz^2): what the drones
                     were keeping, scale and shape changes included; not
                     drawn, with a warning, for a run recorded before
                     those columns), d_in (drawn with the avoidance term
                     off too) and D_out (times the leader's
                     formation_scale), the closest approach below d_in,
                     shaded passage, detour and formation-change intervals
                     (Fig. 5, 6a);
2. trajectories      x-y paths (East horizontal, North vertical), waypoints,
                     obstacles (a drifting one as its track over the run),
                     passage walls, formation snapshots (Fig. 6);
3. velocities        u, v, r per drone (Fig. 6b-d);
4. depth             depth z (axis pointing down) and roll, pitch per drone,
                     only for a 6-DOF run (scene model "...6dof" or a
                     non-zero z in telemetry.csv);
5. obstacle_distance distance of each drone to each obstacle surface, a
                     drifting obstacle's centre taken at each sample time
                     (Fig. A3), only if the scene has obstacles;
6. control_terms     per drone, norms of u_c, u_nn, u_r, u_ca, u_oa (when
                     recorded) and the command,
                     and c_i, |W_i|, S_i (adaptation stays bounded);
7. attitude          per drone, the heading error e_psi, the yaw rate r and
                     the share of each second with some horizontal thrust
                     axis at its limit (commanded beyond what was applied):
                     an unstable yaw loop, a limit cycle that pair distances
                     do not show.

Large formations stay readable: with more than 15 pairs the distance curves
are drawn thin with one legend entry for them all, and the closest pair
stands out in black; with more than 8 drones the drone legends go beside the
axes (in several columns); with several obstacles and more than 15
drone-obstacle curves, obstacle_distance has one panel per obstacle, its axis
cut at 25 m. Runs with fewer drones and obstacles look exactly as before.

One line is printed per file written. Missing, empty or malformed inputs give a
non-zero exit and a message naming the file; a truncated last line of
telemetry.csv (a run still being written or cut short) is skipped with a
warning. Curves are decimated (min/max per bucket) to at most --max-points
points so that long runs stay quick to draw.
"""

import argparse
import io
import json
import math
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # deploy/
from shoal_deploy.version import add_version_flag  # noqa: E402

PROG = "plot_run.py"

COLUMNS = (
    "t_s", "step", "id", "x", "y", "psi", "u", "v", "r",
    "tau_x", "tau_y", "tau_n",
    "tau_applied_x", "tau_applied_y", "tau_applied_n",
    "u_c_x", "u_c_y", "u_c_n",
    "u_nn_x", "u_nn_y", "u_nn_n",
    "u_r_x", "u_r_y", "u_r_n",
    "u_ca_x", "u_ca_y", "u_ca_n",
    "e_x", "e_y", "e_psi", "e_u", "e_v", "e_r",
    "c", "w_norm", "s", "formation_scale", "detour", "mode",
    "observation_age_s",
)
# Written by newer runs after the columns above (the 6-DOF state and heave
# command; zeros for the 3-DOF model). All of them or none.
DEPTH_COLUMNS = ("z", "phi", "theta", "w", "tau_z", "tau_applied_z", "e_z")
# Written by newer runs after those: the obstacle-repulsion term (zero when
# off). All three or none.
OA_COLUMNS = ("u_oa_x", "u_oa_y", "u_oa_n")
# Written by newer runs after those: the formation offset delta_i(t) that the
# drone's e_i was measured against (NED m, already scaled), and its depth
# offset. All three or none.
DELTA_COLUMNS = ("delta_x", "delta_y", "delta_z")
SIX_DOF_TAG = "6dof"  # a scene "model" containing this is a 6-DOF vehicle

DPI = 120
DEFAULT_MAX_POINTS = 5000
DEFAULT_SNAPSHOT_PERIOD_S = 30.0
SCALE_EPS = 1e-9  # formation_scale below 1 - SCALE_EPS means "passage active"
# Desired-distance curves of all pairs closer than this share of the largest
# are drawn as one (about 2 pixels of the distances figure): the drones'
# scales differ for a moment while a follower's follows the leader's.
SAME_DESIRED_SHARE = 0.005

PASSAGE_COLOR = "tab:blue"
DETOUR_COLOR = "tab:orange"
CHANGE_COLOR = "tab:green"
MAX_LABELLED_PAIRS = 15  # more pairs (or drone-obstacle curves) than this: condensed
MAX_INLINE_DRONES = 8    # more drones than this: legends beside the axes, not inside
MAX_LEGEND_ROWS = 24     # longer drone legends go into several columns
NEAR_OBSTACLE_M = 25.0   # obstacle panels: distance axis cut here (approaches matter)


class RunDataError(Exception):
    """An input file of the run is missing or unusable (message names it)."""


# --------------------------------------------------------------------------
# Reading the run
# --------------------------------------------------------------------------

def read_telemetry(path, warn):
    """Return {column: 1-D array} read from telemetry.csv.

    The header must hold exactly the known columns (any order), each group
    of newer columns (depth, u_oa, delta) all or none. A last line
    without its newline, or with the wrong number of fields, is taken as
    truncated and skipped with a warning; any other bad line is an error.
    """
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise RunDataError(f"{path}: no such file") from None
    except OSError as e:
        raise RunDataError(f"{path}: cannot read: {e.strerror}") from None
    if not raw.strip():
        raise RunDataError(f"{path}: file is empty")

    newline = raw.find(b"\n")
    if newline < 0:
        raise RunDataError(f"{path}: no data rows (only a header line, or a header "
                           "cut short)")
    header = [h.strip() for h in raw[:newline].decode("utf-8", "replace").split(",")]
    body = raw[newline + 1:]

    unknown = [h for h in header
               if h not in COLUMNS + DEPTH_COLUMNS + OA_COLUMNS + DELTA_COLUMNS]
    if unknown:
        raise RunDataError(f"{path}: unknown column(s) in the header: {', '.join(unknown)}")
    missing = [c for c in COLUMNS if c not in header]
    for group in (DEPTH_COLUMNS, OA_COLUMNS, DELTA_COLUMNS):
        if any(c in header for c in group):
            missing += [c for c in group if c not in header]
    if missing:
        raise RunDataError(f"{path}: header lacks column(s): {', '.join(missing)}")
    if len(set(header)) != len(header):
        raise RunDataError(f"{path}: duplicate column names in the header")

    body = _drop_truncated_last_line(body, len(header), path, warn)
    if not body.strip():
        raise RunDataError(f"{path}: header only, no complete data rows")

    try:
        table = np.loadtxt(io.BytesIO(body), delimiter=",", dtype=np.float64, ndmin=2)
    except ValueError as e:
        raise RunDataError(f"{path}: {_describe_bad_line(body, len(header), e)}") \
            from None
    if table.shape[1] != len(header):
        raise RunDataError(f"{path}: rows have {table.shape[1]} fields, "
                           f"the header has {len(header)}")
    columns = {h: table[:, k] for k, h in enumerate(header)}
    return columns


def _drop_truncated_last_line(body, n_fields, path, warn):
    """Remove a cut-off last line of body (bytes) and warn about it."""
    stripped = body.rstrip(b"\r\n")
    if not stripped:
        return body
    cut = stripped.rfind(b"\n")
    last = stripped[cut + 1:]
    no_newline = not body.endswith(b"\n")
    wrong_count = last.count(b",") + 1 != n_fields
    if no_newline or wrong_count:
        why = "ends without a newline" if no_newline else \
            f"has {last.count(b',') + 1} of {n_fields} fields"
        warn(f"{path}: last line {why}; skipping it as truncated")
        return stripped[:cut + 1] if cut >= 0 else b""
    return body


def _describe_bad_line(body, n_fields, error):
    """Name the first malformed data line (file line numbers, header = 1)."""
    for number, line in enumerate(body.splitlines(), start=2):
        if not line.strip():
            continue
        fields = line.split(b",")
        if len(fields) != n_fields:
            return f"line {number} has {len(fields)} fields, expected {n_fields}"
        for k, field in enumerate(fields):
            try:
                float(field)
            except ValueError:
                text = field.decode("utf-8", "replace")
                return f"line {number}, field {k + 1}: {text!r} is not a number"
    return f"malformed data ({error})"


def split_by_drone(columns):
    """Return {drone id: {column: array sorted by step}}."""
    ids = columns["id"]
    drones = {}
    for vid in np.unique(ids):
        mask = ids == vid
        order = np.argsort(columns["step"][mask], kind="stable")
        drones[int(vid)] = {k: v[mask][order] for k, v in columns.items()}
    return drones


def read_json(path, required=True, warn=None):
    """Load a JSON object; RunDataError (or a warning if optional) otherwise."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            value = json.load(f)
    except FileNotFoundError:
        if required:
            raise RunDataError(f"{path}: no such file") from None
        return None
    except (OSError, ValueError) as e:
        if required:
            raise RunDataError(f"{path}: cannot parse: {e}") from None
        warn(f"{path}: ignoring it, cannot parse: {e}")
        return None
    if not isinstance(value, dict):
        if required:
            raise RunDataError(f"{path}: not a JSON object")
        warn(f"{path}: ignoring it, not a JSON object")
        return None
    return value


def parse_scene(raw, path):
    """Normalise scene.json into plain Python/numpy values.

    The keys newer runs add (obstacle "velocity", vehicle "depth_offset",
    "formation_changes", "model") are optional: without them the scene is
    what it was before (fixed obstacles, fixed offsets, no depth).
    """
    try:
        vehicles = [{"id": int(v["id"]), "leader": bool(v.get("leader", False)),
                     "offset": np.asarray(v.get("offset", [0.0, 0.0]), dtype=float)[:2],
                     "depth_offset": _finite(v.get("depth_offset", 0.0),
                                             f"vehicles[{k}].depth_offset")}
                    for k, v in enumerate(raw["vehicles"])]
        obstacles = [{"center": np.asarray(o["center"], dtype=float)[:2],
                      "radius": float(o.get("radius", 0.0)),
                      "velocity": _point(o.get("velocity", [0.0, 0.0]),
                                         f"obstacles[{k}].velocity")}
                     for k, o in enumerate(raw.get("obstacles") or [])]
        passages = [{"start": np.asarray(p["start"], dtype=float)[:2],
                     "end": np.asarray(p["end"], dtype=float)[:2],
                     "width": float(p["width"]), "delta": float(p.get("delta", 0.0))}
                    for p in raw.get("passages") or []]
        waypoints = np.asarray(raw.get("waypoints") or [], dtype=float).reshape(-1, 2)
        ca = raw.get("collision_avoidance") or {}
        collision = {"enabled": bool(ca.get("enabled", False)),
                     "d_in": float(ca.get("d_in", 0.0)),
                     "d_out": float(ca.get("d_out", 0.0))}
        changes = _parse_changes(raw.get("formation_changes") or [], len(vehicles))
        model = raw.get("model", "")
        if not isinstance(model, str):
            raise ValueError(f"model = {model!r}: expected a string")
    except (KeyError, TypeError, ValueError, IndexError) as e:
        raise RunDataError(f"{path}: malformed scene ({type(e).__name__}: {e})") from None
    if not vehicles:
        raise RunDataError(f"{path}: the scene lists no vehicles")
    return {"name": str(raw.get("name", "")), "vehicles": vehicles, "obstacles": obstacles,
            "passages": passages, "waypoints": waypoints, "collision_avoidance": collision,
            "formation_changes": changes, "model": model}


def _finite(value, what):
    """float(value), which must be finite (ValueError naming what otherwise)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise ValueError(f"{what} = {value!r}: expected a finite number")
    return float(value)


def _point(value, what):
    """[a, b] of finite numbers as a float array of shape (2,)."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{what} = {value!r}: expected [a, b], two finite numbers")
    return np.array([_finite(x, what) for x in value])


def _parse_changes(raw, n_vehicles):
    """formation_changes: [{at_s, duration_s, offsets (n_vehicles x 2)}], in order."""
    if not isinstance(raw, list):
        raise ValueError(f"formation_changes = {raw!r}: expected a list")
    changes = []
    for k, ch in enumerate(raw):
        where = f"formation_changes[{k}]"
        if not isinstance(ch, dict):
            raise ValueError(f"{where} = {ch!r}: expected an object")
        at = _finite(ch["at_s"], f"{where}.at_s")
        duration = _finite(ch["duration_s"], f"{where}.duration_s")
        if duration < 0:
            raise ValueError(f"{where}.duration_s = {duration!r}: must be >= 0")
        offsets = ch["offsets"]
        if not isinstance(offsets, list) or len(offsets) != n_vehicles:
            count = len(offsets) if isinstance(offsets, list) else "no list of"
            raise ValueError(f"{where}.offsets: {count} offsets for {n_vehicles} vehicles")
        offsets = np.array([_point(o, f"{where}.offsets[{m}]") for m, o in enumerate(offsets)])
        if changes and at < changes[-1]["at_s"] + changes[-1]["duration_s"] - 1e-9:
            prev_end = changes[-1]["at_s"] + changes[-1]["duration_s"]
            raise ValueError(f"{where}.at_s = {at:g} s: before the end of "
                             f"formation_changes[{k - 1}] ({prev_end:g} s)")
        changes.append({"at_s": at, "duration_s": duration,
                        "offsets": offsets.reshape(n_vehicles, 2)})
    return changes


def leader_id(scene, drones, warn):
    """The scene's leader, or the lowest drone id if none is marked."""
    leaders = [v["id"] for v in scene["vehicles"] if v["leader"]]
    if leaders and leaders[0] in drones:
        return leaders[0]
    fallback = min(drones)
    warn(f"no leader of scene.json found in telemetry; using drone {fallback}'s formation_scale")
    return fallback


def title_for(scene, summary):
    """Figure title: scenario plus the summary's headline metrics."""
    name = (summary or {}).get("scenario") or scene["name"] or "run"
    parts = []
    if summary:
        d = summary.get("min_pair_distance_m")
        if isinstance(d, (int, float)):
            parts.append(f"min pair distance {d:.2f} m")
        t = summary.get("converged_time_s", "absent")
        if isinstance(t, (int, float)):
            parts.append(f"converged at {t:.1f} s")
        elif t is None:
            parts.append("not converged")
    return name + (" \u2014 " + ", ".join(parts) if parts else "")


# --------------------------------------------------------------------------
# Small numeric helpers
# --------------------------------------------------------------------------

def decimate(t, y, max_points):
    """At most ~max_points of (t, y), keeping each bucket's min and max of y."""
    n = len(t)
    if n <= max_points or max_points < 4:
        return t, y
    buckets = max_points // 2
    size = int(math.ceil(n / buckets))
    buckets = int(math.ceil(n / size))
    pad = buckets * size - n
    yy = np.concatenate([y, np.full(pad, y[-1])]).reshape(buckets, size)
    finite = np.where(np.isfinite(yy), yy, 0.0)
    base = np.arange(buckets) * size
    lo = base + np.argmin(finite, axis=1)
    hi = base + np.argmax(finite, axis=1)
    idx = np.unique(np.minimum(np.concatenate([lo, hi, [0, n - 1]]), n - 1))
    return t[idx], y[idx]


def intervals(t, mask):
    """[(t_start, t_end)] of the runs where mask is true."""
    if len(t) == 0 or not mask.any():
        return []
    m = mask.astype(np.int8)
    edges = np.diff(np.concatenate([[0], m, [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return [(t[a], t[b]) for a, b in zip(starts, ends)]


def norm3(d, prefix, suffixes=("x", "y", "n")):
    """Euclidean norm of the three components prefix_x, prefix_y, prefix_n."""
    return np.sqrt(sum(d[f"{prefix}_{s}"] ** 2 for s in suffixes))


def align(a, b):
    """Indices into drones a and b of the steps both have."""
    _, ia, ib = np.intersect1d(a["step"], b["step"], return_indices=True)
    return ia, ib


def mark_minimum(ax, t, y, what):
    """Dot and label at the minimum of y(t); return a legend handle."""
    k = int(np.nanargmin(y))
    h, = ax.plot(t[k], y[k], ls="none", marker="o", ms=6, mfc="none", mec="k", mew=1.5,
                 zorder=6, label=f"min {y[k]:.2f} m ({what}, t = {t[k]:.1f} s)")
    return h


def drone_colors(ids):
    """One colour per drone id, the same in every figure."""
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {vid: cycle[k % len(cycle)] for k, vid in enumerate(sorted(ids))}


def shade_phases(ax, phases):
    """Shade passage/detour intervals; return legend handles for them."""
    for a, b in phases["passage"]:
        ax.axvspan(a, b, facecolor=PASSAGE_COLOR, alpha=0.12, lw=0, zorder=0)
    for a, b in phases["detour"]:
        ax.axvspan(a, b, facecolor="none", edgecolor=DETOUR_COLOR, alpha=0.3, hatch="//",
                   lw=0, zorder=0)
    return phase_handles(phases)


def phase_handles(phases):
    """Legend handles for the shading of shade_phases."""
    handles = []
    if phases["passage"]:
        handles.append(Patch(facecolor=PASSAGE_COLOR, alpha=0.12,
                             label="passage active (scale < 1)"))
    if phases["detour"]:
        handles.append(Patch(facecolor="none", edgecolor=DETOUR_COLOR, alpha=0.6, hatch="////",
                             lw=0, label="obstacle detour"))
    return handles


def obstacle_centre(obstacle, t):
    """Centre(s) of an obstacle at time(s) t: centre + t * velocity, shape (..., 2)."""
    t = np.asarray(t, dtype=float)
    return obstacle["center"] + t[..., None] * obstacle["velocity"]


def is_drifting(obstacle):
    return bool(np.any(obstacle["velocity"] != 0.0))


def has_depth(drones):
    """True when telemetry.csv has the depth columns with a non-zero z."""
    return any("z" in d and np.any(np.nan_to_num(d["z"]) != 0.0) for d in drones.values())


def run_span(drones):
    """(first, last) sample time over all drones."""
    return (min(d["t_s"][0] for d in drones.values()),
            max(d["t_s"][-1] for d in drones.values()))


def shade_changes(ax, changes, t_end):
    """Shade the formation-change windows up to t_end; return legend handles."""
    shown = [ch for ch in changes if ch["at_s"] <= t_end]
    for ch in shown:
        if ch["duration_s"] > 0:
            ax.axvspan(ch["at_s"], ch["at_s"] + ch["duration_s"], facecolor=CHANGE_COLOR,
                       alpha=0.12, lw=0, zorder=0)
        else:
            ax.axvline(ch["at_s"], color=CHANGE_COLOR, lw=1.5, alpha=0.7, zorder=0)
    handles = []
    if any(ch["duration_s"] > 0 for ch in shown):
        handles.append(Patch(facecolor=CHANGE_COLOR, alpha=0.12,
                             label=r"formation change ($\delta$ blends)"))
    if any(ch["duration_s"] == 0 for ch in shown):
        handles.append(plt.Line2D([], [], color=CHANGE_COLOR, lw=1.5, alpha=0.7,
                                  label=r"formation change ($\delta$ jumps)"))
    return handles


def legend_columns(n_entries, rows=MAX_LEGEND_ROWS):
    """Columns for a legend of n_entries so that it stays within the figure."""
    return max(1, int(math.ceil(n_entries / rows)))


def mission_phases(drones, lead):
    """Time intervals of passage (leader's scale < 1) and detour (any drone)."""
    ld = drones[lead]
    passage = intervals(ld["t_s"], ld["formation_scale"] < 1.0 - SCALE_EPS)
    detour_mask = np.zeros(len(ld["t_s"]), dtype=bool)
    for d in drones.values():
        ia, ib = align(ld, d)
        detour_mask[ia] |= d["detour"][ib] > 0.5
    return {"passage": passage, "detour": intervals(ld["t_s"], detour_mask)}


# --------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------

def pair_distance(a, b, ia, ib, three_d):
    """|eta_a - eta_b| at the aligned rows, with the depth z when three_d."""
    dx, dy = a["x"][ia] - b["x"][ib], a["y"][ia] - b["y"][ib]
    if three_d:
        return np.sqrt(dx ** 2 + dy ** 2 + (a["z"][ia] - b["z"][ib]) ** 2)
    return np.hypot(dx, dy)


def has_offsets(drones):
    """True when telemetry.csv has the delta columns (runs recorded since)."""
    return all("delta_x" in d for d in drones.values())


def desired_distance(a, b, ia, ib):
    """|delta_a - delta_b| at the aligned rows: the distance drones a and b
    were keeping apart at each step, from the offsets each recorded (scaled,
    on the schedule; the depth offsets too, 0 in 3-DOF). NaN at a row
    written from the truth alone."""
    return np.sqrt((a["delta_x"][ia] - b["delta_x"][ib]) ** 2
                   + (a["delta_y"][ia] - b["delta_y"][ib]) ** 2
                   + (a["delta_z"][ia] - b["delta_z"][ib]) ** 2)


def same_everywhere(curves, share=SAME_DESIRED_SHARE):
    """True when every curve of [(t, y)] is the first one, to share of the
    largest value (NaN where the first has NaN): one desired distance for
    every pair."""
    if not curves:
        return False
    t0, y0 = curves[0]
    finite = [np.nanmax(y) for _, y in curves if np.isfinite(y).any()]
    atol = share * max(finite, default=0.0)
    return all(len(t) == len(t0) and np.array_equal(t, t0)
               and np.allclose(y, y0, rtol=0.0, atol=atol, equal_nan=True)
               for t, y in curves[1:])


def plot_distances(drones, scene, lead, phases, title, max_points, summary=None):
    """Figure 5/6a: d_ij(t), desired distances, d_in/D_out, phase shading."""
    fig, ax = plt.subplots(figsize=(10, 5.2))
    ids = sorted(drones)
    pairs = [(i, j) for k, i in enumerate(ids) for j in ids[k + 1:]]
    ld = drones[lead]
    t_lead, scale = ld["t_s"], ld["formation_scale"]
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    three_d = has_depth(drones)
    many = len(pairs) > MAX_LABELLED_PAIRS  # no legend entry per pair

    # (t, |delta_i - delta_j|) per pair, at the steps both drones recorded.
    desired = {}
    if has_offsets(drones):
        for i, j in pairs:
            ia, ib = align(drones[i], drones[j])
            desired[(i, j)] = (drones[i]["t_s"][ia], desired_distance(drones[i], drones[j], ia, ib))
    same = same_everywhere(list(desired.values()))

    handles = []
    closest = None  # (distance, t, pair)
    faint = {"lw": 0.7, "alpha": 0.55} if many else {"lw": 1.4}
    for k, (i, j) in enumerate(pairs):
        a, b = drones[i], drones[j]
        ia, ib = align(a, b)
        t = a["t_s"][ia]
        dist = pair_distance(a, b, ia, ib, three_d)
        if len(dist) and (closest is None or np.nanmin(dist) < closest[0]):
            closest = (np.nanmin(dist), t, dist, (i, j))
        color = cycle[k % len(cycle)]
        h, = ax.plot(*decimate(t, dist, max_points), color=color, **faint,
                     label=f"$d_{{{i}{j}}}$")
        if not many:
            handles.append(h)
        if (i, j) in desired and not same:
            h, = ax.plot(*decimate(*desired[(i, j)], max_points),
                         color=color, ls="--", lw=0.7 if many else 1.0,
                         alpha=0.55 if many else 1.0, label=f"desired $d_{{{i}{j}}}$")
            if not many:
                handles.append(h)
    if many:
        handles.append(plt.Line2D([], [], color="0.45", lw=0.9,
                                  label=f"$d_{{ij}}$, all {len(pairs)} pairs"))
        if desired and not same:
            handles.append(plt.Line2D([], [], color="0.45", lw=0.9, ls="--",
                                      label=r"desired $d_{ij}$ (same colour)"))
    if desired and same:
        h, = ax.plot(*decimate(*next(iter(desired.values())), max_points), color="k", ls="--",
                     lw=1.0, label=r"desired $\|\delta_i-\delta_j\|$")
        handles.append(h)

    ca = scene["collision_avoidance"]
    # d_in is the band no pair may enter, whether or not the avoidance term
    # is on (without it the figure shows how far into the band pairs go).
    if ca["d_in"] > 0:
        h, = ax.plot(*decimate(t_lead, ca["d_in"] * scale, max_points), color="tab:red",
                     ls=":", lw=1.4, label=rf"$d_{{in}}$ = {ca['d_in']:g} m $\cdot$scale"
                     + ("" if ca["enabled"] else " (avoidance off)"))
        handles.append(h)
    if ca["enabled"]:
        h, = ax.plot(*decimate(t_lead, ca["d_out"] * scale, max_points), color="tab:purple",
                     ls="-.", lw=1.2, label=rf"$D_{{out}}$ = {ca['d_out']:g} m $\cdot$scale")
        handles.append(h)
    below = (summary or {}).get("min_pair_below_d_in")
    if isinstance(below, dict):
        try:
            i, j = below["pair"]
            h, = ax.plot(float(below["time_s"]), float(below["distance_m"]), ls="none",
                         marker="X", ms=11, color="tab:red", mec="k", zorder=7,
                         label=f"below $d_{{in}}$: drones {i}-{j}, "
                               f"{float(below['distance_m']):.2f} m at "
                               f"t = {float(below['time_s']):.1f} s")
            handles.insert(0, h)  # first: a long legend may not show its end
        except (KeyError, TypeError, ValueError):
            pass  # a summary of another version: the minimum dot still shows it
    if closest is not None:
        if many:  # the closest pair drawn out of the crowd
            i, j = closest[3]
            h, = ax.plot(*decimate(closest[1], closest[2], max_points), color="k", lw=1.3,
                         zorder=5, label=f"$d_{{{i},{j}}}$ (closest pair)")
            handles.append(h)
        handles.append(mark_minimum(ax, closest[1], closest[2],
                                    f"drones {closest[3][0]}-{closest[3][1]}"))
    handles += shade_phases(ax, phases)
    handles += shade_changes(ax, scene["formation_changes"], t_lead[-1])

    if not pairs:
        ax.text(0.5, 0.5, "only one drone: no pairs", transform=ax.transAxes,
                ha="center", va="center")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("3-D distance (m)" if three_d else "distance (m)")
    ax.set_xlim(t_lead[0], t_lead[-1])
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  fontsize=9, frameon=False)
    what = "Pairwise distances (3-D, with depth)" if three_d else "Pairwise distances"
    ax.set_title(f"{what}\n{title}", fontsize=11)
    fig.tight_layout()
    return fig


def formation_snapshots(drones, period_s):
    """[(t, [(E, N) per drone])] every period_s seconds (at common steps)."""
    ids = sorted(drones)
    steps = drones[ids[0]]["step"]
    for vid in ids[1:]:
        steps = np.intersect1d(steps, drones[vid]["step"])
    if len(steps) == 0 or period_s <= 0:
        return []
    first = drones[ids[0]]
    t_common = first["t_s"][np.searchsorted(first["step"], steps)]
    snaps = []
    for t_k in np.arange(t_common[0], t_common[-1] + 1e-9, period_s):
        step = steps[min(np.searchsorted(t_common, t_k - 1e-9), len(steps) - 1)]
        pts = []
        for vid in ids:
            d = drones[vid]
            row = np.searchsorted(d["step"], step)
            pts.append((d["y"][row], d["x"][row]))
        snaps.append((t_k, pts))
    return snaps


def passage_walls(passage):
    """The two wall segments of a passage, each as ((N0, E0), (N1, E1))."""
    start, end, half = passage["start"], passage["end"], passage["width"] / 2.0
    direction = end - start
    length = np.linalg.norm(direction)
    if length == 0:
        return []
    normal = np.array([-direction[1], direction[0]]) / length
    return [(start + s * half * normal, end + s * half * normal) for s in (1.0, -1.0)]


def draw_drifting_obstacle(ax, obstacle, span, intermediate=3):
    """A drifting obstacle's track over span = (t0, t1): the line between its
    centres at t0 and t1, its circle at both ends (light at the start), a few
    faint circles in between, and the times at the ends."""
    r = obstacle["radius"]
    times = np.linspace(span[0], span[1], intermediate + 2)
    centres = obstacle_centre(obstacle, times)
    ax.plot(centres[[0, -1], 1], centres[[0, -1], 0], color="0.3", ls="--", lw=1.3,
            zorder=4)
    for c in centres[1:-1]:
        ax.add_patch(Circle((c[1], c[0]), r, facecolor="0.6", edgecolor="0.3", alpha=0.3,
                            zorder=4))
        ax.plot(c[1], c[0], ls="none", marker="X", ms=6, color="0.5", alpha=0.4, zorder=4)
    for (c, face, t) in ((centres[0], "0.8", times[0]), (centres[-1], "0.4", times[-1])):
        ax.add_patch(Circle((c[1], c[0]), r, facecolor=face, edgecolor="k", zorder=4))
        ax.plot(c[1], c[0], ls="none", marker="X", ms=9, color=face, mec="k", zorder=5)
        ax.annotate(f"{t:.0f} s", (c[1], c[0]), xytext=(7, -3), textcoords="offset points",
                    fontsize=7, color="0.2", zorder=6)
    d = centres[-1] - centres[0]
    if np.hypot(*d) > 0:  # an arrowhead at mid-track shows the direction
        mid = centres[len(centres) // 2]
        ax.annotate("", xy=(mid[1] + 0.01 * d[1], mid[0] + 0.01 * d[0]),
                    xytext=(mid[1], mid[0]),
                    arrowprops={"arrowstyle": "-|>", "color": "0.3", "lw": 1.3,
                                "mutation_scale": 14}, zorder=5)


def plot_trajectories(drones, scene, title, max_points, snapshot_period_s):
    """Figure 6: x-y paths with East horizontal, North vertical."""
    fig, ax = plt.subplots(figsize=(8.5, 8))
    colors = drone_colors(drones)
    handles = []

    wp = scene["waypoints"]
    if len(wp):
        h, = ax.plot(wp[:, 1], wp[:, 0], color="0.35", ls="--", lw=1.2, marker="o",
                     ms=4, label="reference waypoints", zorder=4)
        handles.append(h)

    walls = [w for p in scene["passages"] for w in passage_walls(p)]
    for w0, w1 in walls:
        ax.plot([w0[1], w1[1]], [w0[0], w1[0]], color="k", lw=3, solid_capstyle="butt",
                zorder=3)
    if walls:
        handles.append(plt.Line2D([], [], color="k", lw=3, label="passage walls"))

    obstacles = [o for o in scene["obstacles"] if not is_drifting(o)]
    for o in obstacles:
        c, r = o["center"], o["radius"]
        ax.add_patch(Circle((c[1], c[0]), r, facecolor="0.4", edgecolor="k", zorder=4))
        ax.plot(c[1], c[0], ls="none", marker="X", ms=9, color="0.2", mec="k", zorder=5)
    drifting = [o for o in scene["obstacles"] if is_drifting(o)]
    for o in drifting:
        draw_drifting_obstacle(ax, o, run_span(drones))
    if drifting:
        handles.append(plt.Line2D([], [], color="0.3", ls="--", lw=1.3, marker="X", ms=9,
                                  mfc="0.2", mec="k", label="drifting obstacle"))
    if obstacles:
        label = (f"obstacle (r = {obstacles[0]['radius']:g} m)" if len(obstacles) == 1
                 else "obstacles (centre; circle = radius)")
        handles.append(plt.Line2D([], [], ls="none", marker="X", ms=9, color="0.2", mec="k",
                                  label=label))

    for t_k, pts in formation_snapshots(drones, snapshot_period_s):
        pts = np.asarray(pts)
        if len(pts) >= 3:  # order around the centroid: a simple polygon
            centre = pts.mean(axis=0)
            pts = pts[np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))]
        ax.add_patch(Polygon(pts, closed=len(pts) >= 3, fill=True, facecolor="0.85",
                             edgecolor="0.45", lw=0.8, alpha=0.45, zorder=1))
        top = pts[np.argmax(pts[:, 1])]
        ax.annotate(f"{t_k:.0f} s", (top[0], top[1]), xytext=(0, 4),
                    textcoords="offset points", ha="center", fontsize=7, color="0.25",
                    zorder=6)
    if snapshot_period_s > 0 and len(drones) >= 2:
        handles.append(Patch(facecolor="0.85", edgecolor="0.3",
                             label=f"formation every {snapshot_period_s:g} s"))

    for vid, d in sorted(drones.items()):
        e, n = _decimate_path(d, max_points)
        h, = ax.plot(e, n, color=colors[vid], lw=1.5, label=f"drone {vid}", zorder=7)
        handles.append(h)
        ax.plot(d["y"][0], d["x"][0], marker="o", ms=8, mfc="white", mec=colors[vid],
                mew=2, ls="none", zorder=8)
        ax.plot(d["y"][-1], d["x"][-1], marker="s", ms=6, color=colors[vid], ls="none",
                zorder=8)
    handles.append(plt.Line2D([], [], marker="o", ms=8, mfc="white", mec="k", mew=2,
                              ls="none", label="start"))
    handles.append(plt.Line2D([], [], marker="s", ms=6, color="k", ls="none", label="end"))

    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("East y (m)")
    ax.set_ylabel("North x (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              frameon=False, ncol=legend_columns(len(handles), 38))
    ax.set_title(f"Trajectories (NED, seen from above)\n{title}", fontsize=11)
    fig.tight_layout()
    return fig


def _decimate_path(d, max_points):
    """Evenly strided (E, N) of a path, always keeping the last point."""
    n = len(d["x"])
    stride = max(1, int(math.ceil(n / max_points)))
    idx = np.unique(np.append(np.arange(0, n, stride), n - 1))
    return d["y"][idx], d["x"][idx]


def plot_velocities(drones, title, max_points):
    """Figure 6b-d: u, v, r per drone, three stacked panels."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True)
    colors = drone_colors(drones)
    panels = (("u", "surge u (m/s)"), ("v", "sway v (m/s)"), ("r", "yaw rate r (rad/s)"))
    for ax, (key, label) in zip(axes, panels):
        for vid, d in sorted(drones.items()):
            ax.plot(*decimate(d["t_s"], d[key], max_points), color=colors[vid], lw=1.1,
                    label=f"drone {vid}")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    if len(drones) <= MAX_INLINE_DRONES:
        axes[0].legend(loc="upper right", fontsize=9, ncol=len(drones))
    axes[-1].set_xlabel("time t (s)")
    t0 = min(d["t_s"][0] for d in drones.values())
    t1 = max(d["t_s"][-1] for d in drones.values())
    axes[-1].set_xlim(t0, t1)
    axes[0].set_title(f"Body-frame velocities\n{title}", fontsize=11)
    if len(drones) <= MAX_INLINE_DRONES:
        fig.tight_layout()
    else:  # beside the panels, in as many columns as it takes
        layout_with_side_legend(fig, axes[0].get_legend_handles_labels()[0], rows=26)
    return fig


def layout_with_side_legend(fig, handles, rows):
    """tight_layout leaving room on the right for a figure legend of handles in
    columns of at most rows entries (about an inch per column)."""
    ncol = legend_columns(len(handles), rows)
    right = max(0.5, 1.0 - (0.15 + 1.05 * ncol) / fig.get_figwidth())
    fig.tight_layout(rect=(0.0, 0.0, right, 1.0))
    top = fig.subplotpars.top
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(right, top), fontsize=9,
               frameon=False, ncol=ncol)


def plot_depth(drones, title, max_points):
    """6-DOF runs: depth z per drone (axis pointing down), then roll and pitch."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.8), sharex=True,
                                      gridspec_kw={"height_ratios": [1.3, 1]})
    colors = drone_colors(drones)
    for vid, d in sorted(drones.items()):
        top.plot(*decimate(d["t_s"], d["z"], max_points), color=colors[vid], lw=1.3,
                 label=f"drone {vid}")
        for key, ls in (("phi", "-"), ("theta", "--")):
            bottom.plot(*decimate(d["t_s"], np.degrees(d[key]), max_points),
                        color=colors[vid], ls=ls, lw=1.1)
    top.invert_yaxis()  # NED: z grows downwards, so deeper is lower
    top.set_ylabel("depth z (m, down)")
    top.grid(True, alpha=0.3)
    if len(drones) <= MAX_INLINE_DRONES:
        top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, frameon=False)
    bottom.axhline(0.0, color="k", lw=0.8)
    bottom.set_ylabel("roll, pitch (deg)")
    bottom.grid(True, alpha=0.3)
    styles = [plt.Line2D([], [], color="0.3", lw=1.1, label=r"roll $\phi$"),
              plt.Line2D([], [], color="0.3", lw=1.1, ls="--", label=r"pitch $\theta$")]
    bottom.set_xlabel("time t (s)")
    bottom.set_xlim(*run_span(drones))
    top.set_title(f"Depth and attitude\n{title}", fontsize=11)
    if len(drones) <= MAX_INLINE_DRONES:
        bottom.legend(handles=styles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
                      frameon=False)
        fig.tight_layout()
    else:
        layout_with_side_legend(fig, top.get_legend_handles_labels()[0] + styles, rows=26)
    return fig


def obstacle_distance(d, obstacle):
    """Distance of drone d to an obstacle's surface at each of its samples (the
    centre at the sample time for a drifting obstacle), in the x-y plane."""
    if is_drifting(obstacle):
        c = obstacle_centre(obstacle, d["t_s"])
        return np.hypot(d["x"] - c[:, 0], d["y"] - c[:, 1]) - obstacle["radius"]
    c = obstacle["center"]
    return np.hypot(d["x"] - c[0], d["y"] - c[1]) - obstacle["radius"]


def obstacle_where(o, unit=""):
    """'at (x, y)<unit>' or 'drifting from (x, y)<unit> at (vx, vy) m/s'."""
    c = o["center"]
    if not is_drifting(o):
        return f"at ({c[0]:g}, {c[1]:g}){unit}"
    v = o["velocity"]
    return f"drifting from ({c[0]:g}, {c[1]:g}){unit} at ({v[0]:g}, {v[1]:g}) m/s"


def plot_obstacle_distance(drones, scene, phases, title, max_points):
    """Figure A3: each drone's distance to each obstacle's surface."""
    multi = len(scene["obstacles"]) > 1
    if multi and len(drones) * len(scene["obstacles"]) > MAX_LABELLED_PAIRS:
        return plot_obstacle_panels(drones, scene, phases, title, max_points)
    fig, ax = plt.subplots(figsize=(10, 5))
    colors = drone_colors(drones)
    styles = ("-", "--", "-.", ":")
    handles = []
    closest = None
    for k, o in enumerate(scene["obstacles"]):
        for vid, d in sorted(drones.items()):
            dist = obstacle_distance(d, o)
            if closest is None or np.nanmin(dist) < closest[0]:
                closest = (np.nanmin(dist), d["t_s"], dist,
                           f"drone {vid}" + (f", obstacle {k + 1}" if multi else ""))
            label = f"drone {vid}" + (f", obstacle {k + 1} {obstacle_where(o)}"
                                      if multi else "")
            h, = ax.plot(*decimate(d["t_s"], dist, max_points), color=colors[vid],
                         ls=styles[k % len(styles)], lw=1.3, label=label)
            handles.append(h)
    handles.append(mark_minimum(ax, closest[1], closest[2], closest[3]))
    h = ax.axhline(0.0, color="k", lw=1.0, label="obstacle surface")
    handles.append(h)
    handles += shade_phases(ax, phases)
    t0 = min(d["t_s"][0] for d in drones.values())
    t1 = max(d["t_s"][-1] for d in drones.values())
    ax.set_xlim(t0, t1)
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("distance to obstacle surface (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              frameon=False, ncol=legend_columns(len(handles)))
    if not multi:
        o = scene["obstacles"][0]
        where = f"obstacle {obstacle_where(o, ' m')}, r = {o['radius']:g} m"
    else:
        where = f"{len(scene['obstacles'])} obstacles"
    ax.set_title(f"Distance to obstacle surface ({where})\n{title}", fontsize=11)
    fig.tight_layout()
    return fig


def plot_obstacle_panels(drones, scene, phases, title, max_points):
    """Many drones and obstacles: one panel per obstacle, every drone in each,
    the distance axis cut at NEAR_OBSTACLE_M (the approaches are what counts)."""
    obstacles = scene["obstacles"]
    ncols = 2
    nrows = int(math.ceil(len(obstacles) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(13, 2.6 * nrows + 1.3), sharex=True,
                             squeeze=False)
    colors = drone_colors(drones)
    t0, t1 = run_span(drones)
    cut = False
    for k, (ax, o) in enumerate(zip(axes.flat, obstacles)):
        closest = None
        for vid, d in sorted(drones.items()):
            dist = obstacle_distance(d, o)
            if closest is None or np.nanmin(dist) < closest[0]:
                closest = (np.nanmin(dist), d["t_s"], dist, f"drone {vid}")
            ax.plot(*decimate(d["t_s"], dist, max_points), color=colors[vid], lw=1.0)
        ax.legend(handles=[mark_minimum(ax, closest[1], closest[2], closest[3])],
                  loc="upper right", fontsize=8, framealpha=0.85)
        ax.axhline(0.0, color="k", lw=1.0)
        shade_phases(ax, phases)
        hi = ax.get_ylim()[1]
        if hi > NEAR_OBSTACLE_M and closest[0] < 0.5 * NEAR_OBSTACLE_M:
            hi, cut = NEAR_OBSTACLE_M, True
        lo = min(0.0, closest[0])
        ax.set_ylim(lo - 0.05 * (hi - lo), hi)
        ax.set_xlim(t0, t1)
        ax.grid(True, alpha=0.3)
        kind = "drifting obstacle" if is_drifting(o) else "obstacle"
        ax.set_title(f"{kind} {k + 1} {obstacle_where(o, ' m').replace('drifting ', '')}, "
                     f"r = {o['radius']:g} m", fontsize=9)
        if k % ncols == 0:
            ax.set_ylabel("to surface (m)")
    for ax in axes.flat[len(obstacles):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)")
        ax.xaxis.set_tick_params(labelbottom=True)
    handles = [plt.Line2D([], [], color=colors[vid], lw=1.3, label=f"drone {vid}")
               for vid in sorted(drones)]
    handles.append(plt.Line2D([], [], color="k", lw=1.0, label="obstacle surface"))
    handles += phase_handles(phases)
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.83, 0.93), fontsize=9,
               frameon=False, ncol=legend_columns(len(handles), int(7 * nrows)))
    note = f", axis cut at {NEAR_OBSTACLE_M:g} m" if cut else ""
    fig.suptitle(f"Distance to obstacle surface ({len(obstacles)} obstacles{note})\n{title}",
                 fontsize=11)
    fig.tight_layout(rect=(0.0, 0.0, 0.825, 1.0))
    return fig


def plot_control_terms(drones, title, max_points):
    """Per drone: term norms (left) and adaptation c, |W|, S (right)."""
    n = len(drones)
    fig, axes = plt.subplots(n, 2, figsize=(14, 2.9 * n + 0.8), sharex=True, squeeze=False,
                             gridspec_kw={"width_ratios": [1.5, 1]})
    terms = (("tau_applied", r"$\|\tau\|$ applied (saturated)", "0.7", 3.0),
             ("tau", r"$\|\tau\|$ command", "k", 1.0),
             ("u_c", r"$\|u_c\|$", "tab:blue", 1.0),
             ("u_nn", r"$\|u_{nn}\|$", "tab:green", 1.0),
             ("u_r", r"$\|u_r\|$", "tab:purple", 1.0),
             ("u_ca", r"$\|u_{ca}\|$", "tab:red", 1.0),
             ("u_oa", r"$\|u_{oa}\|$", "tab:brown", 1.0))
    for row, (vid, d) in enumerate(sorted(drones.items())):
        t = d["t_s"]
        left, right = axes[row]
        for key, label, color, lw in terms:
            if f"{key}_x" not in d:  # u_oa: runs before it was recorded
                continue
            left.plot(*decimate(t, norm3(d, key), max_points), color=color, lw=lw,
                      label=label)
        left.set_ylabel(f"drone {vid}\nnorm of (X, Y, N)\n(N, N\u00b7m)")
        left.grid(True, alpha=0.3)

        h_c, = right.plot(*decimate(t, d["c"], max_points), color="tab:blue", lw=1.2,
                          label=r"$c_i$")
        h_s, = right.plot(*decimate(t, d["s"], max_points), color="tab:green", lw=1.2,
                          label=r"$S_i$")
        right.set_ylabel(r"$c_i$, $S_i$")
        right.grid(True, alpha=0.3)
        twin = right.twinx()
        h_w, = twin.plot(*decimate(t, d["w_norm"], max_points), color="tab:red", lw=1.2,
                         label=r"$\|\hat W_i\|$")
        twin.set_ylabel(r"$\|\hat W_i\|$", color="tab:red")
        twin.tick_params(axis="y", colors="tab:red")
        if row == 0:  # legends above the first row, clear of the curves
            left.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize=9, ncol=7,
                        frameon=False, columnspacing=1.2, handlelength=1.6)
            right.legend(handles=[h_c, h_s, h_w], loc="lower center",
                         bbox_to_anchor=(0.5, 1.0), fontsize=9, ncol=3, frameon=False)
    t0 = min(d["t_s"][0] for d in drones.values())
    t1 = max(d["t_s"][-1] for d in drones.values())
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)")
        ax.set_xlim(t0, t1)
    # The title a fixed 0.19 inch below the top edge (0.98 of a 3-drone figure),
    # so that in a tall figure it does not come down onto the legends of row 1.
    fig.suptitle(f"Control terms and adaptation\n{title}", fontsize=11,
                 y=1.0 - 0.19 / fig.get_figheight())
    fig.tight_layout()
    return fig


def saturated_share(d, bin_s=1.0):
    """Per bin of bin_s: (bin centres, share of samples with some horizontal
    axis at its thrust limit), the thrusters delivering visibly less than
    commanded (as summary.json counts it)."""
    t = d["t_s"]
    short = np.zeros(len(t), dtype=bool)
    for axis in ("x", "y", "n"):
        cmd, applied = d[f"tau_{axis}"], d[f"tau_applied_{axis}"]
        with np.errstate(invalid="ignore"):
            short |= np.abs(cmd) - np.abs(applied) > 1e-3
    if not len(t):
        return t, t
    bins = np.floor((t - t[0]) / bin_s).astype(int)
    count = np.bincount(bins)
    hits = np.bincount(bins, weights=short.astype(float))
    keep = count > 0
    centres = t[0] + (np.arange(len(count)) + 0.5) * bin_s
    return centres[keep], hits[keep] / count[keep]


def plot_attitude(drones, summary, title, max_points):
    """Heading error e_psi, yaw rate r and time at the thrust limits, per
    drone: the attitude that pair distances (rotation invariant) do not show."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.4), sharex=True)
    colors = drone_colors(sorted(drones))
    many = len(drones) > MAX_LABELLED_PAIRS
    for vid, d in sorted(drones.items()):
        t = d["t_s"]
        kw = {"color": colors[vid], "lw": 0.7 if many else 1.1, "label": f"drone {vid}"}
        axes[0].plot(*decimate(t, np.degrees(d["e_psi"]), max_points), **kw)
        axes[1].plot(*decimate(t, d["r"], max_points), **kw)
        axes[2].plot(*saturated_share(d), **kw)
    axes[0].set_ylabel(r"heading error $e_\psi$ (deg)")
    axes[1].set_ylabel("yaw rate r (rad/s)")
    axes[2].set_ylabel("share of each second\nat a thrust limit")
    axes[2].set_ylim(-0.03, 1.03)
    summary = summary or {}
    start = summary.get("attitude_from_s")
    diverged = summary.get("diverged")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if isinstance(start, (int, float)):
            ax.axvline(start, color="0.3", ls="--", lw=1.0)
        if isinstance(diverged, dict) and isinstance(diverged.get("time_s"), (int, float)):
            ax.axvline(diverged["time_s"], color="tab:red", lw=1.4)
    notes = []
    if isinstance(start, (int, float)):
        head = summary.get("heading_error_rms_deg")
        sat = summary.get("saturated_fraction_max")
        figures = ""
        if isinstance(head, (int, float)) and isinstance(sat, (int, float)):
            figures = f": heading error RMS {head:.2f} deg, at a limit {100 * sat:.1f} % (worst drone)"
        notes.append(plt.Line2D([], [], color="0.3", ls="--",
                                label=f"judged from t = {start:.1f} s{figures}"))
    if isinstance(diverged, dict):
        notes.append(plt.Line2D([], [], color="tab:red", lw=1.4,
                                label=textwrap.fill(f"ended: {diverged.get('reason', '')}", 100)))
    handles, _ = axes[0].get_legend_handles_labels()
    if many:
        handles = [plt.Line2D([], [], color="0.45", lw=0.9, label=f"{len(drones)} drones")]
    axes[0].legend(handles=handles + notes, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                   fontsize=8, ncol=1 if notes else 4, frameon=False)
    t0 = min(d["t_s"][0] for d in drones.values())
    t1 = max(d["t_s"][-1] for d in drones.values())
    axes[2].set_xlim(t0, t1)
    axes[2].set_xlabel("time t (s)")
    fig.suptitle(f"Attitude and thrust limits\n{title}", fontsize=11)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------

def make_figures(run_dir, max_points, snapshot_period_s, warn):
    """Read the run and return [(basename, Figure)] in the documented order."""
    if not os.path.isdir(run_dir):
        raise RunDataError(f"{run_dir}: not a directory")
    scene_path = os.path.join(run_dir, "scene.json")
    scene = parse_scene(read_json(scene_path), scene_path)
    columns = read_telemetry(os.path.join(run_dir, "telemetry.csv"), warn)
    summary = read_json(os.path.join(run_dir, "summary.json"), required=False, warn=warn)

    drones = split_by_drone(columns)
    del columns
    unknown = sorted(set(drones) - {v["id"] for v in scene["vehicles"]})
    if unknown:
        warn(f"drone id(s) {unknown} of telemetry.csv are not in scene.json")
    if not has_offsets(drones):
        warn("telemetry.csv has no delta_x, delta_y, delta_z columns (a run recorded "
             "before them): no desired distances drawn")
    lead = leader_id(scene, drones, warn)
    phases = mission_phases(drones, lead)
    title = title_for(scene, summary)

    figures = [("distances",
                plot_distances(drones, scene, lead, phases, title, max_points, summary)),
               ("trajectories",
                plot_trajectories(drones, scene, title, max_points, snapshot_period_s)),
               ("velocities", plot_velocities(drones, title, max_points))]
    depth_columns = all("z" in d for d in drones.values())
    if SIX_DOF_TAG in scene["model"].lower() or has_depth(drones):
        if depth_columns:
            figures.append(("depth", plot_depth(drones, title, max_points)))
        else:
            warn(f"scene.json has model {scene['model']!r} but telemetry.csv has no "
                 "depth columns; no depth figure")
    if scene["obstacles"]:
        figures.append(("obstacle_distance",
                        plot_obstacle_distance(drones, scene, phases, title, max_points)))
    figures.append(("control_terms", plot_control_terms(drones, title, max_points)))
    figures.append(("attitude", plot_attitude(drones, summary, title, max_points)))
    return figures


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Plot the figures of a shoal run (pairwise distances, trajectories, "
                    "velocities, depth and attitude for a 6-DOF run, obstacle distances, "
                    "control terms) into RUN_DIR.")
    add_version_flag(parser)
    parser.add_argument("run_dir", metavar="RUN_DIR",
                        help="folder with telemetry.csv, scene.json and optionally "
                             "summary.json (written by shoal-sim --out)")
    parser.add_argument("--format", choices=("png", "svg", "pdf"), default="png",
                        help="image format of the figures (default: png)")
    parser.add_argument("--max-points", type=int, default=DEFAULT_MAX_POINTS,
                        help="at most this many points per curve (default: %(default)s)")
    parser.add_argument("--snapshot-period", type=float, default=DEFAULT_SNAPSHOT_PERIOD_S,
                        metavar="SECONDS",
                        help="draw the formation every SECONDS on the trajectory plot, "
                             "0 for none (default: %(default)g)")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)

    def warn(message):
        print(f"{PROG}: warning: {message}", file=sys.stderr)

    try:
        figures = make_figures(args.run_dir, max(args.max_points, 4), args.snapshot_period,
                               warn)
    except RunDataError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    for name, fig in figures:
        path = os.path.join(args.run_dir, f"{name}.{args.format}")
        try:
            fig.savefig(path, dpi=DPI, format=args.format)
        except OSError as e:
            print(f"{PROG}: error: cannot write {path}: {e.strerror}", file=sys.stderr)
            return 1
        finally:
            plt.close(fig)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
