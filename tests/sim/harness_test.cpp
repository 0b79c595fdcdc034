// SPDX-License-Identifier: Apache-2.0
// The paper's results, reproduced by the in-process closed loop on the
// shipped scenarios (deploy/scenarios). Tolerances are explained at each
// assertion; the table of docs/paper.md lists the measured values.
#include "sim/harness.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "scenario/scenario.hpp"

using namespace shoal;

namespace {

Scenario Load(const std::string& name) {
  return LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/" + name + ".yaml");
}

struct Trace {
  // per step: positions of every drone in scenario order
  std::vector<double> t;
  std::vector<std::vector<Vector2d>> p;
  std::vector<std::vector<Vector3d>> tau;
  std::vector<std::vector<double>> c, w, s;
};

Trace Record(const Scenario& sc, nlohmann::json* summary = nullptr) {
  Trace tr;
  const size_t n = sc.vehicles.size();
  HarnessOptions opt;
  opt.on_row = [&](const TelemetryRow& r) {
    if (tr.t.empty() || tr.t.back() != r.t_s) {
      tr.t.push_back(r.t_s);
      tr.p.emplace_back();
      tr.tau.emplace_back();
      tr.c.emplace_back();
      tr.w.emplace_back();
      tr.s.emplace_back();
    }
    tr.p.back().push_back(r.truth.eta.head<2>());
    tr.tau.back().push_back(r.out.tau);
    tr.c.back().push_back(r.out.terms.c);
    tr.w.back().push_back(r.out.terms.w_norm);
    tr.s.back().push_back(r.out.terms.s);
  };
  const HarnessResult res = RunHarness(sc, opt);
  if (summary) *summary = res.summary;
  REQUIRE(tr.p.back().size() == n);
  return tr;
}

/// Largest |d_ij − desired_ij| over all pairs at step k.
double MaxPairError(const Trace& tr, size_t k, double desired) {
  double m = 0;
  const auto& p = tr.p[k];
  for (size_t a = 0; a < p.size(); ++a)
    for (size_t b = a + 1; b < p.size(); ++b)
      m = std::max(m, std::abs((p[a] - p[b]).norm() - desired));
  return m;
}

double MinPair(const Trace& tr) {
  double m = 1e9;
  for (const auto& p : tr.p)
    for (size_t a = 0; a < p.size(); ++a)
      for (size_t b = a + 1; b < p.size(); ++b) m = std::min(m, (p[a] - p[b]).norm());
  return m;
}

size_t StepAt(const Trace& tr, double t) {
  size_t k = 0;
  while (k + 1 < tr.t.size() && tr.t[k] < t - 1e-9) ++k;
  return k;
}

}  // namespace

TEST_CASE("paper formation: pairwise distances converge to 10 m and hold", "[harness][paper]") {
  nlohmann::json sum;
  const Trace tr = Record(Load("paper-formation"), &sum);
  // Paper: the triangle forms within about 30 s (Figure 7d). Here sway is
  // limited to 20 N (0.15 m/s against 134.74 N·s/m of damping), and the
  // pairs are all within 0.5 m from 34 s on; 40 s leaves room for noise-free
  // numeric differences across compilers.
  REQUIRE(sum["converged_time_s"].is_number());
  CHECK(sum["converged_time_s"].get<double>() < 40.0);
  for (size_t k = StepAt(tr, 40.0); k < tr.t.size(); ++k) REQUIRE(MaxPairError(tr, k, 10.0) < 0.5);
  // Holding while tracking: after 60 s the error stays within 0.1 m.
  for (size_t k = StepAt(tr, 60.0); k < tr.t.size(); ++k) REQUIRE(MaxPairError(tr, k, 10.0) < 0.1);
  CHECK(sum["collisions"].get<int>() == 0);
}

