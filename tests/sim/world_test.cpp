// SPDX-License-Identifier: Apache-2.0
// The plant's world: sensors produce only relative, local data; commands are
// held and saturated; acoustic messages are relayed.
#include "sim/world.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

using namespace shoal;

namespace {

Scenario Base() {
  return ParseScenario(R"(
name: world-test
duration_s: 10
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], offset: [0, 0]}
  - {id: 2, initial: [0, 10, 0], offset: [0, 10]}
  - {id: 3, initial: [-10, 0, 0], offset: [-10, 0]}
graph:
  reference: [1]
  senses: {2: [1, 3], 3: [1, 2]}
reference: {waypoints: [[0, 0], [50, 0]], speed_mps: 0.2}
obstacles: [{center: [5, 5], radius: 0.5}]
passages: [{start: [20, 0], end: [30, 0], width: 8, delta: 2}]
)",
                       "world-test");
}

}  // namespace

TEST_CASE("camera observations are relative and in the observer's body frame", "[world]") {
  World w(Base());
  Measurement m;
  w.Measure(w.IndexOf(2), m);  // drone 2 at (0, 10) facing north
  REQUIRE(m.n_neighbours == 2);
  REQUIRE_FALSE(m.has_fix);
  REQUIRE_FALSE(m.has_reference);
  const NeighbourObservation& o1 = m.neighbours[0];
  CHECK(o1.id == 1);
  // Drone 1 is 10 m west of drone 2: in 2's body frame (x forward/north,
  // y starboard/east) that is (0, −10).
  CHECK(o1.p_ij_b.x() == Approx(0.0).margin(1e-12));
  CHECK(o1.p_ij_b.y() == Approx(-10.0));
  const NeighbourObservation& o3 = m.neighbours[1];
  CHECK(o3.id == 3);
  CHECK(o3.p_ij_b.x() == Approx(-10.0));
  CHECK(o3.p_ij_b.y() == Approx(-10.0));
}

TEST_CASE("only the leader gets a fix and the reference", "[world]") {
  World w(Base());
  Measurement m;
  w.Measure(w.IndexOf(1), m);
  CHECK(m.has_fix);
  CHECK(m.has_reference);
  CHECK(m.reference.p_n.isApprox(Vector2d(0, 0)));
  // It senses nobody (the graph), yet its camera sees both others: whom a
  // drone must keep clear of is whoever is in view.
  CHECK(m.n_neighbours == 2);
}

