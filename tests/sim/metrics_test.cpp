// SPDX-License-Identifier: Apache-2.0
// Summary metrics on hand-made trajectories with known answers.
#include "sim/metrics.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

using namespace shoal;

namespace {

Scenario Pair() {
  return ParseScenario(R"(
name: metrics-test
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], offset: [0, 0]}
  - {id: 2, initial: [0, 10, 0], offset: [0, 10]}
graph: {reference: [1], senses: {2: [1]}}
reference: {waypoints: [[0, 0], [50, 0]]}
obstacles: [{center: [0, 5], radius: 1}]
passages: [{start: [0, -10], end: [0, 20], width: 30, delta: 2}]
)",
                       "metrics-test");
}

std::vector<DroneSample> At(double d) {
  std::vector<DroneSample> x(2);
  x[0].id = 1;
  x[1].id = 2;
  x[1].eta = Vector3d(0, d, 0);
  return x;
}

}  // namespace

TEST_CASE("min pair, collisions and obstacle distance", "[metrics]") {
  RunMetrics m(Pair());
  m.Add(0.0, At(10.0));
  m.Add(0.1, At(0.3));  // closer than the 0.5 m vehicle size: one collision
  m.Add(0.2, At(0.2));  // still the same collision
  m.Add(0.3, At(5.0));
  const auto s = m.Summary(1.0);
  CHECK(s["min_pair_distance_m"].get<double>() == Approx(0.2));
  CHECK(s["min_pair_time_s"].get<double>() == Approx(0.2));
  CHECK(s["collisions"].get<int>() == 1);
  // Vehicle 1 sits at the origin: 5 m from the obstacle centre, 4 m from its surface.
  // Vehicle 2 at (0, 5) at t = 0.3 sits on the centre: −1 m (inside).
  CHECK(s["min_obstacle_distance_m"].get<double>() == Approx(-1.0));
  CHECK(s["passage_pair_distance_m"]["min"].get<double>() == Approx(0.2));
  CHECK(s["passage_pair_distance_m"]["max"].get<double>() == Approx(10.0));
}

TEST_CASE("converged time is the last violation while the shape is steady", "[metrics]") {
  MetricsOptions o;
  o.settle_after_change_s = 0.0;
  RunMetrics m(Pair(), o);
  m.Add(0.0, At(5.0));
  m.Add(1.0, At(9.0));
  m.Add(2.0, At(9.8));  // within 0.5 m from here on
  m.Add(3.0, At(10.1));
  m.Add(4.0, At(10.0));
  CHECK(m.converged_time() == Approx(2.0));  // first good sample after the last violation
  const auto s = m.Summary(2.0);
  CHECK(s["formation_rms_m"].get<double>() == Approx(std::sqrt((0.04 + 0.01 + 0.0) / 3.0)));
  CHECK(s["real_time_factor"].get<double>() == Approx(2.0));
}

TEST_CASE("never converged reports null", "[metrics]") {
  RunMetrics m(Pair(), MetricsOptions{0.5, 0.0, 0.5, 30.0});
  m.Add(0.0, At(5.0));
  m.Add(1.0, At(5.0));
  CHECK(m.converged_time() < 0);
  CHECK(m.Summary(1.0)["converged_time_s"].is_null());
}

