#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""shoal-sweep: how much camera latency and loss the formation tolerates.

Runs a grid of channel settings over a base scenario, each point a real
multi-process lockstep run through the launcher (plant, one drone per vehicle,
supervisor, on a DDS domain per worker), several in parallel. Every finished
point is appended at once to <out>/results.csv (flushed and synced), so a
killed sweep started again with the same --out continues where it stopped and
loses no finished point. Figures: deploy/scripts/plot_sweep.py.

The default grid: camera delay {0, 50, 100, 200, 500} ms x loss {0, 10, 30,
50} % x burst {independent, mean 5 images} x neighbour prediction
{constant_velocity, hold} x seeds {1, 2}: 140 runs of paper-formation-ca
(without loss the burst length is moot, so those points run once).
--own-delays and --own-predictions add the drones' own-state sensor delay
and its compensation (model, none) as two more axes: a point with own-state
delay raises the stale limit past it, so the failsafe does not end the run
(without delay the compensation has nothing to do: those points run once).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import hashlib
import itertools
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml

from shoal_deploy import children, paths, runs
from shoal_deploy.version import add_version_flag
from shoal_deploy.constants import (EXIT_BAD_INPUT, EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK,
                                    LAUNCHER_STOP_GRACE_S, MAX_DOMAIN, SWEEP_DOMAIN_BASE)

DEFAULT_SCENARIO = paths.SCENARIOS / "paper-formation-ca.yaml"

COLUMNS = ["point", "camera_delay_s", "camera_loss", "burst_length", "prediction",
           "own_delay_s", "own_prediction", "seed",
           "result", "reason", "diverged_at_s", "unstable_at_s", "converged_time_s",
           "pair_error_rms_m", "pair_error_max_m", "formation_rms_m", "min_pair_distance_m",
           "below_d_in_m", "collisions", "heading_error_rms_deg", "yaw_rate_rms_radps",
           "saturated_fraction_max", "misses", "sim_time_s", "wall_time_s"]
OWN_PREDICTIONS = ("model", "none")
# summary.json's failed_by causes that are results of the flight, not of the machine.
FLIGHT_VERDICTS = {"collision", "below_d_in", "unstable"}


def floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers: {e}") from None