TEST_CASE(
    "complete mission: passage at h - delta, recovery, obstacle clearance, bounded adaptation",
    "[harness][paper]") {
  const Scenario sc = Load("paper-complete");
  nlohmann::json sum;
  const Trace tr = Record(sc, &sum);

  // Narrow area (h = 8, Δ = 2): every pair inside the passage at 6 ± 0.5 m.
  REQUIRE(sum["passage_pair_distance_m"].is_object());
  CHECK(sum["passage_pair_distance_m"]["min"].get<double>() > 5.5);
  CHECK(sum["passage_pair_distance_m"]["max"].get<double>() < 6.5);
  // ... and back to 10 m after it (the last 15 s of the mission).
  for (size_t k = StepAt(tr, sc.duration_s - 15.0); k < tr.t.size(); ++k) {
    REQUIRE(MaxPairError(tr, k, 10.0) < 0.5);
  }
  // The formation fits between the walls (8 m wide for a 6 m triangle).
  REQUIRE(sum["min_wall_distance_m"].is_number());
  CHECK(sum["min_wall_distance_m"].get<double>() > 0.5);

  // Bézier detour: the paper reports > 2.8 m of clearance.
  CHECK(sum["min_obstacle_distance_m"].get<double>() > 2.8);
  CHECK(sum["detour"].is_object());
  CHECK(sum["collisions"].get<int>() == 0);

  // Adaptation bounded for the whole mission: c in [c_min, c_max], every
  // column of Ŵ within θ_M√(1+ε) (so ‖Ŵ‖_F within the root of the sum of
  // squares), S within s_max.
  const ControllerParams& cp = sc.controller;
  const double w_max = std::sqrt(1.0 + cp.w_epsilon) * cp.w_bound.norm();
  for (size_t k = 0; k < tr.t.size(); ++k) {
    for (size_t i = 0; i < tr.c[k].size(); ++i) {
      REQUIRE(tr.c[k][i] >= cp.c_min - 1e-12);
      REQUIRE(tr.c[k][i] <= cp.c_max + 1e-12);
      REQUIRE(tr.w[k][i] <= w_max + 1e-9);
      REQUIRE(tr.s[k][i] <= cp.s_max + 1e-12);
    }
  }
  // Commanded forces within the thruster limits after the initial
  // convergence (30 s), for the rest of the mission.
  for (size_t k = StepAt(tr, 30.0); k < tr.t.size(); ++k) {
    for (const Vector3d& tau : tr.tau[k]) {
      for (int a = 0; a < 3; ++a) REQUIRE(std::abs(tau[a]) <= sc.vehicle.tau_max[a]);
    }
  }
}

TEST_CASE("paper narrow area (Figure 6): 6 m inside, 10 m before and after", "[harness][paper]") {
  const Scenario sc = Load("paper-narrow-area");
  nlohmann::json sum;
  const Trace tr = Record(sc, &sum);
  REQUIRE(sum["passage_pair_distance_m"].is_object());
  CHECK(sum["passage_pair_distance_m"]["min"].get<double>() > 5.5);
  CHECK(sum["passage_pair_distance_m"]["max"].get<double>() < 6.5);
  CHECK(sum["min_wall_distance_m"].get<double>() > 0.5);
  // Converged before the shrink begins (about 52 s) ...
  for (size_t k = StepAt(tr, 40.0); k < StepAt(tr, 50.0); ++k)
    REQUIRE(MaxPairError(tr, k, 10.0) < 0.5);
  // ... and recovered by 210 s (it restores once the full-size formation's
  // tail is past the exit, at 201 s, and has converged at 206.4 s).
  for (size_t k = StepAt(tr, 210.0); k < tr.t.size(); ++k) REQUIRE(MaxPairError(tr, k, 10.0) < 0.5);
}

TEST_CASE("obstacle: the detour clears it, the plain path does not", "[harness][paper]") {
  nlohmann::json with, without;
  Record(Load("paper-obstacle"), &with);
  Record(Load("paper-obstacle-no-detour"), &without);
  // Paper (Figure A3): > 2.8 m with the detour; 0.5 m on the plain path. With
  // the stated geometry the plain path passes about 2 m from it (docs/paper.md, "Readings").
  CHECK(with["min_obstacle_distance_m"].get<double>() > 2.8);
  CHECK(without["min_obstacle_distance_m"].get<double>() < 2.5);
}

TEST_CASE("collision avoidance: crossing drones keep 0.9 d_in only with the term", "[harness]") {
  const Scenario with_ca = Load("crossing");
  const Trace a = Record(with_ca);
  const Trace b = Record(Load("crossing-no-ca"));
  CHECK(MinPair(b) < 1.5);
  CHECK(MinPair(a) >= 0.9 * with_ca.collision_avoidance.d_in);
}