TEST_CASE("divergence: detected once, with the reason, and the numbers of before kept",
          "[metrics][divergence]") {
  SECTION("a pair far off its distance") {
    RunMetrics m(Pair());
    m.Add(0.0, At(10.0));
    m.Add(0.1, At(35.0));  // 25 m off: not yet
    CHECK(m.divergence().empty());
    m.Add(0.2, At(45.0));  // 35 m off
    CHECK_THAT(m.divergence(), Catch::Contains("35.0 m off"));
    CHECK(m.divergence_time() == Approx(0.2));
    m.Add(0.3, At(80.0));
    CHECK(m.divergence_time() == Approx(0.2));  // the first time stays
    const auto s = m.Summary(1.0);
    REQUIRE(s["diverged"].is_object());
    CHECK(s["diverged"]["time_s"].get<double>() == Approx(0.2));
  }
  SECTION("a state that is not finite never reaches the numbers") {
    RunMetrics m(Pair());
    m.Add(0.0, At(10.0));
    auto x = At(10.0);
    x[1].eta[0] = std::nan("");
    m.Add(0.1, x);
    CHECK_THAT(m.divergence(), Catch::Contains("vehicle 2 state is not finite"));
    const auto s = m.Summary(1.0);
    CHECK(s["min_pair_distance_m"].get<double>() == Approx(10.0));
    CHECK(s.dump().find("nan") == std::string::npos);
    CHECK(s.dump().find("null") != std::string::npos);  // only nulls where nothing is known
  }
  SECTION("a vehicle faster than any BlueROV") {
    RunMetrics m(Pair());
    auto x = At(10.0);
    x[0].nu = Vector3d(6.0, 0.0, 0.0);
    m.Add(0.0, x);
    CHECK_THAT(m.divergence(), Catch::Contains("vehicle 1 at 6.0 m/s"));
  }
  SECTION("a healthy run does not diverge") {
    RunMetrics m(Pair());
    for (int k = 0; k < 100; ++k) m.Add(0.1 * k, At(10.0 + 0.01 * k));
    CHECK(m.divergence().empty());
    CHECK(m.Summary(1.0)["diverged"].is_null());
  }
}

// ---- δ(t): scheduled desired distances and each shape change ----

namespace {

// A 10 m line abreast across north changes into a 5 m column heading north
// from t = 20 s to t = 30 s.
Scenario Change() {
  return ParseScenario(R"(
name: metrics-change
duration_s: 100
vehicles:
  - {id: 1, leader: true}
  - {id: 2}
  - {id: 3}
graph: {reference: [1], senses: {2: [1], 3: [1, 2]}}
reference: {waypoints: [[0, 0], [100, 0]]}
formation:
  shape: {kind: line_abreast, spacing: 10}
  changes:
    - {at_s: 20, duration_s: 10, shape: {kind: column, spacing: 5}}
)",
                       "metrics-change");
}

/// The drones exactly at p(t) + δ_k(t_shape), p moving north at 0.3 m/s.
std::vector<DroneSample> InShape(const Scenario& s, double t, double t_shape) {
  std::vector<DroneSample> x(s.vehicles.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    x[k].id = s.vehicles[k].id;
    const Vector2d p = Vector2d(0.3 * t, 0.0) + s.schedule.Offset(static_cast<int>(k), t_shape);
    x[k].eta = Vector3d(p.x(), p.y(), 0.0);
    x[k].nu = Vector3d(0.3, 0.0, 0.0);
  }
  return x;
}

}  // namespace

TEST_CASE("a shape change: judged from settle_after_change_s after the blend ends",
          "[metrics][shapes]") {
  const Scenario s = Change();
  REQUIRE(s.schedule.stages().size() == 1);
  RunMetrics m(s);  // settle_after_change_s = 10 s
  // Every second up to 60 s (whole seconds: exact in binary).
  for (int k = 0; k <= 60; ++k) m.Add(k, InShape(s, k, k));
  const auto j = m.Summary(1.0);
  REQUIRE(j["formation_changes"].is_array());
  REQUIRE(j["formation_changes"].size() == 1);
  const auto& c = j["formation_changes"][0];
  CHECK(c["at_s"].get<double>() == 20.0);
  CHECK(c["end_s"].get<double>() == 30.0);
  CHECK(c["shape"].get<std::string>() == "column");
  // The blend ends at 30 s; the first sample judged is 30 + 10 s, in tolerance
  // from then on: converged 10 s after the end.
  REQUIRE(c["converged_after_s"].is_number());
  CHECK(c["converged_after_s"].get<double>() == 10.0);
  CHECK(c["max_pair_error_m"].get<double>() == Approx(0.0).margin(1e-9));
  CHECK(j["converged_time_s"].get<double>() == 0.0);
  CHECK(j["pair_error_max_m"].get<double>() == Approx(0.0).margin(1e-9));
}

