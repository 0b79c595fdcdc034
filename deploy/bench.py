#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""shoal-bench: the system benchmarks, beside the DDS floor, in one table.

    deploy/bench.py [--sizes 3,10,30] [--realtime-s 60] [--out DIR]

Runs, one after the other on this machine (real processes over Cyclone DDS on
loopback, through the launcher):
  1. ddsperf ping/pong (Cyclone's own tool): one-way latency, the floor of
     one DDS hop (it prints round trip / 2);
  2. lockstep: the paper's formation mission (220 s, 3 drones), then a grid
     of N drones for each size (deploy/scripts/make_swarm.py, 30 s): wall
     time per control step and real-time factor;
  3. realtime at 100 Hz (rate 1) for each size: loop latency (measurement
     published -> its command at the plant) p50/p99/max, how late the steps
     started against their schedule (p99/max), commands that missed their
     window;
  4. the cost of DDS Security: the paper mission in lockstep and 3 drones in
     realtime again, every process authenticated, its access checked and its
     data encrypted (a keystore from deploy/keystore.py), against the plain
     runs above (skip with --no-security);
  5. the cost of watching: the paper mission in lockstep without run.mcap
     (--no-mcap), with it (the default), and with it and a live shoal-view,
     alternated --recording-rounds times (--only-recording runs just this);
  6. ddsperf again, so the floor is seen before and after;
and prints one table with CPU time and peak RSS per process and the ratios
"lockstep step / ddsperf round trip" and "loop latency p99 / ddsperf one-way
p99". Everything it ran stays in the output folder (bench.json, every run
folder). Figures are this machine's, in this invocation: compare ratios, not
numbers from elsewhere.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import statistics
import subprocess
import sys
from pathlib import Path

from shoal_deploy import children, keystore, paths, runs
from shoal_deploy.constants import EXIT_ERROR, EXIT_OK, MAX_DOMAIN, TERM_GRACE_S
from shoal_deploy.version import add_version_flag

PAPER = paths.SCENARIOS / "paper-formation.yaml"
DDS_CONFIG = paths.LOOPBACK_DDS_CONFIG
LOCKSTEP_S = 30.0
PING_S = 6


class BenchError(Exception):
    pass


