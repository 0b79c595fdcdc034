// Summary metrics on hand-made trajectories with known answers.
#include <catch2/catch.hpp>

#include "scenario/scenario.hpp"
#include "sim/metrics.hpp"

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