TEST_CASE("a shape change: nothing is judged during the blend and the settle time",
          "[metrics][shapes]") {
  const Scenario s = Change();
  RunMetrics m(s);
  for (int k = 0; k <= 60; ++k) {
    std::vector<DroneSample> x = InShape(s, k, k);
    // From the start of the blend until just before it is judged, drone 3
    // is 4 m off its slot along the column (8 times the tolerance; below the
    // divergence limit).
    if (k >= 20 && k < 40) x[2].eta[0] += 4.0;
    m.Add(k, x);
  }
  const auto j = m.Summary(1.0);
  const auto& c = j["formation_changes"][0];
  CHECK(c["converged_after_s"].get<double>() == 10.0);
  CHECK(c["max_pair_error_m"].get<double>() == Approx(0.0).margin(1e-9));
  // Neither the overall convergence nor the tail errors saw those samples.
  CHECK(j["converged_time_s"].get<double>() == 0.0);
  CHECK(j["pair_error_max_m"].get<double>() == Approx(0.0).margin(1e-9));
  CHECK(j["formation_rms_m"].get<double>() == Approx(0.0).margin(1e-9));

  // The same 4 m at t = 40 s, once judged: a violation.
  RunMetrics late(s);
  for (int k = 0; k <= 60; ++k) {
    std::vector<DroneSample> x = InShape(s, k, k);
    if (k == 40) x[2].eta[0] += 4.0;
    late.Add(k, x);
  }
  const auto jl = late.Summary(1.0);
  CHECK(jl["formation_changes"][0]["converged_after_s"].get<double>() == 11.0);
  CHECK(jl["formation_changes"][0]["max_pair_error_m"].get<double>() > 3.0);
  CHECK(jl["converged_time_s"].get<double>() == 41.0);
}

TEST_CASE("a shape change: drones left in the old shape never converge", "[metrics][shapes]") {
  const Scenario s = Change();
  RunMetrics m(s);
  for (int k = 0; k <= 60; ++k) m.Add(k, InShape(s, k, 0.0));  // δ(0) throughout
  const auto j = m.Summary(1.0);
  const auto& c = j["formation_changes"][0];
  CHECK(c["converged_after_s"].is_null());
  // The error is that of the old shape against the new one, largest pair.
  const FormationSchedule& d = s.schedule;
  double expected = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      const double was = (d.initial()[a] - d.initial()[b]).norm();
      const double now = (d.stages()[0].offsets[a] - d.stages()[0].offsets[b]).norm();
      expected = std::max(expected, std::abs(was - now));
    }
  }
  REQUIRE(expected > 1.0);
  CHECK(c["max_pair_error_m"].get<double>() == Approx(expected).epsilon(1e-12));
  // Before the change the drones were in shape: converged, then a violation at 40 s.
  CHECK(j["converged_time_s"].is_null());
}

TEST_CASE("no change without formation.changes: an empty list in the summary",
          "[metrics][shapes]") {
  RunMetrics m(Pair());
  m.Add(0.0, At(10.0));
  const auto j = m.Summary(1.0);
  REQUIRE(j["formation_changes"].is_array());
  CHECK(j["formation_changes"].empty());
}

TEST_CASE("min obstacle distance follows a moving obstacle", "[metrics][obstacles]") {
  // An obstacle 20 m north drifting south at 1 m/s: on the origin at t = 20 s.
  const Scenario s = ParseScenario(R"(
name: metrics-moving
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], offset: [0, 0]}
  - {id: 2, initial: [0, 10, 0], offset: [0, 10]}