def ddsperf(domain: int, seconds: int) -> dict:
    """One-way latency from ddsperf ping/pong (12-byte samples), seconds 2.. of the run."""
    env = dict(os.environ, CYCLONEDDS_URI=f"file://{DDS_CONFIG}")
    pong = subprocess.Popen(["ddsperf", "-i", str(domain), "pong"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        r = subprocess.run(["ddsperf", "-i", str(domain), "-D", str(seconds), "ping"], env=env,
                           capture_output=True, text=True, timeout=seconds + 30, check=False)
    finally:
        children.end(pong, TERM_GRACE_S)
    p50, p99 = [], []
    for line in r.stdout.splitlines():
        m = re.search(r"size 12 .* 50% ([0-9.]+)us .* 99% ([0-9.]+)us", line)
        if m:
            p50.append(float(m.group(1)))
            p99.append(float(m.group(2)))
    if len(p50) < 2:
        raise BenchError(f"ddsperf printed no latency figures:\n{r.stdout}{r.stderr}")
    p50, p99 = p50[1:], p99[1:]  # the first second includes discovery
    one_way_p50 = statistics.median(p50)
    return {"one_way_p50_us": one_way_p50, "one_way_p99_us": statistics.median(p99),
            "round_trip_us": 2 * one_way_p50, "seconds": len(p50)}


def launch(scenario: Path, out: Path, domain: int, bin_dir: Path, *args: str) -> dict:
    r = subprocess.run([sys.executable, str(paths.LAUNCHER), str(scenario), "--out", str(out),
                        "--domain", str(domain), "--bin-dir", str(bin_dir), "--no-plot",
                        "--quiet", *args], capture_output=True, text=True, check=False,
                       env=dict(os.environ, CYCLONEDDS_URI=f"file://{DDS_CONFIG}"))
    s = runs.read_summary(out)
    if s is None:
        raise BenchError(f"{scenario.name}: no summary (exit {r.returncode}):\n{r.stderr}")
    s["_exit"] = r.returncode
    s["_processes"] = json.loads((out / runs.LOGS / runs.PROCESSES).read_text())
    return s


def swarm(n: int, seconds: float, folder: Path) -> Path:
    path = folder / f"grid-{n}.yaml"
    subprocess.run([sys.executable, str(paths.MAKE_SWARM), "--drones", str(n), "--shape", "grid",
                    "--duration", f"{seconds:g}", "--out", str(path)], check=True)
    return path


def proc_figures(s: dict) -> dict:
    procs = s["_processes"]
    drones = [p for p in procs if p["name"].startswith("drone")]
    by = {p["name"]: p for p in procs}
    return {"plant_cpu_s": by["plant"]["cpu_s"], "plant_rss_mb": by["plant"]["peak_rss_mb"],
            "supervisor_cpu_s": by["supervisor"]["cpu_s"],
            "supervisor_rss_mb": by["supervisor"]["peak_rss_mb"],
            "drone_cpu_s_max": max(p["cpu_s"] for p in drones),
            "drone_rss_mb_max": max(p["peak_rss_mb"] for p in drones)}


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="shoal-bench", description=__doc__.split("\n\n")[0])
    add_version_flag(p)
    p.add_argument("--sizes", default="3,10,30", help="swarm sizes (default 3,10,30)")
    p.add_argument("--realtime-s", type=float, default=60.0,
                   help="simulated (= wall) seconds of each realtime run (default 60)")
    p.add_argument("--out", type=Path, help="output folder (default runs/bench-<date>-<time>)")
    p.add_argument("--domain", type=int, default=98, help="DDS domain for the runs (and "
                   "domain - 1 for ddsperf; default 98)")
    p.add_argument("--bin-dir", type=Path, default=paths.BIN_DIR)
    p.add_argument("--no-security", action="store_true",
                   help="skip the secure runs (the cost of DDS Security)")
    p.add_argument("--recording-rounds", type=int, default=ROUNDS,
                   help=f"alternations of the recording-cost runs (default {ROUNDS})")
    p.add_argument("--only-recording", action="store_true",
                   help="only the cost of run.mcap and of a live viewer (step 5)")
    a = p.parse_args(argv)
    try:
        sizes = [int(x) for x in a.sizes.split(",")]
    except ValueError:
        p.error(f"--sizes {a.sizes!r}: a comma-separated list of drone counts")
    if any(not 2 <= n <= 100 for n in sizes):
        p.error(f"--sizes {a.sizes}: every size must be within 2-100")
    if not 5.0 <= a.realtime_s <= 3600.0:
        p.error(f"--realtime-s {a.realtime_s}: must be within 5-3600")
    if not 1 <= a.recording_rounds <= 10:
        p.error(f"--recording-rounds {a.recording_rounds}: must be within 1-10")
    if not 1 <= a.domain <= MAX_DOMAIN:
        p.error(f"--domain {a.domain}: must be within 1-{MAX_DOMAIN}")
    for tool in ("ddsperf",):
        if subprocess.run(["which", tool], capture_output=True).returncode != 0:
            p.error(f"{tool} is not installed (deploy/setup.sh installs cyclonedds-tools)")
    out = a.out or paths.stamped_run_folder("bench")
    out = out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    bin_dir = a.bin_dir.resolve()
    res: dict = {"machine": {"cpus": os.cpu_count(), "kernel": platform.release(),
                             "python": platform.python_version()},
                 "started": datetime.datetime.now().isoformat(timespec="seconds")}

    def note(msg: str) -> None:
        print(f"shoal-bench: {msg}", file=sys.stderr, flush=True)

    if a.only_recording:
        try:
            res["recording"] = recording(a, out, bin_dir, note)
        except BenchError as e:
            print(f"shoal-bench: {e}", file=sys.stderr)
            return EXIT_ERROR
        (out / "bench.json").write_text(json.dumps(res, indent=1) + "\n")
        print(recording_table(res["recording"]))
        return EXIT_OK
    try:
        note(f"ddsperf ping/pong, {PING_S} s")
        res["ddsperf_before"] = ddsperf(a.domain - 1, PING_S)
        note("lockstep, the paper's formation mission (220 s)")
        s = launch(PAPER, out / "lockstep-paper", a.domain, bin_dir)
        res["lockstep"] = [{"case": "paper formation (3)", "drones": 3, **lockstep_row(s)}]
        for n in sizes:
            note(f"lockstep, {n} drones ({LOCKSTEP_S:g} s)")
            s = launch(swarm(n, LOCKSTEP_S, out), out / f"lockstep-{n}", a.domain, bin_dir)
            res["lockstep"].append({"case": f"grid {n}", "drones": n, **lockstep_row(s)})
        res["realtime"] = []
        for n in sizes:
            note(f"realtime at 100 Hz, {n} drones ({a.realtime_s:g} s)")
            s = launch(swarm(n, a.realtime_s, out), out / f"realtime-{n}", a.domain, bin_dir,
                       "--clock", "realtime")
            res["realtime"].append({"case": f"grid {n}", "drones": n, **realtime_row(s)})
        if not a.no_security:
            res["security"] = security(a, out, bin_dir, res, sizes, note)
        res["recording"] = recording(a, out, bin_dir, note)
        note(f"ddsperf ping/pong again, {PING_S} s")
        res["ddsperf_after"] = ddsperf(a.domain - 1, PING_S)
    except BenchError as e:
        print(f"shoal-bench: {e}", file=sys.stderr)
        (out / "bench.json").write_text(json.dumps(res, indent=1) + "\n")
        return EXIT_ERROR
    (out / "bench.json").write_text(json.dumps(res, indent=1) + "\n")
    print(table(res))
    note(f"everything in {out}")
    return EXIT_OK


RECORDING_CASES = [("no run.mcap", ["--no-mcap"]), ("run.mcap", []),
                   ("run.mcap + live shoal-view", ["--view", "127.0.0.1:0"])]
ROUNDS = 3


def recording(a, out: Path, bin_dir: Path, note) -> list[dict]:
    """The paper mission in lockstep without run.mcap, with it, and with a
    viewer too, alternated a.recording_rounds times: median wall time of each."""
    walls: dict[str, list[float]] = {c: [] for c, _ in RECORDING_CASES}
    sizes: dict[str, float] = {}
    rounds = a.recording_rounds
    for k in range(rounds):
        for case, args in RECORDING_CASES:
            note(f"recording cost, round {k + 1}/{rounds}: {case}")
            folder = out / f"recording-{k}-{len(walls[case])}-{args[0][2:] if args else 'mcap'}"
            s = launch(PAPER, folder, a.domain, bin_dir, *args)
            if s["result"] != "ok":
                raise BenchError(f"recording cost, {case}: {s['result']} ({s.get('reason')})")
            walls[case].append(s["wall_time_s"])
            mcap = folder / "run.mcap"
            if mcap.exists():
                sizes[case] = mcap.stat().st_size / 1e6
            sizes.setdefault("csv", (folder / "telemetry.csv").stat().st_size / 1e6)
    base = statistics.median(walls[RECORDING_CASES[0][0]])
    return [{"case": c, "wall_s": walls[c], "median_s": statistics.median(walls[c]),
             "ratio": statistics.median(walls[c]) / base, "mcap_mb": sizes.get(c),
             "csv_mb": sizes["csv"]} for c, _ in RECORDING_CASES]


def recording_table(rows: list[dict]) -> str:
    lines = ["| paper mission, lockstep | wall s (each round) | median s | / no run.mcap | "
             "run.mcap MB (telemetry.csv MB) |", "|---|---|---|---|---|"]
    for r in rows:
        each = ", ".join(f"{w:.2f}" for w in r["wall_s"])
        size = "-" if r["mcap_mb"] is None else f"{r['mcap_mb']:.1f} ({r['csv_mb']:.1f})"
        lines.append(f"| {r['case']} | {each} | {r['median_s']:.2f} | {r['ratio']:.2f} | {size} |")
    return "\n".join(lines)


def security(a, out: Path, bin_dir: Path, res: dict, sizes: list[int], note) -> list[dict]:
    """Secure runs beside their plain twins: the paper mission and 3 drones at 100 Hz."""
    ks = out / "keystore"
    try:
        keystore.make_run_keystore(ks, [1, 2, 3], a.domain)  # the CA keys are not kept
    except keystore.KeystoreError as e:
        raise BenchError(f"keystore: {e}") from None
    note("lockstep with DDS Security, the paper's formation mission")
    plain = res["lockstep"][0]
    s = launch(PAPER, out / "secure-lockstep-paper", a.domain, bin_dir, "--keystore", str(ks))
    rows = [{"case": "lockstep, paper formation (3)", "measure": "step us",
             "plain": plain["step_us"], "secure": lockstep_row(s)["step_us"],
             "result": s["result"], **proc_figures(s)}]
    rt_plain = next((x for x in res["realtime"] if x["drones"] == 3), None)
    if rt_plain is None:
        note(f"realtime at 100 Hz, 3 drones ({a.realtime_s:g} s), plain")
        s = launch(swarm(3, a.realtime_s, out), out / "realtime-3", a.domain, bin_dir,
                   "--clock", "realtime")
        rt_plain = realtime_row(s)
    note(f"realtime at 100 Hz with DDS Security, 3 drones ({a.realtime_s:g} s)")
    s = launch(swarm(3, a.realtime_s, out), out / "secure-realtime-3", a.domain, bin_dir,
               "--clock", "realtime", "--keystore", str(ks))
    rt = realtime_row(s)
    for key, name in (("lat_p50_us", "latency p50 us"), ("lat_p99_us", "latency p99 us")):
        rows.append({"case": "realtime 100 Hz, grid 3", "measure": name, "plain": rt_plain[key],
                     "secure": rt[key], "result": s["result"], **proc_figures(s)})
    return rows


def lockstep_row(s: dict) -> dict:
    steps = s["steps"]
    if not steps:
        raise BenchError(f"a lockstep run made no step ({s['result']}: {s.get('reason')})")
    return {"result": s["result"], "steps": steps, "wall_s": s["wall_time_s"],
            "step_us": s["wall_time_s"] / steps * 1e6, "rtf": s["real_time_factor"],
            "misses": s["misses"], **proc_figures(s)}


def realtime_row(s: dict) -> dict:
    lat = s.get("loop_latency_us") or {}
    late = s.get("step_start_lateness_us") or {}
    return {"result": s["result"], "steps": s["steps"], "lat_p50_us": lat.get("p50"),
            "lat_p99_us": lat.get("p99"), "lat_max_us": lat.get("max"),
            "start_late_p99_us": late.get("p99"), "start_late_max_us": late.get("max"),
            "late_commands": s.get("late_commands"), "misses": s["misses"],
            "in_time": (s.get("delivery") or {}).get("commands_in_time_fraction"),
            **proc_figures(s)}


def table(res: dict) -> str:
    b, e = res["ddsperf_before"], res["ddsperf_after"]
    rtt = statistics.mean([b["round_trip_us"], e["round_trip_us"]])
    ow99 = statistics.mean([b["one_way_p99_us"], e["one_way_p99_us"]])
    lines = [
        f"DDS floor (ddsperf ping/pong, 12 B, loopback): one-way p50 {b['one_way_p50_us']:.1f} / "
        f"{e['one_way_p50_us']:.1f} us, p99 {b['one_way_p99_us']:.1f} / {e['one_way_p99_us']:.1f}"
        f" us (before / after); round trip {rtt:.1f} us",
        "",
        "| lockstep | drones | steps | wall s | step us | step / RTT | x real time | plant CPU s "
        "| drone CPU s (max) | drone RSS MB (max) | result |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["lockstep"]:
        lines.append(f"| {r['case']} | {r['drones']} | {r['steps']} | {r['wall_s']:.2f} | "
                     f"{r['step_us']:.0f} | {r['step_us'] / rtt:.1f} | {r['rtf']:.1f} | "
                     f"{r['plant_cpu_s']:.2f} | {r['drone_cpu_s_max']:.2f} | "
                     f"{r['drone_rss_mb_max']:.1f} | {r['result']} |")
    lines += [
        "",
        "| realtime 100 Hz | drones | steps | latency p50 us | p99 us | max us | p99 / one-way p99 "
        "| step start late p99 / max us | late commands | in time | plant CPU s | drone RSS MB "
        "(max) | result |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["realtime"]:
        f = lambda v, fmt="{:.0f}": "-" if v is None else fmt.format(v)  # noqa: E731
        ratio = "-" if r["lat_p99_us"] is None else f"{r['lat_p99_us'] / ow99:.1f}"
        lines.append(f"| {r['case']} | {r['drones']} | {r['steps']} | {f(r['lat_p50_us'])} | "
                     f"{f(r['lat_p99_us'])} | {f(r['lat_max_us'])} | {ratio} | "
                     f"{f(r['start_late_p99_us'])} / {f(r['start_late_max_us'])} | "
                     f"{r['late_commands']} | {f(r['in_time'], '{:.4f}')} | "
                     f"{r['plant_cpu_s']:.2f} | {r['drone_rss_mb_max']:.1f} | {r['result']} |")
    if res.get("security"):
        lines += [
            "",
            "| DDS Security | measure | plain | secure | secure / plain | plant CPU s (secure) "
            "| drone RSS MB (max, secure) | result |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in res["security"]:
            f = lambda v: "-" if v is None else f"{v:.0f}"  # noqa: E731
            ratio = "-" if not r["plain"] or r["secure"] is None else \
                f"{r['secure'] / r['plain']:.2f}"
            lines.append(f"| {r['case']} | {r['measure']} | {f(r['plain'])} | "
                         f"{f(r['secure'])} | {ratio} | {r['plant_cpu_s']:.2f} | "
                         f"{r['drone_rss_mb_max']:.1f} | {r['result']} |")
    if res.get("recording"):
        lines += ["", recording_table(res["recording"])]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
