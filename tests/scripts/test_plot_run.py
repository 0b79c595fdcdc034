# SPDX-License-Identifier: Apache-2.0
"""Tests of deploy/scripts/plot_run.py on small synthetic run folders.

Run with:  /usr/bin/python3 -m unittest discover -s tests/scripts
"""

import csv
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, "deploy", "scripts", "plot_run.py")

HEADER = ("t_s,step,id,x,y,psi,u,v,r,tau_x,tau_y,tau_n,tau_applied_x,tau_applied_y,"
          "tau_applied_n,u_c_x,u_c_y,u_c_n,u_nn_x,u_nn_y,u_nn_n,u_r_x,u_r_y,u_r_n,u_ca_x,"
          "u_ca_y,u_ca_n,e_x,e_y,e_psi,e_u,e_v,e_r,c,w_norm,s,formation_scale,detour,mode,"
          "observation_age_s").split(",")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
ALL_FIGURES = ("distances", "trajectories", "velocities", "obstacle_distance", "control_terms",
               "attitude")
DEPTH_COLUMNS = ("z", "phi", "theta", "w", "tau_z", "tau_applied_z", "e_z")
OA_COLUMNS = ("u_oa_x", "u_oa_y", "u_oa_n")
DELTA_COLUMNS = ("delta_x", "delta_y", "delta_z")
STEPS = 300
DT = 0.1
OFFSETS = {1: (8.660254037844386, 0.0), 2: (0.0, 5.0), 3: (0.0, -5.0)}