graph: {reference: [1], senses: {2: [1]}}
reference: {waypoints: [[0, 0], [50, 0]]}
obstacles: [{center: [20, 0], radius: 1, velocity: [-1, 0]}]
)",
                                   "metrics-moving");
  RunMetrics m(s);
  for (int k = 0; k <= 10; ++k) m.Add(k, At(10.0));  // both drones still
  // At 10 s the centre is (10, 0): 9 m from drone 1's surface distance.
  CHECK(m.min_obstacle_distance() == Approx(9.0));
  for (int k = 11; k <= 30; ++k) m.Add(k, At(10.0));
  const auto j = m.Summary(1.0);
  // At 20 s it sits on drone 1: −1 m (inside). The fixed centre would give 19 m.
  CHECK(j["min_obstacle_distance_m"].get<double>() == Approx(-1.0));
  CHECK(j["min_obstacle_time_s"].get<double>() == 20.0);
  CHECK(j["min_obstacle_vehicle"].get<int>() == 1);
}

// ---- the closest pair below d_in ----

namespace {

// Three drones: 4 leads at the origin, 7 is 10 m east of it, 9 beside 7.
// d_in 2.5 m.
Scenario Column() {
  return ParseScenario(R"(
name: metrics-d-in
vehicles:
  - {id: 4, leader: true, offset: [0, 0]}
  - {id: 7, offset: [0, 10]}
  - {id: 9, offset: [3, 10]}
graph: {reference: [4], senses: {7: [4], 9: [4, 7]}}
reference: {waypoints: [[0, 0], [50, 0]]}
collision_avoidance: {d_in: 2.5, d_out: 6}
)",
                       "metrics-d-in");
}

/// 4 at (0, 0), 7 at (0, 10), 9 at (x9, 10): the pair 7–9 is x9 apart, the
/// others 10 m or more.
std::vector<DroneSample> Beside(double x9) {
  std::vector<DroneSample> x(3);
  x[0].id = 4;
  x[1].id = 7;
  x[1].eta = Vector3d(0, 10, 0);
  x[2].id = 9;
  x[2].eta = Vector3d(x9, 10, 0);
  return x;
}

}  // namespace

TEST_CASE("min pair below d_in: the closest pass of two reporting drones", "[metrics][d_in]") {
  const Scenario s = Column();
  REQUIRE(s.collision_avoidance.d_in == 2.5);
  RunMetrics m(s);
  m.Add(12.0, Beside(3.0));
  CHECK_FALSE(m.below_d_in());  // 3 m: outside d_in
  m.Add(12.25, Beside(2.0));
  m.Add(12.5, Beside(1.236));  // the closest
  m.Add(12.75, Beside(2.2));
  REQUIRE(m.below_d_in());
  const auto j = m.Summary(1.0);
  const auto& b = j["min_pair_below_d_in"];
  REQUIRE(b.is_object());
  CHECK(b["pair"] == nlohmann::json::array({7, 9}));
  CHECK(b["distance_m"].get<double>() == 1.236);  // sqrt(1.236²) is exact
  CHECK(b["d_in_m"].get<double>() == 2.5);
  CHECK(b["time_s"].get<double>() == 12.5);
  CHECK(m.below_d_in_reason() ==
        "drones 7 and 9 came within 1.24 m of each other at 12.50 s (d_in 2.50 m)");
}

TEST_CASE("min pair below d_in: null when no pair came within d_in", "[metrics][d_in]") {
  RunMetrics m(Column());
  for (int k = 0; k <= 20; ++k) m.Add(0.5 * k, Beside(2.6 + 0.1 * k));  // 2.6 m at the closest
  CHECK_FALSE(m.below_d_in());
  CHECK(m.below_d_in_reason().empty());
  const auto j = m.Summary(1.0);
  CHECK(j["min_pair_below_d_in"].is_null());
  CHECK(j["min_pair_distance_m"].get<double>() == Approx(2.6));  // the pass was seen
}

