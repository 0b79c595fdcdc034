#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Figures and a table from a sweep folder (deploy/sweep.py).

    plot_sweep.py SWEEP_DIR [--tolerance-m 0.5]

Reads SWEEP_DIR/results.csv and writes, in SWEEP_DIR:
  sweep_pair_error.png    pair-distance error (RMS after the transient, mean
                          over seeds) against camera delay and loss, one panel
                          per burst kind and prediction mode; failed runs marked
  sweep_min_distance.png  closest pair, same layout
  sweep_boundary.png      the stability boundary: the largest delay tolerated
                          at each loss (every seed ok and error below tolerance)
  sweep_timeseries.png    pair distances over time, a clean run against the
                          most degraded point of each prediction mode
  sweep_table.md          the boundary as a markdown table
and, when the sweep has own-state delays (--own-delays), from the points
with a clean camera (no delay, no loss):
  sweep_own_state.png     heading error RMS, yaw-rate RMS and the worst
                          drone's time at a thrust limit against own-state
                          delay, one curve per compensation mode; unstable
                          or failed points marked
  sweep_own_state.md      the same as a table, and the largest delay each mode
                          tolerates (every seed ok)
Rows of an older results.csv without the own-state columns read as own-state
delay 0.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # deploy/: shoal_deploy
import plot_run  # noqa: E402  (deploy/scripts: the run folder's telemetry reader)
from shoal_deploy import runs  # noqa: E402
from shoal_deploy.version import add_version_flag  # noqa: E402


def num(x: str) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def load(results: Path) -> list[dict]:
    rows = [r for r in runs.read_csv(results) if r.get("result")]
    if not rows:
        raise SystemExit(f"plot_sweep: {results} holds no finished point")
    return rows


def cell_stats(rows: list[dict], key: str):
    """(prediction, burst) -> {(delay, loss): (mean of key over seeds, all ok?, runs)}.

    A point without loss has no burst length: it appears in every burst panel.
    """
    bursts = sorted({num(r["burst_length"]) for r in rows if num(r["camera_loss"]) > 0}) or [0.0]
    acc = defaultdict(lambda: defaultdict(list))
    for r in rows:
        loss = num(r["camera_loss"])
        for b in (bursts if loss == 0 else [num(r["burst_length"])]):
            acc[(r["prediction"], b)][(num(r["camera_delay_s"]), loss)].append(r)
    out = {}
    for panel_key, cells in acc.items():
        panel = out.setdefault(panel_key, {})
        for dl, rs in cells.items():
            vals = [num(r[key]) for r in rs]
            finite = [v for v in vals if math.isfinite(v)]
            ok = all(r["result"] == "ok" for r in rs)
            # ok for the boundary: every seed completed and stayed finite
            ok = ok and len(finite) == len(vals)
            panel[dl] = (float(np.mean(finite)) if finite else math.nan, ok, len(rs),
                         float(np.std(finite)) if len(finite) > 1 else 0.0,
                         max(finite) if finite else math.nan)
    return out