namespace {

/// Ids of the vehicles in a measurement's camera observations.
std::vector<int> SeenIds(const Measurement& m) {
  std::vector<int> ids;
  for (int k = 0; k < m.n_neighbours; ++k) ids.push_back(m.neighbours[k].id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

/// Sonar contacts of a measurement marked as hulls, as (x, y) in the body frame.
std::vector<Vector2d> Hulls(const Measurement& m) {
  std::vector<Vector2d> h;
  for (int k = 0; k < m.n_obstacles; ++k)
    if (m.obstacles[k].hull) h.push_back(m.obstacles[k].p_io_b);
  return h;
}

}  // namespace

TEST_CASE("the camera sees every vehicle in view, graph neighbour or not", "[world][avoidance]") {
  // Drone 2 senses only drone 1; drone 3 is in view all the same.
  Scenario s = Base();
  s.graph.senses = {{2, {1}}, {3, {1, 2}}};
  World w(s);
  Measurement m;
  w.Measure(w.IndexOf(2), m);
  CHECK(SeenIds(m) == std::vector<int>{1, 3});
  CHECK(Hulls(m).empty());  // all in view: the sonar adds no hull
  w.Measure(w.IndexOf(1), m);
  CHECK(SeenIds(m) == std::vector<int>{2, 3});
}

TEST_CASE("a lost vehicle out of view is an obstacle to the sonar, not a live hull",
          "[world][avoidance]") {
  Scenario s = Base();
  s.sensors.camera.fov_deg = 120.0;
  s.sensors.sonar_range_m = 12.0;
  World w(s);
  w.SetLost(w.IndexOf(3), true);
  Measurement m;
  w.Measure(w.IndexOf(1), m);  // drone 2 east (live, out of view), drone 3 astern (lost)
  int live = 0, adrift = 0;
  for (int k = 0; k < m.n_obstacles; ++k) {
    const ObstacleObservation& o = m.obstacles[k];
    if (o.hull) {
      ++live;
      CHECK(o.p_io_b.isApprox(Vector2d(0, 10)));
    } else if (o.p_io_b.isApprox(Vector2d(-10, 0))) {
      ++adrift;
      CHECK(o.radius == kHullRadiusM);
    }
  }
  CHECK(live == 1);
  CHECK(adrift == 1);
}

TEST_CASE("out of the camera's view, a vehicle in sonar range is a hull contact",
          "[world][avoidance]") {
  Scenario s = Base();
  s.sensors.camera.fov_deg = 120.0;  // ±60° about the bow; all three face north
  s.sensors.sonar_range_m = 12.0;
  World w(s);
  Measurement m;
  w.Measure(w.IndexOf(1), m);  // at (0, 0): drone 2 due east (90°), drone 3 astern
  CHECK(m.n_neighbours == 0);
  const std::vector<Vector2d> hulls = Hulls(m);
  REQUIRE(hulls.size() == 2);  // both within 12 m
  CHECK(hulls[0].isApprox(Vector2d(0, 10)));
  CHECK(hulls[1].isApprox(Vector2d(-10, 0)));
  for (int k = 0; k < m.n_obstacles; ++k) {
    if (m.obstacles[k].hull) CHECK(m.obstacles[k].radius == kHullRadiusM);
  }
  // The obstacle at (5, 5) is no hull.
  int plain = 0;
  for (int k = 0; k < m.n_obstacles; ++k) plain += m.obstacles[k].hull ? 0 : 1;
  CHECK(plain == 1);
  // Drone 3 at (−10, 0) sees drone 1 ahead (10 m north) and drone 2 (45°
  // starboard): no hulls; beyond the sonar's range nothing is reported.
  w.Measure(w.IndexOf(3), m);
  CHECK(SeenIds(m) == std::vector<int>{1, 2});
  CHECK(Hulls(m).empty());
}

TEST_CASE("more vehicles in view than the bound: the nearest are reported", "[world][avoidance]") {
  // 40 drones on a line 2 m apart; the one at the end sees 39.
  std::string yaml = "name: many\nduration_s: 1\nvehicles:\n";
  for (int i = 1; i <= 40; ++i) {
    yaml += "  - {id: " + std::to_string(i) + (i == 1 ? ", leader: true" : "") + ", initial: [" +
            std::to_string(-2 * (i - 1)) + ", 0, 0], offset: [" + std::to_string(-2 * (i - 1)) +
            ", 0]}\n";
  }
  yaml += "graph:\n  reference: [1]\n  senses: {";
  // Drone 40, last in the line, senses the leader 78 m ahead: a graph
  // neighbour keeps its place among the 32 however far it is.
  for (int i = 2; i <= 40; ++i)
    yaml += std::to_string(i) + ": [" + std::to_string(i < 40 ? i - 1 : 1) + "]" +
            (i < 40 ? ", " : "}\n");
  yaml += "reference: {waypoints: [[0, 0], [50, 0]], speed_mps: 0.2}\n";
  yaml += "sensors: {camera: {range_m: 100}}\n";
  World w(ParseScenario(yaml, "many.yaml"));
  Measurement m;
  w.Measure(w.IndexOf(1), m);
  REQUIRE(m.n_neighbours == kMaxNeighbours);
  std::vector<int> expected;
  for (int i = 2; i < 2 + kMaxNeighbours; ++i) expected.push_back(i);
  CHECK(SeenIds(m) == expected);  // drones 2..33, the 32 nearest
  w.Measure(w.IndexOf(40), m);
  REQUIRE(m.n_neighbours == kMaxNeighbours);
  expected = {1};
  for (int i = 9; i <= 39; ++i) expected.push_back(i);  // and the 31 nearest
  CHECK(SeenIds(m) == expected);
}

TEST_CASE("camera range and field of view limit what is seen", "[world]") {
  Scenario s = Base();
  s.sensors.camera.range_m = 12.0;
  {
    World w(s);
    Measurement m;
    w.Measure(w.IndexOf(2), m);
    REQUIRE(m.n_neighbours == 1);  // drone 3 is 14.1 m away
    CHECK(m.neighbours[0].id == 1);
  }
  s.sensors.camera.range_m = 40.0;
  s.sensors.camera.fov_deg = 120.0;  // ±60° about the bow (north)
  {
    World w(s);
    Measurement m;
    w.Measure(w.IndexOf(2), m);  // 1 is abeam (−90°), 3 behind-left (−135°)
    CHECK(m.n_neighbours == 0);
  }
}

TEST_CASE("the camera runs at its own rate", "[world]") {
  Scenario s = Base();
  s.rates.camera_hz = 20.0;  // every 5th control step at 100 Hz
  World w(s);
  Measurement m;
  int seen = 0;
  for (int k = 0; k < 10; ++k) {
    for (int i = 0; i < w.size(); ++i) {
      w.Measure(i, m);
      if (i == w.IndexOf(2) && m.n_neighbours > 0) ++seen;
    }
    w.Advance();
  }
  CHECK(seen == 2);
}

TEST_CASE("obstacles and passages are reported relative to the vehicle", "[world]") {
  World w(Base());
  Measurement m;
  w.Measure(w.IndexOf(1), m);  // at the origin facing north
  REQUIRE(m.n_obstacles == 1);
  CHECK(m.obstacles[0].p_io_b.isApprox(Vector2d(5, 5)));
  CHECK(m.obstacles[0].radius == 0.5);
  REQUIRE(m.passage.valid);
  CHECK(m.passage.to_entrance == Approx(20.0));
  CHECK(m.passage.width == 8.0);
  CHECK(m.passage.length == Approx(10.0));
}

TEST_CASE("commands are saturated, held, and a non-finite one is no thrust", "[world]") {
  Scenario s = Base();
  s.disturbance.paper_eq33 = false;
  World w(s);
  CHECK(w.SetCommand(0, Vector3d(1000, -1000, 0.5)));
  CHECK(w.truth()[0].tau_applied.isApprox(Vector3d(40, -20, 0.5)));
  CHECK_FALSE(w.SetCommand(1, Vector3d(std::nan(""), 0, 0)));
  CHECK(w.truth()[1].tau_applied.isZero());
  for (int k = 0; k < 100; ++k) w.Advance();  // 1 s, command held
  CHECK(w.truth()[0].state.nu[0] > 0.5);
  CHECK(w.truth()[1].state.nu.isZero());
  CHECK(w.time() == Approx(1.0));
}

TEST_CASE("acoustic messages reach the others once", "[world]") {
  World w(Base());
  w.SendAcoustic(0, AcousticMessage{1, 0.0, 0.6});
  Measurement m;
  w.Measure(0, m);
  CHECK(m.n_acoustic == 0);  // not to the sender
  w.Measure(1, m);
  CHECK(m.n_acoustic == 0);  // still in the water: 10 m at 1500 m/s is 6.7 ms
  w.Advance();
  w.Measure(0, m);
  CHECK(m.n_acoustic == 0);
  w.Measure(1, m);
  REQUIRE(m.n_acoustic == 1);
  CHECK(m.acoustic[0].formation_scale == 0.6);
  w.Advance();
  w.Measure(1, m);
  CHECK(m.n_acoustic == 0);  // delivered once
}

TEST_CASE("InsidePassage follows the walls", "[world]") {
  const PassageSpec p{Vector2d(0, 0), Vector2d(10, 0), 8.0, 2.0};
  CHECK(InsidePassage(p, Vector2d(5, 3.9)));
  CHECK_FALSE(InsidePassage(p, Vector2d(5, 4.1)));
  CHECK_FALSE(InsidePassage(p, Vector2d(-0.1, 0)));
  CHECK_FALSE(InsidePassage(p, Vector2d(10.1, 0)));
}

namespace {

Scenario WithChannel(const std::string& channel_yaml) {
  return ParseScenario(R"(
name: channel-test
duration_s: 10
rates: {control_hz: 100, camera_hz: 20}
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], offset: [0, 0]}
  - {id: 2, initial: [0, 10, 0], offset: [0, 10], initial_nu: [0.5, 0, 0.1]}
graph:
  reference: [1]
  senses: {2: [1]}
reference: {waypoints: [[0, 0], [50, 0]], speed_mps: 0.2}
disturbance: {paper_eq33: false}
)" + channel_yaml,
                       "channel-test.yaml");
}

}  // namespace