namespace {

/// Closest approach of drones i and j over a trace (m).
double PairMin(const Trace& tr, const Scenario& sc, int i, int j) {
  std::size_t a = 0, b = 0;
  for (std::size_t k = 0; k < sc.vehicles.size(); ++k) {
    if (sc.vehicles[k].id == i) a = k;
    if (sc.vehicles[k].id == j) b = k;
  }
  double m = 1e9;
  for (const auto& p : tr.p) m = std::min(m, (p[a] - p[b]).norm());
  return m;
}

bool Senses(const Scenario& sc, int i, int j) {
  const std::vector<int> s = sc.Senses(i);
  return std::find(s.begin(), s.end(), j) != s.end();
}

}  // namespace

TEST_CASE("collision avoidance across the sensing graph: 5 and 10 drones crossing",
          "[harness][avoidance]") {
  // The crossing pair does not sense each other (the graph's consensus links
  // leave them out), yet each sees the other: with the term every pair stays
  // at 0.9 d_in or more, without it the crossing pair closes in.
  for (const auto& [name, i, j] : {std::tuple<std::string, int, int>{"crossing-5", 4, 5},
                                   std::tuple<std::string, int, int>{"crossing-10", 6, 7}}) {
    INFO(name);
    const Scenario with_ca = Load(name);
    const Scenario without = Load(name + "-no-ca");
    REQUIRE_FALSE(Senses(with_ca, i, j));
    REQUIRE_FALSE(Senses(with_ca, j, i));
    nlohmann::json sum_with, sum_without;
    const Trace a = Record(with_ca, &sum_with);
    const Trace b = Record(without, &sum_without);
    const double d_in = with_ca.collision_avoidance.d_in;
    CHECK(MinPair(a) >= 0.9 * d_in);
    CHECK(sum_with["min_pair_below_d_in"].is_null());
    CHECK(sum_with["collisions"].get<int>() == 0);
    CHECK(PairMin(b, without, i, j) < 0.5 * d_in);
    // The summary names the pair and when it came within d_in.
    REQUIRE(sum_without["min_pair_below_d_in"].is_object());
    CHECK(sum_without["min_pair_below_d_in"]["pair"] == nlohmann::json({i, j}));
    CHECK(sum_without["min_pair_below_d_in"]["distance_m"].get<double>() ==
          Approx(PairMin(b, without, i, j)));
    CHECK(sum_without["min_pair_below_d_in"]["d_in_m"].get<double>() == d_in);
    // Every pair converges in the end, the crossing pair to its own slots.
    CHECK(sum_with["converged_time_s"].is_number());
    // The verdict, as the supervisor would judge the same flight.
    CHECK(sum_with["result"] == "ok");
    CHECK(sum_with["failed_by"] == nlohmann::json::array());
    CHECK(sum_without["result"] == "failed");
    const nlohmann::json& failed_by = sum_without["failed_by"];
    CHECK(std::find(failed_by.begin(), failed_by.end(), "below_d_in") != failed_by.end());
    if (sum_without["collisions"].get<int>() > 0)
      CHECK(std::find(failed_by.begin(), failed_by.end(), "collision") != failed_by.end());
    CHECK(sum_without["reason"].get<std::string>().find("d_in") != std::string::npos);
  }
}

TEST_CASE("the leader, sensing nobody, keeps clear of the drones it sees", "[harness][avoidance]") {
  // Drone 2 starts 2 m behind the leader: the leader's graph has no
  // neighbour, yet its avoidance term pushes it away from drone 2 (a
  // graph-only avoidance left the leader's u_ca at zero throughout).
  Scenario sc = Load("paper-formation-ca");
  sc.duration_s = 10.0;
  sc.vehicles[1].initial = Vector3d(sc.vehicles[0].initial[0], sc.vehicles[0].initial[1] - 2.0,
                                    sc.vehicles[0].initial[2]);
  double leader_ca = 0.0;
  HarnessOptions opt;
  opt.on_row = [&](const TelemetryRow& r) {
    if (r.id == sc.LeaderId()) leader_ca = std::max(leader_ca, r.out.terms.u_ca.norm());
  };
  RunHarness(sc, opt);
  CHECK(leader_ca > 10.0);  // N: eq. 27 at 2 m with the gain of 300
  sc.collision_avoidance.enabled = false;
  leader_ca = 0.0;
  RunHarness(sc, opt);
  CHECK(leader_ca == 0.0);
}