TEST_CASE("min pair below d_in: a drone that does not report is not judged", "[metrics][d_in]") {
  RunMetrics m(Column());
  auto lost = Beside(1.0);
  lost[2].valid = false;  // 9 silent while 1 m from 7
  m.Add(1.0, lost);
  CHECK_FALSE(m.below_d_in());
  CHECK(m.min_pair_distance() == 1.0);  // the geometry is still measured
  CHECK(m.Summary(1.0)["min_pair_below_d_in"].is_null());
  // Reporting again at 2 m: judged from then.
  m.Add(2.0, Beside(2.0));
  REQUIRE(m.below_d_in());
  const auto b = m.Summary(1.0)["min_pair_below_d_in"];
  CHECK(b["distance_m"].get<double>() == 2.0);
  CHECK(b["time_s"].get<double>() == 2.0);
}

TEST_CASE("min pair below d_in: d_in shrinks with the leader's formation scale",
          "[metrics][d_in]") {
  SECTION("scale 0.5: 1.5 m is outside the 1.25 m band") {
    RunMetrics m(Column());
    auto x = Beside(1.5);
    for (auto& d : x) d.formation_scale = 0.5;
    m.Add(0.0, x);
    CHECK_FALSE(m.below_d_in());
    CHECK(m.Summary(1.0)["min_pair_below_d_in"].is_null());
    // The same pass at full scale is below d_in.
    RunMetrics full(Column());
    full.Add(0.0, Beside(1.5));
    CHECK(full.below_d_in());
  }
  SECTION("scale 0.5: 1 m is inside, with d_in 1.25 m") {
    RunMetrics m(Column());
    auto x = Beside(1.0);
    x[0].formation_scale = 0.5;  // the leader's scale is the one taken
    m.Add(3.0, x);
    REQUIRE(m.below_d_in());
    const auto b = m.Summary(1.0)["min_pair_below_d_in"];
    CHECK(b["d_in_m"].get<double>() == 1.25);
    CHECK(b["distance_m"].get<double>() == 1.0);
    CHECK_THAT(m.below_d_in_reason(), Catch::Contains("(d_in 1.25 m)"));
  }
  SECTION("a follower's scale is not the formation's") {
    RunMetrics m(Column());
    auto x = Beside(1.5);
    x[1].formation_scale = 0.5;
    x[2].formation_scale = 0.5;
    m.Add(0.0, x);
    REQUIRE(m.below_d_in());
    CHECK(m.Summary(1.0)["min_pair_below_d_in"]["d_in_m"].get<double>() == 2.5);
  }
}

// ---- the yaw limit-cycle detector ----

namespace {

/// Drone 2's yaw command and what the thrusters delivered, drone 1 at rest.
std::vector<DroneSample> Yaw(double cmd, double applied) {
  auto x = At(10.0);
  x[1].tau_cmd[2] = cmd;
  x[1].tau_applied[2] = applied;
  return x;
}

/// Steps k = from..to at 100 Hz (t = k/100 s), drone 2's yaw given by
/// f(k) -> {cmd, applied}.
template <typename F>
void Run(RunMetrics& m, int from, int to, F f) {
  for (int k = from; k <= to; ++k) {
    const auto [cmd, applied] = f(k);
    m.Add(k / 100.0, Yaw(cmd, applied));
  }
}

}  // namespace