TEST_CASE("camera delay: an image arrives late, stamped with the time it was taken",
          "[world][channel]") {
  World w(WithChannel("channel: {camera: {delay_s: 0.12}}\n"));
  Measurement m;
  std::vector<std::pair<double, double>> arrivals;  // (arrival time, stamp)
  for (int k = 0; k < 100; ++k) {
    w.Measure(0, m);
    w.Measure(1, m);
    for (int n = 0; n < m.n_neighbours; ++n) arrivals.emplace_back(m.t_s, m.neighbours[n].stamp_s);
    w.Advance();
  }
  REQUIRE(arrivals.size() ==
          18);  // images at 0, 0.05, ..., 0.85 s; those after 0.87 s still on their way
  for (const auto& [at, stamp] : arrivals) {
    CHECK(at - stamp == Approx(0.12).margin(1e-9));  // 120 ms is exactly 12 steps
  }
}

TEST_CASE("own-state delay: the drone gets its heading and velocity of delay_s ago",
          "[world][channel]") {
  World fresh(WithChannel("")), late(WithChannel("channel: {own_state: {delay_s: 0.05}}\n"));
  Measurement a, b;
  std::vector<double> psi_fresh;
  for (int k = 0; k < 60; ++k) {
    fresh.Measure(1, a);
    late.Measure(1, b);
    psi_fresh.push_back(a.psi);
    if (k >= 5) {
      CHECK(b.psi == psi_fresh[k - 5]);
      CHECK(b.t_s == a.t_s);
    } else {
      CHECK(b.psi == psi_fresh[0]);  // before the first sample arrives: the initial state
    }
    fresh.Advance();
    late.Advance();
  }
  CHECK(psi_fresh.back() != psi_fresh.front());  // it turns (r = 0.1), so the check means something
}

TEST_CASE("camera loss: seeded, reproducible, at the configured rate", "[world][channel]") {
  auto received = [](std::uint64_t seed) {
    Scenario s = WithChannel("channel: {camera: {loss: 0.3, burst_length: 3}}\n");
    s.seed = seed;
    World w(s);
    Measurement m;
    std::vector<double> stamps;
    for (int k = 0; k < 4000; ++k) {
      for (int i = 0; i < 2; ++i) {
        w.Measure(i, m);
        for (int n = 0; n < m.n_neighbours; ++n) stamps.push_back(m.neighbours[n].stamp_s);
      }
      w.Advance();
    }
    const auto stats = w.channel_stats().camera;
    // 40 s at 20 Hz, each drone seeing the other (the leader senses nobody,
    // but its camera sees drone 2 all the same).
    CHECK(stats.offered == 1600);
    CHECK(stats.delivered + stats.lost == stats.offered);
    CHECK(stats.delivered == stamps.size());
    return stamps;
  };
  const auto a = received(5), b = received(5), c = received(6);
  CHECK(a == b);
  CHECK(a != c);
  // 1600 images, 30 % lost in bursts of 3: about 1120 arrive; a loose band
  // (the exact statistics are tested in channel_test).
  CHECK(a.size() > 960);
  CHECK(a.size() < 1280);
}

namespace {

// Ids out of index order, so "ascending" differs from the order of the list.
Scenario Faults(const std::string& faults_yaml) {
  return ParseScenario(R"(
name: faults-test
duration_s: 10
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], offset: [0, 0]}
  - {id: 7, initial: [0, 10, 0.3], offset: [0, 10]}
  - {id: 4, initial: [-10, 0, -0.2], offset: [-10, 0]}
graph:
  reference: [1]
  senses: {7: [1, 4], 4: [1, 7]}
reference: {waypoints: [[0, 0], [50, 0]], speed_mps: 0.2}
)" + faults_yaml,
                       "faults-test.yaml");
}

/// Measures every vehicle at the current step.
std::vector<Measurement> MeasureAll(World& w) {
  std::vector<Measurement> ms(static_cast<size_t>(w.size()));
  for (int i = 0; i < w.size(); ++i) w.Measure(i, ms[static_cast<size_t>(i)]);
  return ms;
}

std::vector<int> LostIds(const Measurement& m) {
  return std::vector<int>(m.lost.begin(), m.lost.begin() + m.n_lost);
}

}  // namespace

TEST_CASE("lost vehicles: listed ascending in every measurement, and restored", "[world][faults]") {
  World w(Faults(""));
  const int i1 = w.IndexOf(1), i7 = w.IndexOf(7), i4 = w.IndexOf(4);
  REQUIRE(i7 < i4);
  CHECK(w.active_leader() == 1);
  for (const Measurement& m : MeasureAll(w)) CHECK(m.n_lost == 0);

  w.SetLost(i7, true);
  w.SetLost(i4, true);
  CHECK(w.lost(i7));
  CHECK(w.lost(i4));
  CHECK_FALSE(w.lost(i1));
  CHECK(w.active_leader() == 1);  // the leader is still there
  w.Advance();
  for (const Measurement& m : MeasureAll(w)) CHECK(LostIds(m) == std::vector<int>{4, 7});
  w.SetLost(i7, true);  // twice: no duplicate
  CHECK(LostIds(MeasureAll(w)[static_cast<size_t>(i1)]) == std::vector<int>{4, 7});

  w.SetLost(i7, false);
  CHECK_FALSE(w.lost(i7));
  w.Advance();
  for (const Measurement& m : MeasureAll(w)) CHECK(LostIds(m) == std::vector<int>{4});
  w.SetLost(i4, false);
  w.Advance();
  for (const Measurement& m : MeasureAll(w)) CHECK(m.n_lost == 0);
}