def load_plot_run():
    """The script as a module, to look at the curves of its figures."""
    spec = importlib.util.spec_from_file_location("plot_run", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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


def with_depth(rows, z=lambda t, vid: 0.0, phi=lambda t, vid: 0.0,
               theta=lambda t, vid: 0.0):
    """rows of telemetry_rows() with the 6-DOF columns appended (t_s, id first)."""
    return [row + [z(row[0], row[2]), phi(row[0], row[2]), theta(row[0], row[2]),
                   0.0, 0.0, 0.0, 0.0] for row in rows]


def with_offsets(rows, delta, dz=lambda t, vid: 0.0):
    """rows of telemetry_rows() as a newer run records them: the 6-DOF
    columns (zero), u_oa (zero) and the formation offset delta(t, vid) with
    its depth offset dz(t, vid) appended. Header: NEW_HEADER."""
    out = []
    for row in with_depth(rows):
        t, vid = row[0], row[2]
        dx, dy = delta(t, vid)
        out.append(row + [0.0, 0.0, 0.0, dx, dy, dz(t, vid)])
    return out


NEW_HEADER = HEADER + list(DEPTH_COLUMNS) + list(OA_COLUMNS) + list(DELTA_COLUMNS)


def nominal(t, vid):
    """The synthetic run's own offsets at its formation scale (telemetry_rows)."""
    scale = 0.6 if 12.0 <= t <= 20.0 else 1.0
    return scale * OFFSETS[vid][0], scale * OFFSETS[vid][1]


def write_run(folder, header=HEADER, rows=None, with_scene=True, obstacles=True,
              with_summary=True, scene_update=None):
    with open(os.path.join(folder, "telemetry.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(header)
        for row in telemetry_rows() if rows is None else rows:
            writer.writerow(repr(v) if isinstance(v, float) else v for v in row)
    if with_scene:
        content = scene(obstacles)
        if scene_update:
            scene_update(content)
        with open(os.path.join(folder, "scene.json"), "w") as f:
            json.dump(content, f)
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



def smoothstep5(tau):
    tau = min(max(tau, 0.0), 1.0)
    return 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5


def sample(rows, step, vid, column):
    """A value of telemetry_rows() (or with_depth() of them) at step and drone."""
    k = (HEADER + list(DEPTH_COLUMNS)).index(column)
    return next(row[k] for row in rows if row[1] == step and row[2] == vid)


class PlotRunNewKeysTest(unittest.TestCase):
    """Drifting obstacles, formation changes, depth (scene keys and telemetry
    columns of newer runs), and old folders without them."""

    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="plot_run_test_")
        self.run_dir = self._tmp.name
        self.module = load_plot_run()
        self.warnings = []
        self.figures = {}

    def tearDown(self):
        for fig in self.figures.values():
            self.module.plt.close(fig)
        self._tmp.cleanup()

    def make_figures(self):
        self.figures = dict(self.module.make_figures(self.run_dir, 5000, 30.0,
                                                     self.warnings.append))
        return self.figures

    def make_distances(self):
        """The distances figure alone (the others take most of the time)."""
        m = self.module
        scene_path = os.path.join(self.run_dir, "scene.json")
        scene = m.parse_scene(m.read_json(scene_path), scene_path)
        drones = m.split_by_drone(m.read_telemetry(os.path.join(self.run_dir, "telemetry.csv"),
                                                   self.warnings.append))
        lead = m.leader_id(scene, drones, self.warnings.append)
        self.figures = {"distances": m.plot_distances(drones, scene, lead,
                                                      m.mission_phases(drones, lead), "t", 5000)}

    def curve(self, name, label):
        """(t, y) of the curve labelled label in figure name."""
        found = [line for ax in self.figures[name].axes for line in ax.get_lines()
                 if line.get_label() == label]
        self.assertEqual(len(found), 1, f"{name}: curves labelled {label!r}")
        return (np.asarray(found[0].get_xdata(), dtype=float),
                np.asarray(found[0].get_ydata(), dtype=float))

    def legend_texts(self, name):
        return [text.get_text() for text in self.figures[name].axes[0].get_legend().get_texts()]

    def value_at(self, name, label, t):
        times, values = self.curve(name, label)
        k = int(np.argmin(np.abs(times - t)))
        self.assertAlmostEqual(times[k], t, places=6)
        return values[k]

    def test_drifting_obstacle_distance_uses_moving_centre(self):
        def drift(content):
            content["obstacles"] = [{"center": [15, -4], "radius": 0.5,
                                     "velocity": [0.5, 0.2]}]
        write_run(self.run_dir, scene_update=drift)
        self.make_figures()
        rows = telemetry_rows()
        for step in (0, 100, 250):
            t = step * DT
            x, y = sample(rows, step, 2, "x"), sample(rows, step, 2, "y")
            expected = math.hypot(x - (15 + 0.5 * t), y - (-4 + 0.2 * t)) - 0.5
            self.assertAlmostEqual(self.value_at("obstacle_distance", "drone 2", t), expected,
                                   places=9)
        fixed = math.hypot(sample(rows, 100, 2, "x") - 15, sample(rows, 100, 2, "y") + 4) - 0.5
        self.assertGreater(abs(self.value_at("obstacle_distance", "drone 2", 10.0) - fixed), 1.0)
        labels = self.legend_texts("trajectories")
        self.assertIn("drifting obstacle", labels)

    def test_fixed_obstacle_with_zero_velocity_is_as_before(self):
        def still(content):
            content["obstacles"][0]["velocity"] = [0.0, 0.0]
        write_run(self.run_dir, scene_update=still)
        self.make_figures()
        rows = telemetry_rows()
        x, y = sample(rows, 100, 1, "x"), sample(rows, 100, 1, "y")
        self.assertAlmostEqual(self.value_at("obstacle_distance", "drone 1", 10.0),
                               math.hypot(x - 15, y + 4) - 0.5, places=9)
        labels = self.legend_texts("trajectories")
        self.assertNotIn("drifting obstacle", labels)

    def test_desired_distance_is_taken_from_the_recorded_offsets(self):
        new = {1: (0.0, 0.0), 2: (-6.0, 0.0), 3: (-12.0, 0.0)}  # triangle -> column
        depth = {1: 0.0, 2: 1.5, 3: -0.5}

        def delta(t, vid):  # blended from 2 s to 10 s, each drone at its own scale
            s = smoothstep5((t - 2.0) / 8.0)
            scale = (0.6 if 12.0 <= t <= 20.0 else 1.0) * (0.9 if vid == 3 and t > 25 else 1.0)
            return tuple(scale * (OFFSETS[vid][c] + s * (new[vid][c] - OFFSETS[vid][c]))
                         for c in (0, 1))

        def schedule(content):  # a scene that says otherwise: the rows win
            content["formation_changes"] = [
                {"at_s": 20.0, "duration_s": 1.0, "offsets": [[0, 0], [0, 30], [0, -30]]}]
        rows = with_offsets(telemetry_rows(), delta, lambda t, vid: depth[vid])
        truth_only = next(k for k, row in enumerate(rows) if row[1] == 50 and row[2] == 2)
        for c in DELTA_COLUMNS:  # drone 2's telemetry of step 50 never came
            rows[truth_only][NEW_HEADER.index(c)] = float("nan")
        write_run(self.run_dir, header=NEW_HEADER, rows=rows, scene_update=schedule)
        self.make_distances()
        self.assertEqual(self.warnings, [])

        def expected(i, j, t):
            di, dj = delta(t, i), delta(t, j)
            return math.sqrt((di[0] - dj[0]) ** 2 + (di[1] - dj[1]) ** 2
                             + (depth[i] - depth[j]) ** 2)

        for i, j in ((1, 2), (1, 3), (2, 3)):
            label = f"desired $d_{{{i}{j}}}$"
            # before, a quarter into, half-way through the blend, in the
            # passage (scale 0.6), after it, drone 3 alone at 0.9
            for t in (1.0, 4.0, 6.0, 15.0, 22.0, 28.0):
                self.assertAlmostEqual(self.value_at("distances", label, t), expected(i, j, t),
                                       places=9, msg=(label, t))
        self.assertTrue(math.isnan(self.value_at("distances", "desired $d_{12}$", 5.0)))
        self.assertFalse(math.isnan(self.value_at("distances", "desired $d_{13}$", 5.0)))
        labels = self.legend_texts("distances")
        self.assertTrue(any("formation change" in text for text in labels), labels)

    def test_one_desired_curve_when_every_pair_keeps_the_same(self):
        write_run(self.run_dir, header=NEW_HEADER, rows=with_offsets(telemetry_rows(), nominal))
        self.make_distances()
        self.assertEqual(self.warnings, [])
        # the synthetic triangle has all sides 10 m, at the formation scale
        same = r"desired $\|\delta_i-\delta_j\|$"
        self.assertAlmostEqual(self.value_at("distances", same, 15.0), 10.0 * 0.6, places=9)
        self.assertAlmostEqual(self.value_at("distances", same, 25.0), 10.0, places=9)
        lines = [line.get_label() for ax in self.figures["distances"].axes
                 for line in ax.get_lines()]
        self.assertNotIn("desired $d_{12}$", lines)

    def test_some_offset_columns_only_fails_naming_telemetry(self):
        rows = [row[:-1] for row in with_offsets(telemetry_rows()[:30], nominal)]
        write_run(self.run_dir, header=NEW_HEADER[:-1], rows=rows)
        self.assert_fails_naming("telemetry.csv", "delta_z")

    def test_depth_figure_for_six_dof(self):
        rows = with_depth(telemetry_rows(), z=lambda t, vid: 2.0 + vid + 0.1 * t,
                          phi=lambda t, vid: 0.01 * math.sin(t), theta=lambda t, vid: 0.02)
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS), rows=rows,
                  scene_update=lambda c: c.update(model="bluerov2-heavy-6dof"))
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(os.path.isfile(os.path.join(self.run_dir, "depth.png")))
        self.assertIn("depth.png", result.stdout)
        self.assertEqual(len(result.stdout.strip().splitlines()), len(ALL_FIGURES) + 1)
        self.make_figures()
        self.assertIn("depth", self.figures)
        top = self.figures["depth"].axes[0]
        self.assertTrue(top.yaxis_inverted(), "depth axis should point down")
        self.assertAlmostEqual(self.value_at("depth", "drone 3", 10.0), 2.0 + 3 + 1.0,
                               places=9)
        # pair distances in 3-D
        dx = sample(rows, 100, 1, "x") - sample(rows, 100, 2, "x")
        dy = sample(rows, 100, 1, "y") - sample(rows, 100, 2, "y")
        self.assertAlmostEqual(self.value_at("distances", "$d_{12}$", 10.0),
                               math.sqrt(dx ** 2 + dy ** 2 + 1.0), places=9)

    def test_depth_figure_for_non_zero_z_without_model(self):
        rows = with_depth(telemetry_rows(), z=lambda t, vid: 3.0)
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS), rows=rows)
        self.assertIn("depth", self.make_figures())

    def test_no_depth_figure_for_three_dof(self):
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS),
                  rows=with_depth(telemetry_rows()),
                  scene_update=lambda c: c.update(model="bluerov1-3dof"))
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "depth.png")))
        self.assertEqual(len(result.stdout.strip().splitlines()), len(ALL_FIGURES))
        self.assertNotIn("depth", self.make_figures())

    def test_old_folder_without_new_keys_plots_without_desired_distances(self):
        write_run(self.run_dir)  # the old header and a scene without the new keys
        with open(os.path.join(self.run_dir, "scene.json")) as f:
            raw = json.load(f)
        for key in ("formation_changes", "model"):
            self.assertNotIn(key, raw)
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        # No offsets recorded: said once, and no desired distance drawn.
        self.assertEqual(len(result.stderr.strip().splitlines()), 1, result.stderr)
        self.assertIn("delta_x", result.stderr)
        names = [os.path.splitext(os.path.basename(line))[0]
                 for line in result.stdout.strip().splitlines()]
        self.assertEqual(names, list(ALL_FIGURES))
        self.make_figures()
        self.assertEqual(len(self.warnings), 1)
        self.assertIn("no desired distances", self.warnings[0])
        rows = telemetry_rows()
        # fixed obstacle, planar pair distance, nominal desired distance * scale
        x, y = sample(rows, 100, 3, "x"), sample(rows, 100, 3, "y")
        self.assertAlmostEqual(self.value_at("obstacle_distance", "drone 3", 10.0),
                               math.hypot(x - 15, y + 4) - 0.5, places=9)
        dx = sample(rows, 150, 2, "x") - sample(rows, 150, 3, "x")
        dy = sample(rows, 150, 2, "y") - sample(rows, 150, 3, "y")
        self.assertAlmostEqual(self.value_at("distances", "$d_{23}$", 15.0),
                               math.hypot(dx, dy), places=9)
        lines = [line.get_label() for ax in self.figures["distances"].axes
                 for line in ax.get_lines()]
        self.assertFalse([label for label in lines if "desired" in label], lines)
        self.assertNotIn("formation change", " ".join(self.legend_texts("distances")))

    def assert_fails_naming(self, filename, *words):
        result = run_script(self.run_dir)
        self.assertNotEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn(filename, result.stderr)
        self.assertNotIn("Traceback", result.stderr)
        for word in words:
            self.assertIn(word, result.stderr)

    def test_malformed_obstacle_velocity_fails_naming_scene(self):
        for bad in ("fast", [1.0], [1.0, "x"], [1.0, float("nan")], None):
            def update(content, bad=bad):
                content["obstacles"][0]["velocity"] = bad
            write_run(self.run_dir, scene_update=update)
            with self.subTest(velocity=bad):
                self.assert_fails_naming("scene.json", "obstacles[0].velocity")

    def test_malformed_formation_changes_fail_naming_scene(self):
        good = [[0.0, 0.0], [-6.0, 0.0], [-12.0, 0.0]]
        cases = {
            "offsets": [{"at_s": 2, "duration_s": 8, "offsets": good[:2]}],
            "offsets[1]": [{"at_s": 2, "duration_s": 8, "offsets": [[0, 0], [1], [2, 2]]}],
            "duration_s": [{"at_s": 2, "duration_s": -1, "offsets": good}],
            "at_s": [{"at_s": "soon", "duration_s": 8, "offsets": good}],
            "formation_changes[1].at_s": [{"at_s": 2, "duration_s": 8, "offsets": good},
                                          {"at_s": 5, "duration_s": 1, "offsets": good}],
            "formation_changes": {"at_s": 2},
        }
        for word, changes in cases.items():
            write_run(self.run_dir,
                      scene_update=lambda c, ch=changes: c.update(formation_changes=ch))
            with self.subTest(case=word):
                self.assert_fails_naming("scene.json", word)

    def test_malformed_depth_offset_fails_naming_scene(self):
        def update(content):
            content["vehicles"][1]["depth_offset"] = "deep"
        write_run(self.run_dir, scene_update=update)
        self.assert_fails_naming("scene.json", "vehicles[1].depth_offset")

    def test_some_depth_columns_only_fails_naming_telemetry(self):
        rows = [row + [1.0, 0.0] for row in telemetry_rows()[:30]]
        write_run(self.run_dir, header=HEADER + ["z", "phi"], rows=rows)
        self.assert_fails_naming("telemetry.csv", "theta")

    def test_obstacle_repulsion_term_is_drawn_when_recorded(self):
        oa = ["u_oa_x", "u_oa_y", "u_oa_n"]
        rows = [row + [3.0 * row[2], 4.0 * row[2], 0.0] for row in with_depth(telemetry_rows())]
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS) + oa, rows=rows)
        self.make_figures()
        self.assertIn(r"$\|u_{oa}\|$", self.legend_texts("control_terms"))
        lines = [line for ax in self.figures["control_terms"].axes for line in ax.get_lines()
                 if line.get_label() == r"$\|u_{oa}\|$"]
        self.assertEqual(len(lines), len({row[2] for row in rows}))  # one per drone
        # The first row of panels is drone 1: |(3, 4, 0)| = 5 at every sample.
        np.testing.assert_allclose(np.asarray(lines[0].get_ydata(), dtype=float), 5.0)
        # Older runs, without the columns: the term is left out, nothing fails.
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS),
                  rows=with_depth(telemetry_rows()))
        self.make_figures()
        self.assertNotIn(r"$\|u_{oa}\|$", self.legend_texts("control_terms"))

    def test_some_repulsion_columns_only_fails_naming_telemetry(self):
        rows = [row + [1.0] for row in with_depth(telemetry_rows()[:30])]
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS) + ["u_oa_x"], rows=rows)
        self.assert_fails_naming("telemetry.csv", "u_oa_y")

    def test_non_numeric_depth_fails_naming_telemetry(self):
        rows = with_depth(telemetry_rows()[:30])
        rows[4][len(HEADER)] = "deep"
        write_run(self.run_dir, header=HEADER + list(DEPTH_COLUMNS), rows=rows)
        self.assert_fails_naming("telemetry.csv", "'deep' is not a number")

if __name__ == "__main__":
    unittest.main()