def ints(text: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers: {e}") from None


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="shoal-sweep", description=__doc__.split("\n\n")[0])
    add_version_flag(p)
    p.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO, help="base scenario")
    p.add_argument("--out", type=Path, default=paths.RUNS / "sweep",
                   help="sweep folder (results.csv, runs/, figures); reused to resume")
    p.add_argument("--delays", type=floats, default=[0.0, 0.05, 0.1, 0.2, 0.5],
                   help="camera delays (s), comma-separated")
    p.add_argument("--losses", type=floats, default=[0.0, 0.1, 0.3, 0.5],
                   help="camera loss rates in [0, 1), comma-separated")
    p.add_argument("--bursts", type=floats, default=[0.0, 5.0],
                   help="mean loss burst lengths in images (0: independent losses)")
    p.add_argument("--predictions", default="constant_velocity,hold",
                   help="neighbour prediction modes: constant_velocity, hold")
    p.add_argument("--own-delays", type=floats, default=[0.0],
                   help="own-state sensor delays (s), comma-separated (default 0)")
    p.add_argument("--own-predictions", default="model",
                   help="own-state delay compensation: model, none (default model)")
    p.add_argument("--seeds", type=ints, default=[1, 2], help="seeds, comma-separated")
    p.add_argument("--duration-s", type=float, help="override the scenario's duration")
    p.add_argument("--jobs", type=int, default=min(os.cpu_count() or 1, 32),
                   help="runs at once (default: the number of cores, at most 32)")
    p.add_argument("--bin-dir", type=Path, default=paths.BIN_DIR)
    p.add_argument("--domain-base", type=int, default=SWEEP_DOMAIN_BASE,
                   help=f"worker k runs on DDS domain base + k (default {SWEEP_DOMAIN_BASE})")
    p.add_argument("--run-timeout-s", type=float, default=600.0, help="per run, wall clock")
    p.add_argument("--retries", type=int, default=2,
                   help="runs again a point the machine failed (no summary, a lockstep miss, "
                        "a time-out) up to this many times (default 2)")
    p.add_argument("--no-plot", action="store_true", help="do not draw the figures")
    a = p.parse_args(argv)
    a.predictions = [x.strip() for x in a.predictions.split(",") if x.strip()]
    for mode in a.predictions:
        if mode not in ("constant_velocity", "hold"):
            p.error(f"--predictions: unknown mode '{mode}' (constant_velocity, hold)")
    a.own_predictions = [x.strip() for x in a.own_predictions.split(",") if x.strip()]
    for mode in a.own_predictions:
        if mode not in OWN_PREDICTIONS:
            p.error(f"--own-predictions: unknown mode '{mode}' ({', '.join(OWN_PREDICTIONS)})")
    if not a.own_predictions:
        p.error("--own-predictions: give at least one mode")
    for x in a.own_delays:
        # The drones' own-state prediction remembers 256 control periods
        # (2.56 s at 100 Hz): beyond, it would only guess.
        if not 0.0 <= x <= 2.0:
            p.error(f"--own-delays: {x} is not within 0-2 s")
    for x in a.delays:
        if not 0.0 <= x <= 60.0:
            p.error(f"--delays: {x} is not within 0-60 s")
    for x in a.losses:
        if not 0.0 <= x < 1.0:
            p.error(f"--losses: {x} is not within [0, 1)")
    for b in a.bursts:
        if b != 0.0 and b < 1.0:
            p.error(f"--bursts: {b} must be 0 (independent) or at least 1")
    if not 0 <= a.retries <= 10:
        p.error(f"--retries {a.retries}: must be within 0-10")
    if not 1 <= a.jobs <= 64:
        p.error(f"--jobs {a.jobs}: must be within 1-64")
    if not 0 <= a.domain_base <= MAX_DOMAIN - a.jobs:
        p.error(f"--domain-base {a.domain_base}: domains base..base+jobs-1 must be within "
                f"0-{MAX_DOMAIN}")
    if not a.scenario.is_file():
        p.error(f"--scenario {a.scenario}: no such file")
    if a.duration_s is not None and not a.duration_s > 0:
        p.error(f"--duration-s {a.duration_s}: must be positive")
    return a


def point_id(delay: float, loss: float, burst: float, mode: str, seed: int,
             own_delay: float = 0.0, own_mode: str = "model") -> str:
    own = f"-o{own_delay * 1000:g}ms-{own_mode}" if own_delay > 0 else ""
    return f"d{delay * 1000:g}ms-l{loss * 100:g}-b{burst:g}-{mode}{own}-s{seed}"


def grid(a: argparse.Namespace) -> list[dict]:
    points = []
    for delay, loss, burst, mode, own_delay, own_mode, seed in itertools.product(
            a.delays, a.losses, a.bursts, a.predictions, a.own_delays, a.own_predictions,
            a.seeds):
        if loss == 0.0 and burst != a.bursts[0]:
            continue  # without loss the burst length means nothing: one point
        if burst > 0 and loss > 0 and loss / (burst * (1 - loss)) > 1:
            continue  # not a valid Gilbert-Elliott chain (bursts too short for the rate)
        if own_delay == 0.0 and own_mode != a.own_predictions[0]:
            continue  # nothing to compensate: one point
        burst = burst if loss > 0 else 0.0
        own_mode = own_mode if own_delay > 0 else a.own_predictions[0]
        points.append({"point": point_id(delay, loss, burst, mode, seed, own_delay, own_mode),
                       "camera_delay_s": delay, "camera_loss": loss, "burst_length": burst,
                       "prediction": mode, "own_delay_s": own_delay,
                       "own_prediction": own_mode, "seed": seed})
    return points


def top_level(base_text: str, key: str) -> dict:
    """The mapping of a one-line (flow style) top-level key of the base
    scenario ({} when absent or not a mapping)."""
    for line in base_text.splitlines():
        if line.startswith(key + ":"):
            try:
                value = yaml.safe_load(line.split(":", 1)[1])
            except yaml.YAMLError:
                return {}
            return value if isinstance(value, dict) else {}
    return {}