TEST_CASE("the leader lost: its first live successor gets the fix and the reference",
          "[world][faults]") {
  World w(Faults("faults: {leader_successors: [4, 7]}\n"));
  const int i1 = w.IndexOf(1), i7 = w.IndexOf(7), i4 = w.IndexOf(4);
  for (int k = 0; k < 50; ++k) w.Advance();  // t = 0.5 s: the reference has moved on

  auto ms = MeasureAll(w);
  CHECK(ms[i1].has_fix);
  CHECK_FALSE(ms[i4].has_fix);
  CHECK_FALSE(ms[i4].has_reference);
  CHECK_FALSE(ms[i7].has_fix);

  w.SetLost(i1, true);
  CHECK(w.active_leader() == 4);
  w.Advance();
  ms = MeasureAll(w);
  const double t = w.time();
  CHECK_FALSE(ms[i1].has_fix);  // the old leader's process is gone
  CHECK_FALSE(ms[i1].has_reference);
  REQUIRE(ms[i4].has_fix);
  REQUIRE(ms[i4].has_reference);
  CHECK(ms[i4].eta == w.truth()[i4].state.eta);
  CHECK(ms[i4].reference.p_n.isApprox(w.reference().At(t).p_n));
  CHECK(ms[i4].reference.p_n.isApprox(Vector2d(0.2 * t, 0.0)));
  CHECK(ms[i4].reference.v_n.isApprox(Vector2d(0.2, 0.0)));
  CHECK(LostIds(ms[i4]) == std::vector<int>{1});
  CHECK_FALSE(ms[i7].has_fix);  // the second successor waits its turn
  CHECK_FALSE(ms[i7].has_reference);

  w.SetLost(i4, true);  // and the first successor too
  CHECK(w.active_leader() == 7);
  w.Advance();
  ms = MeasureAll(w);
  CHECK_FALSE(ms[i1].has_fix);
  CHECK_FALSE(ms[i4].has_fix);
  CHECK(ms[i7].has_fix);
  CHECK(ms[i7].has_reference);
  CHECK(ms[i7].eta == w.truth()[i7].state.eta);
  CHECK(LostIds(ms[i7]) == std::vector<int>{1, 4});

  w.SetLost(i1, false);  // the leader back: it leads again
  CHECK(w.active_leader() == 1);
  w.Advance();
  ms = MeasureAll(w);
  CHECK(ms[i1].has_fix);
  CHECK(ms[i1].has_reference);
  CHECK_FALSE(ms[i7].has_fix);
  CHECK_FALSE(ms[i7].has_reference);
  CHECK(LostIds(ms[i1]) == std::vector<int>{4});
}

TEST_CASE("the leader lost without a successor: nobody has the reference", "[world][faults]") {
  World w(Faults(""));
  w.SetLost(w.IndexOf(1), true);
  CHECK(w.active_leader() == 0);
  for (const Measurement& m : MeasureAll(w)) {
    CHECK_FALSE(m.has_fix);
    CHECK_FALSE(m.has_reference);
    CHECK(LostIds(m) == std::vector<int>{1});
  }
  w.SetLost(w.IndexOf(1), false);
  CHECK(w.active_leader() == 1);
  Measurement m;
  w.Measure(w.IndexOf(1), m);
  CHECK(m.has_fix);
}

TEST_CASE("own_stamp_s: now with transparent links, the time taken when delayed",
          "[world][faults][channel]") {
  World fresh(WithChannel("")), late(WithChannel("channel: {own_state: {delay_s: 0.05}}\n"));
  Measurement a, b;
  for (int k = 0; k < 30; ++k) {
    for (int i = 0; i < fresh.size(); ++i) {
      fresh.Measure(i, a);
      late.Measure(i, b);
      INFO("step " << k << " vehicle " << i);
      CHECK(a.own_stamp_s == a.t_s);
      // 50 ms = 5 steps late; before the first sample arrives, the initial one (t = 0).
      CHECK(b.own_stamp_s == Approx(k >= 5 ? b.t_s - 0.05 : 0.0).margin(1e-9));
    }
    fresh.Advance();
    late.Advance();
  }
}

// ---- Moving obstacles, the nearest sonar contacts, the passage axis ----

namespace {

/// One vehicle heading `psi` at `p`, with the given obstacles and passages (YAML lists).
Scenario Alone(const std::string& psi, const std::string& obstacles,
               const std::string& passages = "[]", const std::string& extra = "") {
  return ParseScenario(R"(
name: sonar-test
duration_s: 10
vehicles:
  - {id: 1, leader: true, initial: [0, 0, )" +
                           psi + R"(], initial_nu: [0.4, 0.1, 0.05]}
graph: {reference: [1]}
reference: {waypoints: [[0, 0], [50, 0]], speed_mps: 0.2}
disturbance: {paper_eq33: false}
obstacles: )" + obstacles +
                           "\npassages: " + passages + "\n" + extra,
                       "sonar-test.yaml");
}

}  // namespace