def heatmaps(rows, key, label, path, cmap):
    stats = cell_stats(rows, key)
    modes = sorted({m for m, _ in stats})
    bursts = sorted({b for _, b in stats})
    delays = sorted({num(r["camera_delay_s"]) for r in rows})
    losses = sorted({num(r["camera_loss"]) for r in rows})
    fig, axes = plt.subplots(len(modes), len(bursts), figsize=(4.6 * len(bursts), 3.8 * len(modes)),
                             squeeze=False)
    finite = [v for p in stats.values() for v, *_ in p.values() if math.isfinite(v)]
    vmin, vmax = (min(finite), max(finite)) if finite else (0, 1)
    for i, mode in enumerate(modes):
        for j, burst in enumerate(bursts):
            ax = axes[i][j]
            grid = np.full((len(losses), len(delays)), np.nan)
            panel = stats.get((mode, burst), {})
            for (d, l), (v, *_) in panel.items():
                grid[losses.index(l), delays.index(d)] = v
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax)
            for (d, l), (v, ok, n, sd, _) in panel.items():
                text = "n/a" if not math.isfinite(v) else f"{v:.2f}"
                if n > 1 and math.isfinite(v):
                    text += f"\n±{sd:.2f}"
                if not ok:
                    text += "\n✗"
                dark = math.isfinite(v) and (v - vmin) / max(vmax - vmin, 1e-12) < 0.5
                if cmap.endswith("_r"):
                    dark = not dark
                ax.text(delays.index(d), losses.index(l), text, ha="center", va="center",
                        fontsize=8, color="white" if dark else "black")
            ax.set_xticks(range(len(delays)), [f"{d * 1000:g}" for d in delays])
            ax.set_yticks(range(len(losses)), [f"{l * 100:g}" for l in losses])
            ax.set_xlabel("camera delay (ms)")
            ax.set_ylabel("camera loss (%)")
            kind = "independent losses" if burst == 0 else f"bursts of {burst:g} images"
            ax.set_title(f"{mode.replace('_', ' ')}, {kind}", fontsize=10)
            fig.colorbar(im, ax=ax, label=label)
    fig.suptitle(f"{label}, mean ± spread (std) over seeds\n✗: some seed failed (diverged or collided)",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def boundary(rows, tolerance):
    """(mode, burst) -> {loss: largest delay tolerated (nan: none)}."""
    stats = cell_stats(rows, "pair_error_rms_m")
    delays = sorted({num(r["camera_delay_s"]) for r in rows})
    out = {}
    for key, panel in stats.items():
        res = {}
        for l in sorted({l for _, l in panel}):
            best = math.nan
            for d in delays:
                cell = panel.get((d, l))
                # Tolerated: every seed ok with its own RMS within tolerance. A
                # cell not (yet) run ends the search: the boundary is not overstated.
                if cell is None or not cell[1] or not cell[4] <= tolerance:
                    break
                best = d
            res[l] = best
        out[key] = res
    return out


def plot_boundary(rows, tolerance, path):
    b = boundary(rows, tolerance)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (mode, burst), res in sorted(b.items()):
        losses = sorted(res)
        ax.plot([l * 100 for l in losses], [res[l] * 1000 if math.isfinite(res[l]) else -20
                                            for l in losses],
                marker="o", linestyle="-" if mode == "constant_velocity" else "--",
                label=f"{mode.replace('_', ' ')}, " +
                      ("independent" if burst == 0 else f"bursts {burst:g}"))
    ax.axhline(0, color="grey", linewidth=0.5)
    ax.set_xlabel("camera loss (%)")
    ax.set_ylabel("largest tolerated camera delay (ms)\n(-20: not even 0 ms)")
    ax.set_title(f"Stability boundary: every seed ok and pair error RMS ≤ {tolerance} m")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return b


def pair_series(run: Path) -> dict:
    """{(i, j): (t, d_ij(t))}, the horizontal distance of every pair of drones
    at the steps both recorded (plot_run's reader of telemetry.csv)."""
    def warn(message):
        print(f"plot_sweep: warning: {message}", file=sys.stderr)
    drones = plot_run.split_by_drone(plot_run.read_telemetry(run / runs.TELEMETRY, warn))
    ids = sorted(drones)
    series = {}
    for k, i in enumerate(ids):
        for j in ids[k + 1:]:
            ia, ib = plot_run.align(drones[i], drones[j])
            series[(i, j)] = (drones[i]["t_s"][ia],
                              plot_run.pair_distance(drones[i], drones[j], ia, ib, False))
    return series


def plot_timeseries(rows, sweep: Path, path):
    def pick(mode, worst):
        cands = [r for r in rows if r["prediction"] == mode and r["seed"] == rows[0]["seed"]]
        if not cands:
            return None
        key = (lambda r: (num(r["camera_delay_s"]), num(r["camera_loss"]), num(r["burst_length"])))
        return max(cands, key=key) if worst else min(cands, key=key)
    chosen = [("clean", pick("constant_velocity", False) or pick("hold", False))]
    for mode in ("constant_velocity", "hold"):
        r = pick(mode, True)
        if r is not None:
            chosen.append((mode.replace("_", " "), r))
    fig, axes = plt.subplots(len(chosen), 1, figsize=(9, 2.8 * len(chosen)), sharex=True,
                             squeeze=False)
    for ax, (title, r) in zip(axes[:, 0], chosen):
        run = sweep / "runs" / r["point"]
        if not (run / runs.TELEMETRY).is_file():
            ax.set_title(f"{title}: {r['point']} (no telemetry)")
            continue
        try:
            series = pair_series(run)
        except plot_run.RunDataError as e:
            print(f"plot_sweep: warning: {e}", file=sys.stderr)
            ax.set_title(f"{title}: {r['point']} (telemetry unreadable)")
            continue
        for p, (t, d) in series.items():
            ax.plot(t, d, linewidth=1, label=f"{p[0]}–{p[1]}")
        ax.set_ylabel("distance (m)")
        ax.set_title(f"{title}: delay {num(r['camera_delay_s']) * 1000:g} ms, loss "
                     f"{num(r['camera_loss']) * 100:g} %, burst {r['burst_length']}; {r['result']}",
                     fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1][0].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(b, path):
    losses = sorted({l for res in b.values() for l in res})
    lines = ["| prediction | loss model | " + " | ".join(f"loss {l * 100:g} %" for l in losses) + " |",
             "|---|---|" + "---|" * len(losses)]
    for (mode, burst), res in sorted(b.items()):
        cells = []
        for l in losses:
            v = res.get(l, math.nan)
            cells.append("none" if not math.isfinite(v) else f"≥ {v * 1000:g} ms")
        kind = "independent" if burst == 0 else f"bursts of {burst:g}"
        lines.append(f"| {mode.replace('_', ' ')} | {kind} | " + " | ".join(cells) + " |")
    path.write_text("\n".join(lines) + "\n")
    return "\n".join(lines)


def own_delay(r: dict) -> float:
    v = num(r.get("own_delay_s", "0") or "0")
    return v if math.isfinite(v) else 0.0


def own_rows(rows: list[dict]) -> list[dict]:
    """The points with a clean camera: the own-state delay alone."""
    return [r for r in rows if num(r["camera_delay_s"]) == 0 and num(r["camera_loss"]) == 0]


def own_stats(rows: list[dict]):
    """(neighbour prediction, own prediction) -> [(delay, {metric: mean}, all ok?)]."""
    acc = defaultdict(lambda: defaultdict(list))
    modes = sorted({r.get("own_prediction") or "model" for r in rows if own_delay(r) > 0})
    for r in rows:
        # Without delay the compensation does nothing: the point belongs to every mode.
        for m in (modes if own_delay(r) == 0 else [r.get("own_prediction") or "model"]):
            acc[(r["prediction"], m)][own_delay(r)].append(r)
    out = {}
    for key, by_delay in acc.items():
        series = []
        for d in sorted(by_delay):
            rs = by_delay[d]
            means = {k: float(np.nanmean([num(r.get(k, "")) for r in rs]))
                     if any(math.isfinite(num(r.get(k, ""))) for r in rs) else math.nan
                     for k in ("heading_error_rms_deg", "yaw_rate_rms_radps",
                               "saturated_fraction_max", "pair_error_rms_m")}
            series.append((d, means, all(r["result"] == "ok" for r in rs)))
        out[key] = series
    return out


def plot_own_state(rows: list[dict], path: Path, table_path: Path) -> str:
    stats = own_stats(own_rows(rows))
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    panels = (("heading_error_rms_deg", "heading error RMS (deg)"),
              ("yaw_rate_rms_radps", "yaw-rate RMS (rad/s)"),
              ("saturated_fraction_max", "time at a thrust limit\n(worst drone, share)"))
    for (nb, own), series in sorted(stats.items()):
        d = [x[0] * 1000 for x in series]
        style = "-" if own == "model" else "--"
        for ax, (key, label) in zip(axes, panels):
            y = [x[1][key] for x in series]
            ax.plot(d, y, linestyle=style, marker="o", label=f"own state: {own}, neighbours: "
                                                             f"{nb.replace('_', ' ')}")
            bad = [(dd, yy) for dd, yy, x in zip(d, y, series) if not x[2]]
            if bad:
                ax.plot(*zip(*bad), linestyle="none", marker="x", color="tab:red", ms=9)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
    axes[0].plot([], [], linestyle="none", marker="x", color="tab:red", ms=9,
                 label="failed (unstable yaw, or another verdict)")
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("own-state delay (ms)")
    fig.suptitle("Own-state delay: attitude after convergence", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    lines = ["| own state | neighbours | delay | result | heading error RMS | yaw-rate RMS | "
             "at a thrust limit | pair error RMS |", "|---|---|---|---|---|---|---|---|"]
    summary = []
    for (nb, own), series in sorted(stats.items()):
        tolerated = math.nan
        for d, m, ok in series:
            lines.append(f"| {own} | {nb.replace('_', ' ')} | {d * 1000:g} ms | "
                         f"{'ok' if ok else 'failed'} | {m['heading_error_rms_deg']:.2f}° | "
                         f"{m['yaw_rate_rms_radps']:.3f} rad/s | "
                         f"{100 * m['saturated_fraction_max']:.1f} % | "
                         f"{m['pair_error_rms_m']:.3f} m |")
        for d, _, ok in series:
            if not ok:
                break
            tolerated = d
        summary.append(f"own state {own}, neighbours {nb.replace('_', ' ')}: "
                       + (f"tolerates ≥ {tolerated * 1000:g} ms" if math.isfinite(tolerated)
                          else f"tolerates none of the delays swept (from "
                               f"{series[0][0] * 1000:g} ms)"))
    text = "\n".join(lines) + "\n\n" + "\n".join(f"- {x}" for x in summary) + "\n"
    table_path.write_text(text)
    return text


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="plot_sweep.py", description=__doc__.split("\n\n")[0])
    add_version_flag(p)
    p.add_argument("sweep", type=Path)
    p.add_argument("--tolerance-m", type=float, default=0.5)
    a = p.parse_args(argv)
    results = a.sweep / "results.csv"
    if not results.is_file():
        print(f"plot_sweep: {results}: no such file", file=sys.stderr)
        return 1
    everything = load(results)
    if any(own_delay(r) > 0 for r in everything):
        print(plot_own_state(everything, a.sweep / "sweep_own_state.png",
                             a.sweep / "sweep_own_state.md"))
    # The camera figures: the points without own-state delay.
    rows = [r for r in everything if own_delay(r) == 0]
    cells = {(num(r["camera_delay_s"]), num(r["camera_loss"])) for r in rows}
    if len(cells) > 1:
        heatmaps(rows, "pair_error_rms_m", "pair error RMS (m)", a.sweep / "sweep_pair_error.png",
                 "viridis")
        heatmaps(rows, "min_pair_distance_m", "closest pair (m)",
                 a.sweep / "sweep_min_distance.png", "viridis_r")
        b = plot_boundary(rows, a.tolerance_m, a.sweep / "sweep_boundary.png")
        plot_timeseries(rows, a.sweep, a.sweep / "sweep_timeseries.png")
        print(table(b, a.sweep / "sweep_table.md"))
    print(f"plot_sweep: figures in {a.sweep}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