def control_hz(base_text: str) -> float:
    """The base scenario's control rate (rates.control_hz), 100 Hz if unset."""
    try:
        return float(top_level(base_text, "rates").get("control_hz", 100.0))
    except (TypeError, ValueError):
        return 100.0


def variant(base_text: str, p: dict, duration: float | None) -> str:
    """The base scenario with this point's seed, channel and prediction.

    Top-level seed, duration_s, channel and onboard keys of the base are
    replaced; they must be one-line (flow style) entries.
    """
    lines = []
    src = base_text.splitlines()
    own = p.get("own_delay_s", 0.0)
    swept = ("seed", "duration_s", "channel", "onboard") + (("faults",) if own > 0 else ())
    for k, line in enumerate(src):
        key = line.split(":", 1)[0].strip()
        if key in swept and not line.startswith(" ") \
                and line.split(":", 1)[1].split("#")[0].strip() == "":
            raise SystemExit(f"shoal-sweep: the base scenario's '{key}' (line {k + 1}) is a "
                             f"block; write it on one line (flow style) to sweep over it")
    replaced = ("seed", "channel", "onboard") + (("faults",) if own > 0 else ())
    for line in src:
        key = line.split(":", 1)[0].strip()
        if key in replaced and not line.startswith(" "):
            continue
        if key == "duration_s" and duration is not None and not line.startswith(" "):
            continue
        lines.append(line)
    lines.append(f"seed: {p['seed']}")
    if duration is not None:
        lines.append(f"duration_s: {duration}")
    own_state = f", own_state: {{delay_s: {own}}}" if own > 0 else ""
    lines.append(f"channel: {{camera: {{delay_s: {p['camera_delay_s']}, loss: {p['camera_loss']}, "
                 f"burst_length: {p['burst_length']}}}{own_state}}}")
    lines.append(f"onboard: {{neighbour_prediction: {p['prediction']}, "
                 f"own_state_prediction: {p.get('own_prediction', 'model')}}}")
    if own > 0:
        # Stale past the delay plus the default margin (3 periods): the run
        # measures the control law, not the failsafe.
        # The base's other fault settings are kept.
        faults = top_level(base_text, "faults")
        faults["stale_after_periods"] = math.ceil(own * control_hz(base_text) - 1e-9) + 3
        lines.append("faults: " + yaml.safe_dump(faults, default_flow_style=True,
                                                 width=10**6).strip())
    return "\n".join(lines) + "\n"


def done_points(results: Path) -> set[str]:
    if not results.is_file():
        return set()
    rows = runs.read_csv(results)
    return {r["point"] for r in rows if r.get("point") and r.get("result") in ("ok", "failed")}


def ended_by_signal(why: str) -> bool:
    """Whether an attempt ended by a signal (the launcher's EXIT_INTERRUPTED,
    or killed by SIGINT or SIGTERM)."""
    return any(f"(exit {code})" in why for code in (EXIT_INTERRUPTED, -signal.SIGINT,
                                                    -signal.SIGTERM))


def plant_warning(run: Path) -> str:
    """The plant's first warning or error of a run, to say what went wrong."""
    try:
        with open(run / "logs" / "plant.log", errors="replace") as f:
            for line in f:
                if "[warning]" in line or "[error]" in line:
                    return f"; plant: {line.strip()}"
    except OSError:
        pass
    return ""