TEST_CASE("a moving obstacle is reported where it has drifted, with its relative velocity",
          "[world][obstacles]") {
  const Vector2d c0(8, -3), v_o(-0.5, 0.8);
  World w(Alone("0.3", "[{center: [8, -3], radius: 0.5, velocity: [-0.5, 0.8]}]"));
  for (int k = 0; k < 30; ++k) w.Advance();  // 0.3 s, no thrust: the drone coasts and turns
  const double t = w.time();
  REQUIRE(t == Approx(0.3));
  Measurement m;
  w.Measure(0, m);
  const VehicleState& me = w.truth()[0].state;
  REQUIRE(me.nu.head<2>().norm() > 0.05);     // still moving: v_io_b is not just −v_obstacle
  REQUIRE(std::abs(me.eta[2] - 0.3) > 1e-3);  // and it has turned
  const Matrix2d rt = Rot2(me.eta[2]).transpose();
  const Vector2d p_o = c0 + t * v_o;  // (7.85, −2.76)
  REQUIRE(m.n_obstacles == 1);
  const ObstacleObservation& o = m.obstacles[0];
  CHECK(o.radius == 0.5);
  CHECK(o.p_io_b.isApprox(rt * (p_o - me.eta.head<2>()), 1e-12));
  CHECK(o.v_io_b.isApprox(rt * (v_o - Rot2(me.eta[2]) * me.nu.head<2>()), 1e-12));
  // Back in NED from the measurement alone: the drifted centre, not the initial one.
  const Vector2d p_o_seen = me.eta.head<2>() + Rot2(m.psi) * o.p_io_b;
  CHECK(p_o_seen.x() == Approx(7.85).epsilon(1e-12));
  CHECK(p_o_seen.y() == Approx(-2.76).epsilon(1e-12));
  // The obstacle's NED velocity is own velocity plus the relative one.
  const Vector2d v_o_seen = Rot2(m.psi) * (m.nu.head<2>() + o.v_io_b);
  CHECK(v_o_seen.isApprox(v_o, 1e-12));
}

TEST_CASE("a fixed obstacle is reported with v_io_b = −(own velocity)", "[world][obstacles]") {
  World w(Alone("-1.2", "[{center: [3, 4], radius: 1}]"));
  Measurement m;
  w.Measure(0, m);  // t = 0: at the origin heading −1.2 rad, ν = (0.4, 0.1, 0.05)
  REQUIRE(m.n_obstacles == 1);
  CHECK(m.obstacles[0].v_io_b.isApprox(Vector2d(-0.4, -0.1), 1e-12));
  CHECK(m.obstacles[0].p_io_b.isApprox(Rot2(-1.2).transpose() * Vector2d(3, 4), 1e-12));
}

TEST_CASE("more than 16 obstacles in sonar range: the 16 nearest surfaces are kept",
          "[world][obstacles]") {
  // 20 obstacles, centre k + 2 m away (k = 0..19) around the drone, radius
  // 0.25 (surface k + 1.75 m), except k = 19: centre 21 m, radius 10, so its
  // surface is 11 m away, nearer than those of k = 10..18. Listed farthest
  // first, so the near ones arrive when the 16 slots are full and must
  // replace the farthest contacts.
  std::string list = "\n";
  std::vector<double> surfaces;
  for (int k = 19; k >= 0; --k) {
    const double r = k == 19 ? 10.0 : 0.25, d = k + 2.0, a = 0.3 * k;
    list += "  - {center: [" + std::to_string(d * std::cos(a)) + ", " +
            std::to_string(d * std::sin(a)) + "], radius: " + std::to_string(r) + "}\n";
    surfaces.push_back(d - r);
  }
  std::sort(surfaces.begin(), surfaces.end());
  surfaces.resize(kMaxObstacles);  // k = 0..14 (1.75 … 15.75 m) and the big one (11 m)
  World w(Alone("0.7", list, "[]", "sensors: {sonar_range_m: 25}\n"));
  Measurement m;
  w.Measure(0, m);
  REQUIRE(m.n_obstacles == kMaxObstacles);
  std::vector<double> seen;
  for (int k = 0; k < m.n_obstacles; ++k)
    seen.push_back(m.obstacles[k].p_io_b.norm() - m.obstacles[k].radius);
  std::sort(seen.begin(), seen.end());
  for (int k = 0; k < kMaxObstacles; ++k) {
    INFO("contact " << k);
    CHECK(seen[k] == Approx(surfaces[k]).margin(1e-5));  // the YAML holds 6 decimals
  }
  CHECK(seen.back() == Approx(15.75).margin(1e-5));  // k = 14 is the farthest kept
  CHECK(std::any_of(m.obstacles.begin(), m.obstacles.begin() + m.n_obstacles,
                    [](const ObstacleObservation& o) { return o.radius == 10.0; }));
  // The sonar range still applies to the centre: at 14.5 m, k >= 13 are
  // gone, the big one too although its surface is 11 m away.
  World near(Alone("0.7", list, "[]", "sensors: {sonar_range_m: 14.5}\n"));
  near.Measure(0, m);
  CHECK(m.n_obstacles == 13);  // k = 0..12 (centres 2..14 m)
}

TEST_CASE("the passage observation carries the axis heading relative to own heading",
          "[world][passages]") {
  SECTION("axis north-east, the drone 0.3 rad to starboard of it") {
    const double axis = std::numbers::pi / 4, psi = axis + 0.3;
    World w(
        Alone(std::to_string(psi), "[]", "[{start: [5, 5], end: [15, 15], width: 8, delta: 2}]"));
    Measurement m;
    w.Measure(0, m);
    REQUIRE(m.passage.valid);
    // std::to_string keeps 6 decimals of ψ.
    CHECK(m.passage.axis_psi == Approx(-0.3).margin(1e-6));
    CHECK(m.passage.to_entrance == Approx(std::sqrt(50.0)));
    CHECK(m.passage.length == Approx(std::sqrt(200.0)));
    CHECK(WrapAngle(m.psi + m.passage.axis_psi) == Approx(axis).margin(1e-6));
  }
  SECTION("across ±π: axis heading 3.0 rad, the drone heading −3.0 rad") {
    // axis − own = 6.0 rad, wrapped: 6 − 2π = −0.2832 rad.
    const Vector2d a(std::cos(3.0), std::sin(3.0));
    const Vector2d start = 5.0 * a, end = 15.0 * a;
    World w(Alone("-3.0", "[]",
                  "[{start: [" + std::to_string(start.x()) + ", " + std::to_string(start.y()) +
                      "], end: [" + std::to_string(end.x()) + ", " + std::to_string(end.y()) +
                      "], width: 8, delta: 2}]"));
    Measurement m;
    w.Measure(0, m);
    REQUIRE(m.passage.valid);
    CHECK(m.passage.axis_psi == Approx(6.0 - 2 * std::numbers::pi).margin(1e-5));
    CHECK(m.passage.to_entrance == Approx(5.0).margin(1e-5));
  }
  SECTION("on the axis and aligned: zero") {
    World w(Alone("0", "[]", "[{start: [10, 0], end: [20, 0], width: 8, delta: 2}]"));
    Measurement m;
    w.Measure(0, m);
    REQUIRE(m.passage.valid);
    CHECK(m.passage.axis_psi == 0.0);
  }
}

