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