class Sweep:
    def __init__(self, a: argparse.Namespace):
        self.a = a
        self.out = a.out.resolve()
        self.results = self.out / "results.csv"
        self.lock = threading.Lock()
        self.free_domains = list(range(a.domain_base, a.domain_base + a.jobs))
        self.done = 0
        self.total = 0
        self.t0 = time.monotonic()
        self.failed_to_run = 0
        self.retried = 0
        self.stopping = False

    def append(self, row: dict) -> None:
        with self.lock:
            new = not self.results.is_file() or self.results.stat().st_size == 0
            with open(self.results, "a", newline="") as f:
                w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
                if new:
                    w.writeheader()
                w.writerow(row)
                f.flush()
                os.fsync(f.fileno())
            self.done += 1
            elapsed = time.monotonic() - self.t0
            eta = elapsed / self.done * (self.total - self.done)
            tty = sys.stderr.isatty()
            print(f"{chr(13) if tty else ''}[{self.done}/{self.total}] {row['point']}: "
                  f"{row['result']}{' (' + row['reason'] + ')' if row['result'] != 'ok' else ''}"
                  f" | {elapsed:.0f} s elapsed, about {eta:.0f} s left{chr(27) + '[K' if tty else ''}",
                  end="" if tty else "\n", file=sys.stderr, flush=True)

    def run_point(self, p: dict, base_text: str) -> None:
        """Runs one point, again up to --retries times if the machine failed it.

        A failed attempt's run folder is kept beside the point's (as
        <point>.failed-<n>) with its logs, for the post-mortem.
        """
        with self.lock:
            domain = self.free_domains.pop()
        try:
            for attempt in range(1, self.a.retries + 2):
                if self.stopping:
                    return  # Ctrl-C: no new attempt
                why = self.attempt(p, base_text, domain)
                if why is None:
                    return
                run = self.out / "runs" / p["point"]
                kept = run.with_name(f"{p['point']}.failed-{attempt}")
                shutil.rmtree(kept, ignore_errors=True)
                if run.exists():
                    run.rename(kept)
                # Never again after Ctrl-C: an interrupted run is the user's stop.
                last = (attempt == self.a.retries + 1 or self.stopping or
                        why.startswith("interrupted") or ended_by_signal(why))
                with self.lock:
                    self.retried += 0 if last else 1
                    self.failed_to_run += 1 if last else 0
                print(f"\nshoal-sweep: {p['point']}: {why}; "
                      f"{'not a result, not recorded' if last else 'running it again'} "
                      f"(attempt {attempt} of {self.a.retries + 1}, logs in {kept})",
                      file=sys.stderr, flush=True)
                if last:
                    return
        finally:
            with self.lock:
                self.free_domains.append(domain)

    def attempt(self, p: dict, base_text: str, domain: int) -> str | None:
        """One run of a point: None when it gave a result (recorded), else why not."""
        scen = self.out / "scenarios" / f"{p['point']}.yaml"
        scen.write_text(variant(base_text, p, self.a.duration_s))
        run = self.out / "runs" / p["point"]
        shutil.rmtree(run, ignore_errors=True)  # never read an earlier attempt's summary
        proc = subprocess.Popen(
            [sys.executable, str(paths.LAUNCHER), str(scen), "--out", str(run), "--domain",
             str(domain), "--bin-dir", str(self.a.bin_dir), "--no-plot", "--quiet",
             "--clock", "lockstep"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            preexec_fn=children.die_with_parent)  # a launcher stops its processes with the sweep
        try:
            out, err = proc.communicate(timeout=self.a.run_timeout_s)
        except subprocess.TimeoutExpired:
            # Stopped the launcher's way (SIGTERM: it stops its processes and
            # waits for them), so nothing of this attempt is left on the
            # domain or writing into the run folder when the next one starts.
            children.end(proc, LAUNCHER_STOP_GRACE_S)
            return f"still running after {self.a.run_timeout_s} s, given up"
        r = subprocess.CompletedProcess(proc.args, proc.returncode, out, err)
        row = dict(p)
        s = runs.read_summary(run)
        if s is None:
            # The run did not get as far as a summary: not a result.
            tail = (r.stderr or r.stdout).strip().splitlines()[-1:] or ["no output"]
            return f"no summary (exit {r.returncode}): {tail[0]}"
        for k in COLUMNS:
            if k in s and k not in row:
                row[k] = s[k]
        row["diverged_at_s"] = s["diverged"]["time_s"] if s.get("diverged") else ""
        row["unstable_at_s"] = s["unstable"]["time_s"] if s.get("unstable") else ""
        below = s.get("min_pair_below_d_in")
        row["below_d_in_m"] = below["distance_m"] if below else ""
        row["result"] = s.get("result", "failed")
        row["reason"] = s.get("reason", "")
        # Only outcomes of the flight are results: completed (ok, or failed
        # by the flight) or diverged. A run interrupted, or failed for a
        # reason of the machine (not ready, a plant error, a lockstep miss
        # under load), is not a result: it is run again, and if it never
        # gives one it is not recorded and a later sweep runs it again.
        # Failed by the flight alone (a collision, a pair within d_in, an
        # unstable yaw loop), nothing of the machine (a lockstep miss, a
        # failsafe) among the causes.
        causes = set(s.get("failed_by") or ["unknown"])
        outcome = (row["result"] == "ok" or s.get("diverged") is not None or
                   (row["result"] == "failed" and causes <= FLIGHT_VERDICTS))
        if s.get("run_id") is None or not outcome:
            return f"{row['result']} ({row['reason']}){plant_warning(run)}"
        self.append(row)
        return None

    def run(self) -> int:
        a = self.a
        for name in paths.RUN_BINARIES:
            if paths.find_binary(a.bin_dir, name) is None:
                print(f"shoal-sweep: {name} not found in {a.bin_dir} (build first)",
                      file=sys.stderr)
                return EXIT_ERROR
        (self.out / "scenarios").mkdir(parents=True, exist_ok=True)
        (self.out / "runs").mkdir(parents=True, exist_ok=True)
        points = grid(a)
        # The results only mean something for one base scenario and duration:
        # refuse to resume a sweep folder made with others.
        manifest = self.out / "sweep.json"
        settings = {"scenario_sha256": hashlib.sha256(a.scenario.read_bytes()).hexdigest(),
                    "scenario": str(a.scenario), "duration_s": a.duration_s}
        if manifest.is_file():
            old = json.loads(manifest.read_text())
            if {k: old.get(k) for k in ("scenario_sha256", "duration_s")} != \
                    {k: settings[k] for k in ("scenario_sha256", "duration_s")}:
                print(f"shoal-sweep: {self.out} holds a sweep of another scenario or duration "
                      f"({old.get('scenario')}, duration {old.get('duration_s')}); use another "
                      f"--out", file=sys.stderr)
                return EXIT_BAD_INPUT
        else:
            manifest.write_text(json.dumps(settings, indent=2) + "\n")
        if self.results.is_file() and self.results.stat().st_size > 0:
            if runs.csv_header(self.results) != COLUMNS:
                print(f"shoal-sweep: {self.results} has other columns (made by another "
                      f"version of shoal-sweep); use another --out", file=sys.stderr)
                return EXIT_BAD_INPUT
        finished = done_points(self.results)
        todo = [p for p in points if p["point"] not in finished]
        self.total = len(todo)
        print(f"shoal-sweep: {len(points)} points, {len(points) - len(todo)} already in "
              f"{self.results}, {len(todo)} to run, {a.jobs} at a time", file=sys.stderr)
        base_text = a.scenario.read_text()
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
            futures = [pool.submit(self.run_point, p, base_text) for p in todo]
            try:
                for f in concurrent.futures.as_completed(futures):
                    f.result()
            except KeyboardInterrupt:
                self.stopping = True
                for f in futures:
                    f.cancel()
                print("\nshoal-sweep: interrupted; finished points are in "
                      f"{self.results}, run again to continue", file=sys.stderr)
                return EXIT_INTERRUPTED
        wall = time.monotonic() - self.t0
        retried = f", {self.retried} attempt(s) run again" if self.retried else ""
        failed = f", {self.failed_to_run} point(s) without a result" if self.failed_to_run else ""
        print(f"\nshoal-sweep: {self.done} runs in {wall:.0f} s{retried}{failed}; "
              f"results {self.results}", file=sys.stderr)
        if not a.no_plot and self.results.is_file():
            r = subprocess.run([sys.executable, str(paths.PLOT_SWEEP), str(self.out)], check=False)
            if r.returncode != 0:
                print("shoal-sweep: the figures failed", file=sys.stderr)
                return EXIT_ERROR
        return EXIT_ERROR if self.failed_to_run else EXIT_OK


def main(argv: list[str]) -> int:
    return Sweep(parse_args(argv)).run()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