// ---- 6-DOF model (bluerov2-heavy-6dof) in the loop ----

#include <limits>

namespace {

/// Three 6-DOF vehicles at 3, 4.5 and 1.5 m; the reference at 3 m dives to
/// 8 m from t = 2 s over 4 s. No eq. 33 disturbance unless `extra` says so.
Scenario Six(const std::string& extra = "") {
  return ParseScenario(R"(
name: world-6dof
duration_s: 60
model: bluerov2-heavy-6dof
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], initial_depth: 3, offset: [0, 0, 0]}
  - {id: 2, initial: [0, 10, 0], initial_depth: 4.5, offset: [0, 10, 1]}
  - {id: 3, initial: [-10, 0, 0], initial_depth: 1.5, offset: [-10, 0, -1]}
graph:
  reference: [1]
  senses: {2: [1, 3], 3: [1, 2]}
reference:
  waypoints: [[0, 0], [50, 0]]
  speed_mps: 0.2
  depth_m: 3
  depth_changes:
    - {at_s: 2, to_m: 8, duration_s: 4}
disturbance: {paper_eq33: false}
)" + extra,
                       "world-6dof");
}

/// One 6-DOF vehicle at 5 m, no disturbance.
Scenario SixAlone(const std::string& extra = "") {
  return ParseScenario(R"(
name: world-6dof-alone
duration_s: 60
model: bluerov2-heavy-6dof
vehicles:
  - {id: 1, leader: true, initial: [0, 0, 0], initial_depth: 5}
graph: {reference: [1]}
reference: {waypoints: [[0, 0], [50, 0]], depth_m: 5}
disturbance: {paper_eq33: false}
)" + extra,
                       "world-6dof-alone");
}

Vehicle6State Full(const VehicleState& s) {
  Vehicle6State x;
  x.eta << s.eta[0], s.eta[1], s.z, s.phi, s.theta, s.eta[2];
  x.nu << s.nu[0], s.nu[1], s.w, s.p, s.q, s.nu[2];
  return x;
}

}  // namespace

TEST_CASE("6-DOF: the initial depths are in the truth, level and at rest", "[world][6dof]") {
  World w(Six());
  REQUIRE(w.size() == 3);
  CHECK(w.truth()[0].state.z == 3.0);
  CHECK(w.truth()[1].state.z == 4.5);
  CHECK(w.truth()[2].state.z == 1.5);
  for (const VehicleTruth& v : w.truth()) {
    CHECK(v.state.phi == 0.0);
    CHECK(v.state.theta == 0.0);
    CHECK(v.state.w == 0.0);
    CHECK(DepthRate(v.state) == 0.0);
  }
  Measurement m;
  w.Measure(0, m);
  CHECK(m.depth == 3.0);
  CHECK(m.depth_rate == 0.0);
}

TEST_CASE("6-DOF: depth, depth rate and neighbours' dz in the measurement are the truth's",
          "[world][6dof]") {
  World w(Six());
  // Surge, sway and heave of different sizes so roll, pitch and all of u, v, w
  // enter the depth rate.
  REQUIRE(w.SetCommand(0, Vector3d(20, 5, 1), 15.0));
  REQUIRE(w.SetCommand(1, Vector3d(-10, 8, 0), -12.0));
  REQUIRE(w.SetCommand(2, Vector3d(30, -6, -1), 4.0));
  for (int k = 0; k < 150; ++k) w.Advance();  // 1.5 s; a camera step (every 5)
  REQUIRE(w.IsCameraStep());
  std::vector<Measurement> ms(3);
  for (int i = 0; i < 3; ++i) w.Measure(i, ms[static_cast<size_t>(i)]);
  for (int i = 0; i < 3; ++i) {
    INFO("vehicle index " << i);
    const VehicleState& me = w.truth()[static_cast<size_t>(i)].state;
    CHECK(ms[static_cast<size_t>(i)].depth == me.z);
    CHECK(ms[static_cast<size_t>(i)].depth_rate == DepthRate(me));
    // DepthRate is row 3 of J(η)·ν.
    const Vehicle6State x = Full(me);
    CHECK(DepthRate(me) == Approx((JacobianEta(x.eta) * x.nu)[2]).margin(1e-12));
    CHECK(std::abs(DepthRate(me)) > 1e-3);  // really moving vertically
  }
  CHECK(std::abs(w.truth()[0].state.theta) > 1e-6);  // and tilted a little: sθ·u matters
  const Measurement& m2 = ms[1];                     // drone 2 senses 1 and 3
  REQUIRE(m2.n_neighbours == 2);
  const VehicleState& s2 = w.truth()[1].state;
  for (int k = 0; k < m2.n_neighbours; ++k) {
    const NeighbourObservation& o = m2.neighbours[k];
    const VehicleState& sj = w.truth()[static_cast<size_t>(w.IndexOf(o.id))].state;
    INFO("neighbour " << o.id);
    CHECK(o.dz == sj.z - s2.z);
    CHECK(o.dz_rate == DepthRate(sj) - DepthRate(s2));
  }
}