TEST_CASE("yaw limit cycle: banging between the limits is flagged", "[metrics][unstable]") {
  const MetricsOptions o;
  REQUIRE(o.unstable_window_s == 5.0);
  RunMetrics m(Pair(), o);
  // The sign flips every 4 steps (25 reversals/s), always at the ±4 N·m limit.
  auto bang = [](int k) {
    const double sign = (k / 4) % 2 ? -1.0 : 1.0;
    return std::pair{10.0 * sign, 4.0 * sign};
  };
  Run(m, 0, 499, bang);  // 0–4.99 s: the first window is not over
  CHECK(m.unstable().empty());
  CHECK(m.Summary(1.0)["unstable"].is_null());
  Run(m, 500, 1500, bang);
  CHECK_THAT(m.unstable(), Catch::StartsWith("drone 2 yaw loop unstable"));
  CHECK_THAT(m.unstable(), !Catch::Contains("drone 1"));
  // 124 reversals in the 500 samples of 0–4.99 s.
  CHECK_THAT(m.unstable(), Catch::Contains("saturated 100 % of 0.0–5.0 s, 24.8 reversals/s"));
  CHECK(m.unstable_time() == 5.0);  // at the end of the first 5 s window, not a later one
  const auto j = m.Summary(1.0);
  REQUIRE(j["unstable"].is_object());
  CHECK(j["unstable"]["time_s"].get<double>() == 5.0);
  CHECK(j["unstable"]["drone"].get<int>() == 2);
  CHECK(j["unstable"]["reason"].get<std::string>() == m.unstable());
  // Marked, not stopped: the run went on to 15 s and did not diverge.
  CHECK(m.divergence().empty());
  CHECK(j["diverged"].is_null());
  CHECK(j["sim_time_s"].get<double>() == 15.0);
}

TEST_CASE("yaw limit cycle: a cycle that starts later is marked at the end of its window",
          "[metrics][unstable]") {
  RunMetrics m(Pair());
  // Clean (inside the limit) for the first window, banging from 5 s on.
  Run(m, 0, 1500, [](int k) {
    const double sign = (k / 4) % 2 ? -1.0 : 1.0;
    return k < 500 ? std::pair{1.0, 1.0} : std::pair{10.0 * sign, 4.0 * sign};
  });
  CHECK(m.unstable_time() == 10.0);
  CHECK_THAT(m.unstable(), Catch::Contains("of 5.0–10.0 s"));
}

TEST_CASE("yaw limit cycle: a long turn at the limit is not flagged", "[metrics][unstable]") {
  RunMetrics m(Pair());
  Run(m, 0, 1200, [](int) { return std::pair{10.0, 4.0}; });  // 12 s, one sign
  CHECK(m.unstable().empty());
  // Saturated throughout: the attitude figures see it.
  CHECK(m.Summary(1.0)["drones"][1]["attitude"]["saturated_fraction"][2].get<double>() == 1.0);
}

TEST_CASE("yaw limit cycle: rapid reversals inside the limit are not flagged",
          "[metrics][unstable]") {
  RunMetrics m(Pair());
  Run(m, 0, 1200, [](int k) {
    const double sign = (k / 4) % 2 ? -1.0 : 1.0;
    return std::pair{3.0 * sign, 3.0 * sign};  // delivered in full
  });
  CHECK(m.unstable().empty());
  CHECK(m.Summary(1.0)["saturated_fraction_max"].get<double>() == 0.0);
}

TEST_CASE("yaw limit cycle: the saturation share must reach unstable_saturation",
          "[metrics][unstable]") {
  // Cycles of 10 steps: `saturated` of them at the limit, the rest well
  // inside; the sign flips every cycle (10 reversals/s of the saturated moment).
  auto pattern = [](int saturated) {
    return [saturated](int k) {
      const double sign = (k / 10) % 2 ? -1.0 : 1.0;
      return k % 10 < saturated ? std::pair{10.0 * sign, 4.0 * sign}
                                : std::pair{2.0 * sign, 2.0 * sign};
    };
  };
  SECTION("40 %: not flagged") {
    RunMetrics m(Pair());
    Run(m, 0, 1200, pattern(4));
    CHECK(m.unstable().empty());
    CHECK(m.Summary(1.0)["unstable"].is_null());
  }
  SECTION("60 %: flagged at the end of the first window") {
    RunMetrics m(Pair());
    Run(m, 0, 1200, pattern(6));
    CHECK_THAT(m.unstable(), Catch::StartsWith("drone 2 yaw loop unstable"));
    CHECK_THAT(m.unstable(), Catch::Contains("saturated 60 %"));
    CHECK(m.unstable_time() == 5.0);
  }
}