TEST_CASE("own-state delay: the yaw limit cycle is caught, the compensation removes it",
          "[harness][own_state]") {
  Scenario sc = Load("paper-complete");
  sc.faults.stale_after_periods = 100;  // the control law, not the failsafe
  SECTION("20 ms uncompensated: a limit cycle at the yaw limit, the distances hardly notice") {
    sc.channel.own_state.delay_s = 0.02;
    sc.onboard.predict_own_state = false;
    const HarnessResult r = RunHarness(sc, {});
    const nlohmann::json& s = r.summary;
    REQUIRE(s["unstable"].is_object());
    CHECK_THAT(s["unstable"]["reason"].get<std::string>(), Catch::Contains("yaw loop unstable"));
    CHECK(s["diverged"].is_null());                          // nothing blows up ...
    CHECK(s["converged_time_s"].is_number());                // ... the pair distances converge ...
    CHECK(s["heading_error_rms_deg"].get<double>() > 20.0);  // ... the heading does not
    CHECK(s["saturated_fraction_max"].get<double>() > 0.5);
  }
  SECTION("50 ms compensated: heading error under 2°, no axis at a limit 5 % of the time") {
    sc.channel.own_state.delay_s = 0.05;
    sc.onboard.predict_own_state = true;
    const HarnessResult r = RunHarness(sc, {});
    const nlohmann::json& s = r.summary;
    CHECK(s["unstable"].is_null());
    CHECK(s["diverged"].is_null());
    CHECK(s["result"] == "ok");
    REQUIRE(s["converged_time_s"].is_number());
    CHECK(s["heading_error_rms_deg"].get<double>() < 2.0);
    CHECK(s["saturated_fraction_max"].get<double>() < 0.05);
  }
  SECTION("without delay the compensation changes nothing, to the bit") {
    sc.duration_s = 20.0;
    sc.onboard.predict_own_state = true;
    const Trace on = Record(sc);
    sc.onboard.predict_own_state = false;
    const Trace off = Record(sc);
    REQUIRE(on.p.size() == off.p.size());
    for (std::size_t k = 0; k < on.p.size(); ++k)
      for (std::size_t i = 0; i < on.p[k].size(); ++i) REQUIRE(on.p[k][i] == off.p[k][i]);
  }
}

TEST_CASE("no shipped scenario is flagged: a clean run is never unstable", "[harness][own_state]") {
  for (const char* name :
       {"paper-formation", "paper-formation-ca", "paper-obstacle", "paper-obstacle-no-detour",
        "paper-narrow-area", "paper-complete", "crossing", "crossing-no-ca", "crossing-5",
        "crossing-10", "wedge-10", "bluerov2-depth"}) {
    INFO(name);
    nlohmann::json s;
    Record(Load(name), &s);
    CHECK(s["unstable"].is_null());
    CHECK(s["diverged"].is_null());
    // Ok, but for the crossing without avoidance, which fails on d_in (not on yaw).
    const bool no_ca = std::string(name).ends_with("-no-ca");
    CHECK(s["result"] == (no_ca ? "failed" : "ok"));
    CHECK(s["saturated_fraction_max"].get<double>() < 0.01);
  }
}

TEST_CASE("collision avoidance on the paper's own initial states", "[harness][paper]") {
  nlohmann::json without, with;
  Record(Load("paper-formation"), &without);
  Record(Load("paper-formation-ca"), &with);
  // The paper's 2 m -> 4 m does not follow from its initial states: drones 2
  // and 3 never come closer than ~5 m even without the term (docs/paper.md, "Readings").
  CHECK(without["min_pair_distance_m"].get<double>() > 4.0);
  CHECK(with["min_pair_distance_m"].get<double>() >= without["min_pair_distance_m"].get<double>());
}

TEST_CASE("the in-process run is deterministic", "[harness]") {
  Scenario sc = Load("paper-complete");
  sc.duration_s = 20.0;
  sc.sensors.camera.noise_pos_m = 0.05;  // exercise the seeded noise too
  const Trace a = Record(sc), b = Record(sc);
  REQUIRE(a.p.size() == b.p.size());
  for (size_t k = 0; k < a.p.size(); ++k)
    for (size_t i = 0; i < a.p[k].size(); ++i) REQUIRE(a.p[k][i] == b.p[k][i]);
  sc.seed = 2;
  const Trace c = Record(sc);
  bool differs = false;
  for (size_t i = 0; i < c.p.back().size(); ++i)
    differs = differs || c.p.back()[i] != a.p.back()[i];
  CHECK(differs);
}