TEST_CASE("6-DOF: neighbour dz at t = 0 is z_j − z_i", "[world][6dof]") {
  World w(Six());
  Measurement m;
  w.Measure(w.IndexOf(2), m);  // at 4.5 m; 1 at 3 m, 3 at 1.5 m
  REQUIRE(m.n_neighbours == 2);
  CHECK(m.neighbours[0].id == 1);
  CHECK(m.neighbours[0].dz == -1.5);
  CHECK(m.neighbours[1].id == 3);
  CHECK(m.neighbours[1].dz == -3.0);
  CHECK(m.neighbours[0].dz_rate == 0.0);
}

TEST_CASE("6-DOF: the leader's reference depth follows reference.depth", "[world][6dof]") {
  const Scenario s = Six();
  World w(s);
  Measurement m;
  w.Measure(0, m);
  REQUIRE(m.has_reference);
  CHECK(m.reference.z == 3.0);
  CHECK(m.reference.z_rate == 0.0);
  for (int i = 1; i < 3; ++i) {
    w.Measure(i, m);
    CHECK_FALSE(m.has_reference);
  }
  // t = 3 s: a quarter into the change; t = 4 s: halfway (3 + 0.5·5 = 5.5 m,
  // ż = 30·τ²(1−τ)²·5/4 = 2.34375 m/s); after 6 s: 8 m, at rest.
  for (int step = 1; step <= 700; ++step) {
    w.Advance();
    if (step != 300 && step != 400 && step != 700) continue;
    for (int i = 0; i < 3; ++i) w.Measure(i, m);  // index order; the leader's again below
    w.Measure(0, m);
    double z = 0, zr = 0;
    s.reference.depth.At(w.time(), z, zr);
    INFO("t = " << w.time());
    CHECK(m.reference.z == z);
    CHECK(m.reference.z_rate == zr);
    if (step == 300) {
      CHECK(m.reference.z > 3.0);
      CHECK(m.reference.z < 5.5);
    }
    if (step == 400) {
      CHECK(m.reference.z == Approx(5.5));
      CHECK(m.reference.z_rate == Approx(2.34375));
    }
    if (step == 700) {
      CHECK(m.reference.z == 8.0);
      CHECK(m.reference.z_rate == 0.0);
    }
  }
}

TEST_CASE("6-DOF: with no thrust the vehicle sinks slowly (W > B) and stays level",
          "[world][6dof]") {
  World w(SixAlone());
  const Bluerov2Params& p = w.scenario().vehicle6;
  const double net = p.weight - p.buoyancy;  // 132.57 − 131.588 = 0.982 N
  REQUIRE(net == Approx(0.982).margin(1e-9));
  // Terminal heave speed: Z_w·w + Z_w|w|·w² = W − B.
  const double a = p.quadratic_damping[2], b = p.linear_damping[2];
  const double w_end = (-b + std::sqrt(b * b + 4 * a * net)) / (2 * a);  // ≈ 0.0259 m/s
  REQUIRE(w_end == Approx(0.0259).margin(1e-4));
  double prev_z = 5.0;
  for (int k = 1; k <= 1000; ++k) {  // 10 s
    w.Advance();
    const VehicleState& st = w.truth()[0].state;
    REQUIRE(st.z > prev_z);  // monotonically deeper
    prev_z = st.z;
  }
  const VehicleState& st = w.truth()[0].state;
  Measurement m;
  w.Measure(0, m);
  CHECK(m.depth_rate > 0.0);
  CHECK(m.depth_rate == Approx(w_end).epsilon(0.02));  // settled (time constant ≈ 1 s)
  CHECK(st.w == Approx(w_end).epsilon(0.02));
  CHECK(st.z - 5.0 > 0.2);  // about 10 s × 0.026 m/s less the start-up
  CHECK(st.z - 5.0 < 0.26);
  CHECK(std::abs(st.phi) < 1e-9);
  CHECK(std::abs(st.theta) < 1e-9);
  CHECK(st.eta.head<2>().norm() < 1e-9);  // straight down
  CHECK(w.truth()[0].tau_applied_z == 0.0);
}

TEST_CASE("6-DOF: a big surge request is allocated to the thrusters, not applied as asked",
          "[world][6dof]") {
  World w(SixAlone());
  const ThrusterAllocation alloc(w.scenario().vehicle6);
  REQUIRE(alloc.Capacity()[0] == Approx(4.0 * 40.2 / std::sqrt(2.0)).epsilon(1e-3));  // ≈ 113.7 N
  REQUIRE(w.SetCommand(0, Vector3d(500, 0, 0), 0.0));
  const VehicleTruth& v = w.truth()[0];
  CHECK(v.tau_cmd == Vector3d(500, 0, 0));  // the command is held as given ...
  Vector6d wanted;
  wanted << 500, 0, 0, 0, 0, 0;
  const Vector6d delivered = alloc.Applied(alloc.Allocate(wanted));
  CHECK(v.tau_applied[0] == Approx(delivered[0]));  // ... what acts is what the thrusters give
  CHECK(v.tau_applied[0] <= alloc.Capacity()[0] + 1e-9);
  CHECK(v.tau_applied[0] == Approx(113.7).margin(0.1));
  CHECK(v.tau_applied[1] == Approx(0.0).margin(1e-9));
  CHECK(v.tau_applied[2] == Approx(0.0).margin(1e-9));
  CHECK(v.tau_applied_z == Approx(0.0).margin(1e-9));
  CHECK(v.tau6_applied[3] == Approx(0.0).margin(1e-9));
  CHECK(v.tau6_applied[4] == Approx(0.0).margin(1e-9));
  // Within capacity the request is delivered in full.
  REQUIRE(w.SetCommand(0, Vector3d(50, -10, 2), 20.0));
  CHECK(v.tau_applied.isApprox(Vector3d(50, -10, 2), 1e-9));
  CHECK(v.tau_applied_z == Approx(20.0));
  // One step with the autopilot on and the vehicle level: still the allocation's numbers.
  REQUIRE(w.SetCommand(0, Vector3d(500, 0, 0), 0.0));
  w.Advance();
  CHECK(v.tau_applied[0] <= alloc.Capacity()[0] + 1e-6);
  CHECK(v.tau_applied[0] > 100.0);
  CHECK(v.state.nu[0] > 0.0);
}