// ---- attitude figures ----

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

/// 100 Hz samples at t = k/100 s, 10 m apart (in tolerance) from `good_from`
/// on and 5 m apart (5 m off) before.
std::vector<DroneSample> AttitudeSample(int k, int good_from) {
  return At(k >= good_from ? 10.0 : 5.0);
}

/// Before `from`: every figure grossly off (0.5 rad heading error, 3 rad/s,
/// every axis at its limit), so that any sample of before shows.
void Spoil(std::vector<DroneSample>& x) {
  for (auto& d : x) {
    d.e_psi = 0.5;
    d.nu[2] = 3.0;
    d.tau_cmd = Vector3d(50.0, 30.0, 10.0);
    d.tau_applied = Vector3d(40.0, 20.0, 4.0);  // yaw one way: no limit cycle
  }
}

}  // namespace

TEST_CASE("attitude figures: from the convergence time on", "[metrics][attitude]") {
  RunMetrics m(Pair());
  for (int k = 0; k <= 999; ++k) {  // 0–9.99 s
    auto x = AttitudeSample(k, 300);
    if (k < 300) {
      Spoil(x);
    } else {
      // Drone 1: heading error 0.01 rad, yaw rate ±0.5 rad/s, surge at its
      // limit one sample in 4, yaw one in 10.
      x[0].e_psi = 0.01;
      x[0].nu[2] = k % 2 ? 0.5 : -0.5;
      x[0].tau_cmd = Vector3d(k % 4 == 0 ? 50.0 : 10.0, 5.0, k % 10 == 0 ? 6.0 : 1.0);
      x[0].tau_applied = Vector3d(k % 4 == 0 ? 40.0 : 10.0, 5.0, k % 10 == 0 ? 4.0 : 1.0);
      // Drone 2: heading error ±0.02 rad, yaw rate 0.1 rad/s, sway at its
      // limit every other sample (commanded negative: |τ| counts).
      x[1].e_psi = k % 2 ? 0.02 : -0.02;
      x[1].nu[2] = 0.1;
      x[1].tau_cmd = Vector3d(0.0, k % 2 ? -25.0 : -5.0, 0.0);
      x[1].tau_applied = Vector3d(0.0, k % 2 ? -20.0 : -5.0, 0.0);
    }
    m.Add(k / 100.0, x);
  }
  REQUIRE(m.divergence().empty());
  REQUIRE(m.unstable().empty());
  REQUIRE(m.converged_time() == 3.0);
  const auto j = m.Summary(1.0);
  CHECK(j["attitude_from_s"].get<double>() == 3.0);
  const auto& a1 = j["drones"][0]["attitude"];
  const auto& a2 = j["drones"][1]["attitude"];
  REQUIRE(j["drones"][0]["id"].get<int>() == 1);
  REQUIRE(a1.is_object());
  REQUIRE(a2.is_object());
  CHECK(a1["heading_error_rms_deg"].get<double>() == Approx(0.5729577951308232).epsilon(1e-12));
  CHECK(a1["yaw_rate_rms_radps"].get<double>() == Approx(0.5).epsilon(1e-12));
  CHECK(a1["saturated_fraction"][0].get<double>() == Approx(0.25).epsilon(1e-12));
  CHECK(a1["saturated_fraction"][1].get<double>() == 0.0);
  CHECK(a1["saturated_fraction"][2].get<double>() == Approx(0.1).epsilon(1e-12));
  CHECK(a2["heading_error_rms_deg"].get<double>() == Approx(0.02 * kDegPerRad).epsilon(1e-12));
  CHECK(a2["yaw_rate_rms_radps"].get<double>() == Approx(0.1).epsilon(1e-12));
  CHECK(a2["saturated_fraction"][0].get<double>() == 0.0);
  CHECK(a2["saturated_fraction"][1].get<double>() == Approx(0.5).epsilon(1e-12));
  CHECK(a2["saturated_fraction"][2].get<double>() == 0.0);
  // The worst drone per figure: heading drone 2, yaw rate drone 1, saturation drone 2.
  CHECK(j["heading_error_rms_deg"].get<double>() == Approx(0.02 * kDegPerRad).epsilon(1e-12));
  CHECK(j["yaw_rate_rms_radps"].get<double>() == Approx(0.5).epsilon(1e-12));
  CHECK(j["saturated_fraction_max"].get<double>() == Approx(0.5).epsilon(1e-12));
}