TEST_CASE("a run that blows up ends early, says so, and writes no NaN", "[harness][divergence]") {
  // Camera images 3 s late with half of them lost in bursts, kept for 5 s:
  // even the predicted neighbours are too stale and the formation falls apart.
  Scenario sc = Load("paper-formation-ca");
  sc.channel.camera.delay_s = 3.0;
  sc.channel.camera.loss = {0.5, 5.0};
  sc.onboard.max_observation_age_s = 5.0;
  const HarnessResult r = RunHarness(sc, {});
  const nlohmann::json& s = r.summary;
  REQUIRE(s["diverged"].is_object());
  CHECK_THAT(s["diverged"]["reason"].get<std::string>(),
             Catch::Contains("off its desired distance"));
  CHECK(s["sim_time_s"].get<double>() < sc.duration_s - 1.0);
  CHECK(s["sim_time_s"].get<double>() == Approx(s["diverged"]["time_s"].get<double>()));
  CHECK(s.dump().find("nan") == std::string::npos);
}

// ---- telemetry.csv: the 6-DOF columns ----

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

/// A fresh directory under the system's temporary directory.
std::filesystem::path TempDir(const std::string& tag) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("shoal-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE(
    "telemetry.csv: the header ends with the 6-DOF columns, u_oa and delta, a row carries them",
    "[telemetry][6dof]") {
  const std::string header = TelemetryWriter::Header();
  const std::string tail =
      ",z,phi,theta,w,tau_z,tau_applied_z,e_z,u_oa_x,u_oa_y,u_oa_n,delta_x,delta_y,delta_z\n";
  REQUIRE(header.size() > tail.size());
  CHECK(header.substr(header.size() - tail.size()) == tail);

  const std::filesystem::path dir = TempDir("telemetry6");
  const std::string path = (dir / "telemetry.csv").string();
  TelemetryRow r;
  r.step = 1234;
  r.t_s = 12.34;
  r.id = 2;
  r.truth.eta = Vector3d(1.5, -2.25, 0.125);
  r.truth.nu = Vector3d(0.3, -0.05, 0.01);
  r.truth.z = 4.75;
  r.truth.phi = -0.0125;
  r.truth.theta = 0.03125;
  r.truth.w = -0.2;
  r.tau_applied = Vector3d(10, -3, 0.5);
  r.tau_applied_z = -7.5;
  r.out.tau = Vector3d(11, -3, 0.5);
  r.out.tau_z = -8.0;
  r.out.e_z = 0.6;
  r.out.terms.u_oa = Vector3d(-2.5, 1.25, 0.0);
  r.out.delta = Vector2d(-4.5, 3.0625);
  r.out.delta_z = 1.5;
  const TelemetryRow truth_only = TruthOnlyRow(1235, 12.35, 3, r.truth, Vector3d(1, 2, 3), 6.25);
  {
    TelemetryWriter wr(path);
    wr.Write(r);
    wr.Write(truth_only);
  }
  const std::vector<std::string> lines = ReadLines(path);
  REQUIRE(lines.size() == 3);
  CHECK(lines[0] + "\n" == header);
  const std::vector<std::string> names = SplitCsv(lines[0]);
  auto column = [&](const std::vector<std::string>& row, const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    REQUIRE(it != names.end());
    return std::stod(row[static_cast<size_t>(it - names.begin())]);
  };
  const std::vector<std::string> row = SplitCsv(lines[1]);
  REQUIRE(row.size() == names.size());
  CHECK(column(row, "z") == 4.75);
  CHECK(column(row, "phi") == -0.0125);
  CHECK(column(row, "theta") == 0.03125);
  CHECK(column(row, "w") == -0.2);
  CHECK(column(row, "tau_z") == -8.0);
  CHECK(column(row, "tau_applied_z") == -7.5);
  CHECK(column(row, "e_z") == 0.6);
  CHECK(column(row, "u_oa_x") == -2.5);
  CHECK(column(row, "u_oa_y") == 1.25);
  CHECK(column(row, "u_oa_n") == 0.0);
  CHECK(column(row, "delta_x") == -4.5);
  CHECK(column(row, "delta_y") == 3.0625);
  CHECK(column(row, "delta_z") == 1.5);
  // The columns before them are where they were.
  CHECK(column(row, "step") == 1234.0);
  CHECK(column(row, "x") == 1.5);
  CHECK(column(row, "tau_applied_x") == 10.0);
  CHECK(column(row, "tau_x") == 11.0);
  // A row from the truth alone: depth and attitude and the applied heave are
  // real, the drone's heave command and error are unknown.
  const std::vector<std::string> t = SplitCsv(lines[2]);
  REQUIRE(t.size() == names.size());
  CHECK(column(t, "z") == 4.75);
  CHECK(column(t, "theta") == 0.03125);
  CHECK(column(t, "tau_applied_z") == 6.25);
  CHECK(std::isnan(column(t, "tau_z")));
  CHECK(std::isnan(column(t, "e_z")));
  CHECK(std::isnan(column(t, "u_oa_x")));
  CHECK(std::isnan(column(t, "delta_x")));  // the drone's δ is unknown too
  CHECK(std::isnan(column(t, "delta_z")));
  std::filesystem::remove_all(dir);
}

