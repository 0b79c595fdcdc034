"""Tests of deploy/scripts/plot_run.py on small synthetic run folders.

Run with:  /usr/bin/python3 -m unittest discover -s tests/scripts
"""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, "deploy", "scripts", "plot_run.py")

HEADER = ("t_s,step,id,x,y,psi,u,v,r,tau_x,tau_y,tau_n,tau_applied_x,tau_applied_y,"
          "tau_applied_n,u_c_x,u_c_y,u_c_n,u_nn_x,u_nn_y,u_nn_n,u_r_x,u_r_y,u_r_n,u_ca_x,"
          "u_ca_y,u_ca_n,e_x,e_y,e_psi,e_u,e_v,e_r,c,w_norm,s,formation_scale,detour,mode,"
          "observation_age_s").split(",")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
ALL_FIGURES = ("distances", "trajectories", "velocities", "obstacle_distance", "control_terms")
STEPS = 300
DT = 0.1
OFFSETS = {1: (8.660254037844386, 0.0), 2: (0.0, 5.0), 3: (0.0, -5.0)}


def scene(obstacles=True):
    return {
        "name": "synthetic",
        "waypoints": [[0, 0], [30, 0], [30, 10]],
        "obstacles": [{"center": [15, -4], "radius": 0.5}] if obstacles else [],
        "passages": [{"start": [20, 0], "end": [26, 0], "width": 8, "delta": 2}],
        "vehicles": [{"id": i, "leader": i == 1, "offset": list(OFFSETS[i])} for i in OFFSETS],
        "collision_avoidance": {"enabled": True, "d_in": 4, "d_out": 7},
    }


def telemetry_rows():
    """A formation moving north, shrinking for a while, with a detour flag."""
    rows = []
    for step in range(STEPS):
        t = step * DT
        scale = 0.6 if 12.0 <= t <= 20.0 else 1.0
        detour = 1 if 5.0 <= t <= 15.0 else 0
        for vid, (ox, oy) in OFFSETS.items():
            gain = 1.0 - math.exp(-t / 3.0)  # converge from a spread-out start
            x = 0.1 * 10 * t + scale * ox * gain + 2.0 * (1 - gain) * vid
            y = scale * oy * gain - 1.5 * (1 - gain) * vid
            values = {name: 0.0 for name in HEADER}
            values.update(t_s=t, step=step, id=vid, x=x, y=y, psi=0.1 * math.sin(t),
                          u=1.0 + 0.1 * math.sin(t + vid), v=0.05 * math.cos(t),
                          r=0.02 * math.sin(2 * t), tau_x=5 * math.exp(-t) + 1,
                          tau_y=0.5, tau_n=0.1, tau_applied_x=min(5 * math.exp(-t) + 1, 4),
                          tau_applied_y=0.5, tau_applied_n=0.1, u_c_x=math.exp(-t),
                          u_nn_x=0.3 * gain, u_r_x=0.2, u_ca_y=0.1 * detour,
                          e_x=math.exp(-t), c=1 + gain, w_norm=3 * gain, s=0.5 * gain,
                          formation_scale=scale, detour=detour if vid == 1 else 0,
                          mode=(1 if detour else 0) | (2 if scale < 1 else 0),
                          observation_age_s=0.02 if vid != 1 else 0.0)
            rows.append([values[name] for name in HEADER])
    return rows


def write_run(folder, header=HEADER, rows=None, with_scene=True, obstacles=True,
              with_summary=True):
    with open(os.path.join(folder, "telemetry.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(header)
        for row in telemetry_rows() if rows is None else rows:
            writer.writerow(repr(v) if isinstance(v, float) else v for v in row)
    if with_scene:
        with open(os.path.join(folder, "scene.json"), "w") as f:
            json.dump(scene(obstacles), f)
    if with_summary:
        with open(os.path.join(folder, "summary.json"), "w") as f:
            json.dump({"scenario": "synthetic", "min_pair_distance_m": 5.0,
                       "converged_time_s": 12.5}, f)


def run_script(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          env=env, timeout=120)


class PlotRunTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="plot_run_test_")
        self.run_dir = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def assert_png(self, name):
        path = os.path.join(self.run_dir, name + ".png")
        self.assertTrue(os.path.isfile(path), f"{path} was not written")
        with open(path, "rb") as f:
            head = f.read(8)
        self.assertEqual(head, PNG_MAGIC, f"{path} is not a PNG")
        self.assertGreater(os.path.getsize(path), 10_000, f"{path} is suspiciously small")

    def assert_failed_naming(self, result, filename):
        self.assertNotEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn(filename, result.stderr)
        self.assertNotIn("Traceback", result.stderr)

    def test_writes_every_figure(self):
        write_run(self.run_dir)
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        for name in ALL_FIGURES:
            self.assert_png(name)
        lines = result.stdout.strip().splitlines()
        self.assertEqual(len(lines), len(ALL_FIGURES), result.stdout)
        for name in ALL_FIGURES:
            self.assertTrue(any(line.endswith(name + ".png") for line in lines), name)

    def test_no_obstacle_figure_without_obstacles_nor_summary(self):
        write_run(self.run_dir, obstacles=False, with_summary=False)
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        for name in ALL_FIGURES:
            if name != "obstacle_distance":
                self.assert_png(name)
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "obstacle_distance.png")))

    def test_header_only_fails_naming_telemetry(self):
        write_run(self.run_dir, rows=[])
        self.assert_failed_naming(run_script(self.run_dir), "telemetry.csv")

    def test_empty_file_fails_naming_telemetry(self):
        write_run(self.run_dir)
        open(os.path.join(self.run_dir, "telemetry.csv"), "w").close()
        self.assert_failed_naming(run_script(self.run_dir), "telemetry.csv")

    def test_missing_telemetry_fails_naming_it(self):
        write_run(self.run_dir)
        os.remove(os.path.join(self.run_dir, "telemetry.csv"))
        self.assert_failed_naming(run_script(self.run_dir), "telemetry.csv")

    def test_truncated_last_line_is_skipped_with_warning(self):
        write_run(self.run_dir)
        path = os.path.join(self.run_dir, "telemetry.csv")
        with open(path, "rb") as f:
            data = f.read()
        last_start = data.rstrip(b"\n").rfind(b"\n") + 1
        with open(path, "wb") as f:  # cut the last row half-way, without a newline
            f.write(data[:last_start + (len(data) - last_start) // 2])
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("warning", result.stderr.lower())
        self.assertIn("telemetry.csv", result.stderr)
        for name in ALL_FIGURES:
            self.assert_png(name)

    def test_missing_scene_fails_naming_it(self):
        write_run(self.run_dir, with_scene=False)
        self.assert_failed_naming(run_script(self.run_dir), "scene.json")

    def test_unknown_column_fails(self):
        header = list(HEADER) + ["bogus_column"]
        rows = [row + [0.0] for row in telemetry_rows()[:30]]
        write_run(self.run_dir, header=header, rows=rows)
        result = run_script(self.run_dir)
        self.assert_failed_naming(result, "telemetry.csv")
        self.assertIn("bogus_column", result.stderr)

    def test_help(self):
        result = run_script("--help")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("RUN_DIR", result.stdout)
        self.assertIn("--format", result.stdout)


if __name__ == "__main__":
    unittest.main()