TEST_CASE("attitude figures: from transient_s when the formation never converges",
          "[metrics][attitude]") {
  MetricsOptions o;
  o.transient_s = 4.0;
  RunMetrics m(Pair(), o);
  for (int k = 0; k <= 999; ++k) {
    auto x = AttitudeSample(k, 100000);  // 5 m off throughout
    if (k < 400) {
      Spoil(x);
    } else {
      for (auto& d : x) {
        d.e_psi = 0.01;
        d.nu[2] = -0.2;
      }
    }
    m.Add(k / 100.0, x);
  }
  REQUIRE(m.divergence().empty());
  REQUIRE(m.unstable().empty());
  REQUIRE(m.converged_time() < 0.0);
  const auto j = m.Summary(1.0);
  CHECK(j["converged_time_s"].is_null());
  CHECK(j["attitude_from_s"].get<double>() == 4.0);
  for (int d = 0; d < 2; ++d) {
    INFO("drone index " << d);
    const auto& a = j["drones"][d]["attitude"];
    CHECK(a["heading_error_rms_deg"].get<double>() == Approx(0.5729577951).epsilon(1e-9));
    CHECK(a["yaw_rate_rms_radps"].get<double>() == Approx(0.2).epsilon(1e-12));
    CHECK(a["saturated_fraction"][0].get<double>() == 0.0);
  }
  CHECK(j["saturated_fraction_max"].get<double>() == 0.0);
}

TEST_CASE("attitude figures: over the whole run when it ended within its transient",
          "[metrics][attitude]") {
  MetricsOptions o;
  o.transient_s = 4.0;
  RunMetrics m(Pair(), o);
  for (int k = 0; k <= 299; ++k) {  // 0–2.99 s, never converged
    auto x = AttitudeSample(k, 100000);
    x[0].e_psi = k < 150 ? 0.01 : 0.03;
    x[0].tau_cmd = Vector3d(0.0, 0.0, k < 150 ? 5.0 : 1.0);
    x[0].tau_applied = Vector3d(0.0, 0.0, k < 150 ? 4.0 : 1.0);
    m.Add(k / 100.0, x);
  }
  REQUIRE(m.divergence().empty());
  REQUIRE(m.unstable().empty());
  const auto j = m.Summary(1.0);
  CHECK(j["attitude_from_s"].get<double>() == 0.0);
  const auto& a = j["drones"][0]["attitude"];
  // Half the samples at 0.01 rad, half at 0.03: rms sqrt(0.0005) rad.
  CHECK(a["heading_error_rms_deg"].get<double>() ==
        Approx(std::sqrt(0.0005) * kDegPerRad).epsilon(1e-12));
  CHECK(a["saturated_fraction"][2].get<double>() == Approx(0.5).epsilon(1e-12));
  CHECK(j["heading_error_rms_deg"].get<double>() ==
        Approx(std::sqrt(0.0005) * kDegPerRad).epsilon(1e-12));
  CHECK(j["drones"][1]["attitude"]["heading_error_rms_deg"].get<double>() == 0.0);
}