TEST_CASE("telemetry.csv of a 6-DOF run: z and the heave columns are the loop's",
          "[telemetry][6dof]") {
  Scenario s = Load("bluerov2-depth");
  s.duration_s = 0.5;
  const std::filesystem::path dir = TempDir("harness6");
  HarnessOptions opt;
  opt.out_dir = dir.string();
  std::vector<TelemetryRow> rows;
  opt.on_row = [&](const TelemetryRow& r) { rows.push_back(r); };
  RunHarness(s, opt);
  const std::vector<std::string> lines = ReadLines((dir / "telemetry.csv").string());
  REQUIRE(rows.size() == 150);  // 50 steps × 3 drones
  REQUIRE(lines.size() == rows.size() + 1);
  const std::vector<std::string> names = SplitCsv(lines[0]);
  const size_t n = names.size() - 6;  // the 6-DOF columns end before u_oa and delta
  REQUIRE(names[n - 7] == "z");
  bool heave_commanded = false;
  for (size_t k = 0; k < rows.size(); ++k) {
    const std::vector<std::string> f = SplitCsv(lines[k + 1]);
    REQUIRE(f.size() == names.size());
    INFO("row " << k);
    CHECK(std::stod(f[n - 7]) == rows[k].truth.z);
    CHECK(std::stod(f[n - 6]) == rows[k].truth.phi);
    CHECK(std::stod(f[n - 5]) == rows[k].truth.theta);
    CHECK(std::stod(f[n - 4]) == rows[k].truth.w);
    CHECK(std::stod(f[n - 3]) == rows[k].out.tau_z);
    CHECK(std::stod(f[n - 2]) == rows[k].tau_applied_z);
    CHECK(std::stod(f[n - 1]) == rows[k].out.e_z);
    heave_commanded = heave_commanded || std::abs(rows[k].out.tau_z) > 0.5;
  }
  // The first rows (after the first 0.01 s step) still carry the initial
  // depths of the file: 2.5, 4.5 and 1.5 m.
  CHECK(rows[0].truth.z == Approx(2.5).margin(0.01));
  CHECK(rows[1].truth.z == Approx(4.5).margin(0.01));
  CHECK(rows[2].truth.z == Approx(1.5).margin(0.01));
  CHECK(heave_commanded);
  std::filesystem::remove_all(dir);
}

// ---- the recorded terms add up to the command ----

TEST_CASE("telemetry: a row's terms add up to its command, obstacle repulsion included",
          "[telemetry]") {
  // The obstacle mission without its detour, with the drones' own repulsion
  // on: they pass close to the obstacle, so u_oa is at work.
  Scenario s = Load("paper-obstacle-no-detour");
  s.duration_s = 120.0;
  s.obstacle_repulsion.enabled = true;
  s.obstacle_repulsion.clearance = 1.0;
  s.obstacle_repulsion.band = 3.0;
  s.obstacle_repulsion.gain = 20.0;
  s.obstacle_repulsion.damping = 40.0;
  HarnessOptions opt;
  double max_oa = 0.0, max_err = 0.0;
  long checked = 0;
  opt.on_row = [&](const TelemetryRow& r) {
    const ControlTerms& t = r.out.terms;
    const Vector3d sum = t.u_c - t.u_nn - t.u_r + t.u_ca + t.u_oa;  // eq. 28 + u_oa
    max_oa = std::max(max_oa, t.u_oa.norm());
    max_err = std::max(max_err, (sum - r.out.tau).norm() / (1.0 + r.out.tau.norm()));
    ++checked;
  };
  RunHarness(s, opt);
  CHECK(checked == 12000 * 3);
  CHECK(max_oa > 1.0);  // the term was at work
  CHECK(max_err < 1e-12);
}