TEST_CASE("6-DOF: heave command sign: tau_z > 0 goes deeper, < 0 rises (NED z down)",
          "[world][6dof]") {
  World idle(SixAlone()), down(SixAlone()), up(SixAlone());
  REQUIRE(down.SetCommand(0, Vector3d::Zero(), 20.0));
  REQUIRE(up.SetCommand(0, Vector3d::Zero(), -20.0));
  CHECK(down.truth()[0].tau_applied_z == Approx(20.0));
  CHECK(up.truth()[0].tau_applied_z == Approx(-20.0));
  for (int k = 0; k < 300; ++k) {  // 3 s
    idle.Advance();
    down.Advance();
    up.Advance();
  }
  const double z_idle = idle.truth()[0].state.z, z_down = down.truth()[0].state.z,
               z_up = up.truth()[0].state.z;
  CHECK(z_down > z_idle + 0.3);
  CHECK(z_up < 5.0 - 0.3);
  Measurement m;
  down.Measure(0, m);
  CHECK(m.depth == z_down);
  CHECK(m.depth_rate > 0.1);
  up.Measure(0, m);
  CHECK(m.depth_rate < -0.1);
  // Steady heave speed of 20 N: 33·w + 190·w² = 20 ± 0.98 → about 0.25 m/s.
  CHECK(down.truth()[0].state.w == Approx(0.2537).margin(0.01));
  CHECK(up.truth()[0].state.w == Approx(-0.2464).margin(0.01));
}

TEST_CASE("6-DOF: surge with heave pitches a passive vehicle, the autopilot keeps it level",
          "[world][6dof]") {
  World passive(SixAlone("attitude: {hold_level: false}\n"));
  World held(SixAlone());
  REQUIRE(passive.SetCommand(0, Vector3d(20, 0, 0), 10.0));
  REQUIRE(held.SetCommand(0, Vector3d(20, 0, 0), 10.0));
  double max_held = 0.0;
  for (int k = 0; k < 2000; ++k) {  // 20 s
    passive.Advance();
    held.Advance();
    max_held = std::max(
        {max_held, std::abs(held.truth()[0].state.theta), std::abs(held.truth()[0].state.phi)});
  }
  const VehicleState& sp = passive.truth()[0].state;
  const VehicleState& sh = held.truth()[0].state;
  INFO("passive theta " << sp.theta << ", held max " << max_held);
  CHECK(std::abs(sp.theta) > 0.2);  // the Munk moment, about 0.49 rad
  CHECK(max_held < 0.02);
  CHECK(std::abs(sh.theta) < 0.02);
  // The passive vehicle's command had no roll or pitch moment: the tilt is hydrodynamic.
  CHECK(passive.truth()[0].tau6_applied[4] == Approx(0.0).margin(1e-9));
  // Level, both make headway and the held one goes deeper (its heave force points down).
  CHECK(sh.eta[0] > 5.0);
  CHECK(sh.z > 5.0 + 1.0);
}

TEST_CASE("6-DOF: a non-finite tau_z is no thrust and SetCommand returns false", "[world][6dof]") {
  World w(SixAlone());
  REQUIRE(w.SetCommand(0, Vector3d(30, 5, 1), 10.0));
  const VehicleTruth& v = w.truth()[0];
  REQUIRE(v.tau_applied_z == Approx(10.0));
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    INFO("tau_z = " << bad);
    REQUIRE(w.SetCommand(0, Vector3d(30, 5, 1), 10.0));
    CHECK_FALSE(w.SetCommand(0, Vector3d(30, 5, 1), bad));
    CHECK(v.tau_cmd == Vector3d::Zero());
    CHECK(v.tau_cmd_z == 0.0);
    CHECK(v.tau_applied == Vector3d::Zero());
    CHECK(v.tau_applied_z == 0.0);
    CHECK(v.tau6_applied == Vector6d::Zero());
  }
  // A non-finite surge with a finite tau_z: also nothing, heave included.
  CHECK_FALSE(w.SetCommand(0, Vector3d(std::nan(""), 0, 0), 10.0));
  CHECK(v.tau_cmd_z == 0.0);
  CHECK(v.tau_applied_z == 0.0);
  // Held at zero thrust, the vehicle only sinks.
  for (int k = 0; k < 100; ++k) w.Advance();
  CHECK(v.state.eta.head<2>().norm() < 1e-9);
  CHECK(v.state.w > 0.0);
  CHECK(v.state.w < 0.03);
}

TEST_CASE("3-DOF model: tau_z is ignored, the vehicle stays at the surface", "[world][6dof]") {
  World w(Base());
  REQUIRE_FALSE(w.scenario().six_dof());
  REQUIRE(w.SetCommand(0, Vector3d(5, 0, 0), 30.0));
  const VehicleTruth& v = w.truth()[0];
  CHECK(v.tau_applied == Vector3d(5, 0, 0));
  CHECK(v.tau_applied_z == 0.0);
  for (int k = 0; k < 200; ++k) w.Advance();
  CHECK(v.state.z == 0.0);
  CHECK(v.state.w == 0.0);
  CHECK(v.state.phi == 0.0);
  CHECK(v.state.theta == 0.0);
  CHECK(v.state.eta[0] > 0.0);
  Measurement m;
  w.Measure(0, m);
  CHECK(m.depth == 0.0);
  CHECK(m.depth_rate == 0.0);
  CHECK(m.reference.z == 0.0);
  w.Measure(1, m);
  REQUIRE(m.n_neighbours > 0);
  CHECK(m.neighbours[0].dz == 0.0);
}
