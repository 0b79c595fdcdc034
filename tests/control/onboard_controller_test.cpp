// SPDX-License-Identifier: Apache-2.0
// Tests of the on-board logic (common/control/onboard_controller.hpp): holding
// and dropping neighbour observations, rejecting non-finite ones, the leader's
// acoustic broadcasts and passage scale, the follower's rate-limited adoption
// of the leader's scale, configuration validation, and the faults: stale own
// state, lost neighbours, leader succession, holding station and the reference.

#include "control/onboard_controller.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/leadership.hpp"

namespace shoal {
namespace {

using Catch::Matchers::Contains;
constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDt = 0.01;

// The paper's three drones: 1 leads, 2 and 3 follow.
const Vector2d kDelta1(8.660254, 0), kDelta2(0, 5), kDelta3(0, -5);

OnboardConfig BaseConfig(int id) {
  OnboardConfig c;
  c.id = id;
  c.leader_id = 1;
  c.formation = {{1, kDelta1}, {2, kDelta2}, {3, kDelta3}};
  c.control_period_s = kDt;
  c.acoustic_period_s = 0.5;
  c.max_observation_age_s = 1.0;
  return c;
}

OnboardConfig FollowerConfig() {
  OnboardConfig c = BaseConfig(2);
  c.senses = {1};
  return c;
}

OnboardConfig LeaderConfig() {
  OnboardConfig c = BaseConfig(1);
  c.leader = true;
  c.senses_reference = true;
  c.waypoints = {Vector2d(0, 6), Vector2d(0, 12), Vector2d(30, 12), Vector2d(30, 6)};
  c.speed_mps = 0.2;
  c.corner_radius_m = 2.0;
  return c;
}

/// A measurement at step k with own heading north and zero velocity.
Measurement At(int k) {
  Measurement m;
  m.step = static_cast<std::uint64_t>(k);
  m.t_s = k * kDt;
  m.own_stamp_s = m.t_s;  // fresh own-state sensors
  return m;
}

/// Drone 1 seen by drone 2 exactly at its relative slot δ_1 − δ_2 (heading north).
NeighbourObservation LeaderInSlot(double stamp) {
  NeighbourObservation o;
  o.id = 1;
  o.p_ij_b = kDelta1 - kDelta2;
  o.stamp_s = stamp;
  return o;
}

/// A leader measurement on the reference start, in its slot.
Measurement LeaderAt(int k) {
  Measurement m = At(k);
  m.has_fix = true;
  m.psi = kPi / 2;
  m.eta = Vector3d(0.0, 6.0, kPi / 2);
  m.eta.head<2>() += kDelta1;
  return m;
}

TEST_CASE("Follower holds a neighbour observation until max_observation_age_s", "[onboard]") {
  OnboardController ctrl(FollowerConfig());
  OnboardOutput out;
  for (int k = 0; k <= 150; ++k) {
    Measurement m = At(k);
    if (k == 0) {
      m.n_neighbours = 1;
      m.neighbours[0] = LeaderInSlot(0.0);
    }
    ctrl.Step(m, out);
    INFO("t " << m.t_s);
    REQUIRE(out.tau.allFinite());
    if (m.t_s <= 0.99) {
      REQUIRE(out.neighbours_used == 1);
      REQUIRE(out.oldest_observation_age_s == Approx(m.t_s).margin(1e-12));
      REQUIRE((out.mode & kModeNoNeighbour) == 0);
      // Still in the slot, predicted at constant (zero) velocity: no force.
      REQUIRE(out.terms.e.norm() < 1e-9);
      REQUIRE(out.tau.norm() < 1e-9);
    } else if (m.t_s >= 1.02) {
      REQUIRE(out.neighbours_used == 0);
      REQUIRE((out.mode & kModeNoNeighbour) != 0);
      REQUIRE(out.tau.norm() == 0.0);
    }
  }
}

TEST_CASE("Follower predicts a held observation at constant velocity", "[onboard]") {
  OnboardController ctrl(FollowerConfig());
  OnboardOutput out;
  Measurement m = At(0);
  m.n_neighbours = 1;
  m.neighbours[0] = LeaderInSlot(0.0);
  m.neighbours[0].v_ij_b = Vector2d(0.2, 0.0);  // the leader moves north at 0.2 m/s
  ctrl.Step(m, out);
  for (int k = 1; k <= 50; ++k) ctrl.Step(At(k), out);
  // After 0.5 s it is predicted 0.1 m further north: e_x = −0.1, e_u = −0.2.
  CHECK(out.neighbours_used == 1);
  CHECK(out.terms.e[0] == Approx(-0.1).epsilon(1e-9));
  CHECK(out.terms.e[1] == Approx(0.0).margin(1e-12));
  CHECK(out.terms.e[3] == Approx(-0.2).epsilon(1e-12));
}

TEST_CASE("Follower ignores non-finite and future observations", "[onboard][bad-input]") {
  SECTION("a NaN observation never replaces a good track") {
    OnboardController with_nan(FollowerConfig()), clean(FollowerConfig());
    OnboardOutput a, b;
    for (int k = 0; k < 30; ++k) {
      Measurement m = At(k);
      if (k == 0) {
        m.n_neighbours = 1;
        m.neighbours[0] = LeaderInSlot(0.0);
        m.neighbours[0].p_ij_b += Vector2d(1.0, -0.5);  // 1 m error: a non-zero force
      }
      clean.Step(m, b);
      if (k > 0) {
        m.n_neighbours = 1;
        m.neighbours[0] = LeaderInSlot(m.t_s);
        if (k % 3 == 0) m.neighbours[0].p_ij_b[0] = kNaN;
        if (k % 3 == 1) m.neighbours[0].psi_ij = kNaN;
        if (k % 3 == 2) m.neighbours[0].v_ij_b[1] = std::numeric_limits<double>::infinity();
      }
      with_nan.Step(m, a);
      INFO("step " << k);
      REQUIRE(a.tau.allFinite());
      REQUIRE(a.neighbours_used == 1);
      REQUIRE(a.tau == b.tau);
      REQUIRE((a.mode & kModeInvalidInput) == 0);
    }
    CHECK(a.tau.norm() > 0.1);
  }
  SECTION("a NaN first observation leaves the follower without neighbours") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    m.neighbours[0].stamp_s = kNaN;
    ctrl.Step(m, out);
    CHECK(out.neighbours_used == 0);
    CHECK((out.mode & kModeNoNeighbour) != 0);
    CHECK(out.tau.allFinite());
  }
  SECTION("an observation stamped in the future is ignored") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    Measurement m = At(10);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.5);
    ctrl.Step(m, out);
    CHECK(out.neighbours_used == 0);
  }
  SECTION("an observation of a vehicle it does not sense is ignored") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    m.neighbours[0].id = 3;
    ctrl.Step(m, out);
    CHECK(out.neighbours_used == 0);
  }
  SECTION("non-finite own state: invalid input, zero thrust") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    ctrl.Step(m, out);
    Measurement bad = At(1);
    bad.psi = kNaN;
    ctrl.Step(bad, out);
    CHECK((out.mode & kModeInvalidInput) != 0);
    CHECK(out.tau == Vector3d::Zero());
  }
}

TEST_CASE("Leader broadcasts the formation scale at the acoustic period", "[onboard][leader]") {
  OnboardController ctrl(LeaderConfig());
  OnboardOutput out;
  int sent = 0;
  double last = -1.0;
  for (int k = 0; k <= 200; ++k) {  // 2 s
    const Measurement m = LeaderAt(k);
    ctrl.Step(m, out);
    REQUIRE(out.tau.allFinite());
    if (out.send_acoustic) {
      ++sent;
      CHECK(out.acoustic.from == 1);
      CHECK(out.acoustic.sent_s == m.t_s);
      CHECK(out.acoustic.formation_scale == 1.0);
      if (last >= 0.0) CHECK(m.t_s - last == Approx(0.5).margin(1e-9));
      last = m.t_s;
    }
  }
  CHECK(sent == 5);  // t = 0, 0.5, 1, 1.5, 2
  CHECK(out.formation_scale == 1.0);
  CHECK((out.mode & kModeShrunk) == 0);
}

TEST_CASE("Leader shrinks the formation ahead of a passage (eq. 30)", "[onboard][leader]") {
  const OnboardConfig cfg = LeaderConfig();
  const double rate = cfg.formation_params.scale_rate;
  OnboardController ctrl(cfg);
  OnboardOutput out;
  for (int k = 0; k <= 100; ++k) {
    Measurement m = LeaderAt(k);
    m.passage.valid = true;
    m.passage.width = 8.0;
    m.passage.delta = 2.0;
    m.passage.to_entrance = 0.5 * cfg.formation_params.passage_lookahead;  // within look-ahead
    m.passage.length = 20.0;
    ctrl.Step(m, out);
    if (out.send_acoustic) CHECK(out.acoustic.formation_scale == Approx(0.6).epsilon(1e-7));
    // Its own scale follows at the rate limit.
    REQUIRE(out.formation_scale == Approx(1.0 - rate * kDt * (k + 1)).epsilon(1e-12));
    REQUIRE((out.mode & kModeShrunk) != 0);
  }
}

TEST_CASE("Leader plans a detour when the sonar sees the obstacle", "[onboard][leader]") {
  OnboardController ctrl(LeaderConfig());
  OnboardOutput out;
  Measurement m = LeaderAt(0);
  // Obstacle at (15, 9) NED; heading east the body frame is (x east, y south).
  const Vector2d rel_n = Vector2d(15, 9) - m.eta.head<2>();
  m.n_obstacles = 1;
  m.obstacles[0].p_io_b = Rot2(m.psi).transpose() * rel_n;
  m.obstacles[0].radius = 0.25;
  REQUIRE(rel_n.norm() < ObstacleAvoidanceParams{}.r_in);
  ctrl.Step(m, out);
  CHECK(out.detour_active);
  CHECK((out.mode & kModeDetour) != 0);
  CHECK(ctrl.detour().active);
  CHECK((ctrl.detour().obstacle - Vector2d(15, 9)).norm() < 1e-9);
  CHECK(out.tau.allFinite());
}

TEST_CASE("Follower adopts the leader's formation scale gradually", "[onboard]") {
  const double rate = FollowerConfig().formation_params.scale_rate;  // per second
  SECTION("from the leader: rate-limited to the target, never beyond") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    // Enough steps to reach 0.6 at the configured rate, and some more.
    const int steps = static_cast<int>(std::ceil(0.4 / (rate * kDt))) + 100;
    for (int k = 0; k < steps; ++k) {
      Measurement m = At(k);
      m.n_neighbours = 1;
      m.neighbours[0] = LeaderInSlot(m.t_s);
      if (k == 0) {  // one message only: the target is held until the next
        m.n_acoustic = 1;
        m.acoustic[0] = AcousticMessage{1, 0.0, 0.6};
      }
      ctrl.Step(m, out);
      const double expected = std::max(0.6, 1.0 - rate * kDt * (k + 1));
      REQUIRE(out.formation_scale == Approx(expected).margin(1e-12));
      REQUIRE((out.mode & kModeShrunk) != 0);
    }
    CHECK(out.formation_scale == Approx(0.6).margin(1e-12));
    // The slots shrink with the scale: the leader seen at its nominal relative
    // slot is now 0.4·(δ_1 − δ_2) too far away, e = −0.4·(δ_1 − δ_2).
    CHECK(out.terms.e[0] == Approx(-0.4 * 8.660254).epsilon(1e-9));
    CHECK(out.terms.e[1] == Approx(-0.4 * -5.0).epsilon(1e-9));
  }
  SECTION("from a vehicle that is not the leader: ignored") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    for (int k = 0; k < 100; ++k) {
      Measurement m = At(k);
      m.n_acoustic = 1;
      m.acoustic[0] = AcousticMessage{3, m.t_s, 0.5};
      ctrl.Step(m, out);
      REQUIRE(out.formation_scale == 1.0);
    }
  }
  SECTION("a non-finite or non-positive scale is ignored") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    for (int k = 0; k < 100; ++k) {
      Measurement m = At(k);
      m.n_acoustic = 2;
      m.acoustic[0] = AcousticMessage{1, m.t_s, kNaN};
      m.acoustic[1] = AcousticMessage{1, m.t_s, -0.5};
      ctrl.Step(m, out);
      REQUIRE(out.formation_scale == 1.0);
    }
  }
}

TEST_CASE("OnboardController::Reset restores the start state", "[onboard]") {
  OnboardController ctrl(FollowerConfig());
  OnboardOutput out;
  for (int k = 0; k < 200; ++k) {
    Measurement m = At(k);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(m.t_s);
    m.neighbours[0].p_ij_b += Vector2d(2, 1);
    m.n_acoustic = 1;
    m.acoustic[0] = AcousticMessage{1, m.t_s, 0.6};
    ctrl.Step(m, out);
  }
  REQUIRE(ctrl.controller().coupling() > ControllerParams{}.c0);
  ctrl.Reset();
  CHECK(ctrl.controller().coupling() == ControllerParams{}.c0);
  CHECK(ctrl.controller().network().WeightNorm() == 0.0);
  CHECK(ctrl.controller().robust_gain() == 0.0);
  ctrl.Step(At(0), out);
  CHECK(out.neighbours_used == 0);  // tracks dropped
  CHECK(out.formation_scale == 1.0);
}

TEST_CASE("OnboardConfig::Validate rejects inconsistent configurations", "[onboard][bad-input]") {
  const auto error_of = [](const OnboardConfig& c) -> std::string {
    try {
      c.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  CHECK_NOTHROW(FollowerConfig().Validate());
  CHECK_NOTHROW(LeaderConfig().Validate());
  SECTION("a leader without waypoints") {
    OnboardConfig c = LeaderConfig();
    c.waypoints.clear();
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(c), Contains("waypoints"));
    c.waypoints = {Vector2d(0, 0)};
    CHECK_THAT(error_of(c), Contains("waypoints"));
    CHECK_THROWS_AS(OnboardController(c), std::invalid_argument);
  }
  SECTION("sensing an unknown id") {
    OnboardConfig c = FollowerConfig();
    c.senses = {1, 7};
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(c), Contains("7") && Contains("drone 2"));
  }
  SECTION("sensing itself") {
    OnboardConfig c = FollowerConfig();
    c.senses = {2};
    CHECK_THAT(error_of(c), Contains("2"));
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
  }
  SECTION("own id missing from the formation") {
    OnboardConfig c = FollowerConfig();
    c.formation = {{1, kDelta1}, {3, kDelta3}};
    CHECK_THAT(error_of(c), Contains("formation"));
  }
  SECTION("bad periods") {
    OnboardConfig c = FollowerConfig();
    c.control_period_s = 0.0;
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
    c = FollowerConfig();
    c.acoustic_period_s = kNaN;
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
    c = FollowerConfig();
    c.max_observation_age_s = -1.0;
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
  }
  SECTION("bad controller parameters are passed on") {
    OnboardConfig c = FollowerConfig();
    c.controller.basis.neurons = 0;
    CHECK_THAT(error_of(c), Contains("controller.neurons"));
  }
}

// ---- Faults: stale own state, lost vehicles, leader succession, holds ----

/// Drone 2 sensing both others, next in line after the leader.
OnboardConfig SuccessorConfig() {
  OnboardConfig c = BaseConfig(2);
  c.senses = {1, 3};
  c.successors = {2};
  c.waypoints = LeaderConfig().waypoints;
  return c;
}

/// Lists `ids` as lost in m.
void SetLost(Measurement& m, std::initializer_list<int> ids) {
  m.n_lost = 0;
  for (int id : ids) m.lost[m.n_lost++] = id;
}

TEST_CASE("Stale own state: zero thrust, adaptive laws frozen, resumes when fresh",
          "[onboard][faults]") {
  const OnboardConfig cfg = FollowerConfig();
  REQUIRE(cfg.stale_after_s == Approx(0.03));
  OnboardController ctrl(cfg);
  OnboardOutput out;
  // The leader seen 2 m off its slot: the laws adapt while the data is fresh.
  auto displaced = [](int k) {
    Measurement m = At(k);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(m.t_s);
    m.neighbours[0].p_ij_b += Vector2d(2, 1);
    return m;
  };
  for (int k = 0; k < 100; ++k) ctrl.Step(displaced(k), out);
  REQUIRE((out.mode & kModeStale) == 0);
  REQUIRE(out.tau.norm() > 0.1);
  const double c = ctrl.controller().coupling();
  const WeightMatrix w = ctrl.controller().network().weights();
  const double s = ctrl.controller().robust_gain();
  REQUIRE(c > ControllerParams{}.c0);
  REQUIRE(ctrl.controller().network().WeightNorm() > 0.0);
  REQUIRE(s > 0.0);

  for (int k = 100; k < 150; ++k) {
    Measurement m = displaced(k);
    m.own_stamp_s = m.t_s - 0.05;  // own-state sensors 5 periods behind
    ctrl.Step(m, out);
    INFO("step " << k);
    REQUIRE((out.mode & kModeStale) != 0);
    REQUIRE(out.tau == Vector3d::Zero());
    REQUIRE(out.own_age_s == Approx(0.05).margin(1e-12));
  }
  CHECK(ctrl.controller().coupling() == c);
  CHECK(ctrl.controller().network().weights() == w);
  CHECK(ctrl.controller().robust_gain() == s);

  // Fresh again: the normal control resumes, and so does adaptation.
  ctrl.Step(displaced(150), out);
  CHECK((out.mode & kModeStale) == 0);
  CHECK(out.own_age_s == 0.0);
  CHECK(out.neighbours_used == 1);
  CHECK(out.tau.norm() > 0.1);
  CHECK(ctrl.controller().network().weights() != w);
}

TEST_CASE("Stale own state: the limit and non-finite stamps", "[onboard][faults]") {
  OnboardConfig cfg = FollowerConfig();
  cfg.stale_after_s = 0.05;
  auto step_with_age = [&](double age) {
    OnboardController ctrl(cfg);
    OnboardOutput out;
    Measurement m = At(20);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(m.t_s);
    m.neighbours[0].p_ij_b += Vector2d(1, 0);
    m.own_stamp_s = m.t_s - age;
    ctrl.Step(m, out);
    return out;
  };
  const OnboardOutput at_limit = step_with_age(0.05);  // "older than": not yet stale
  CHECK((at_limit.mode & kModeStale) == 0);
  CHECK(at_limit.tau.norm() > 0.1);
  const OnboardOutput beyond = step_with_age(0.051);
  CHECK((beyond.mode & kModeStale) != 0);
  CHECK(beyond.tau == Vector3d::Zero());
  const OnboardOutput nan = step_with_age(kNaN);
  CHECK((nan.mode & kModeStale) != 0);
  CHECK(nan.tau == Vector3d::Zero());
  const OnboardOutput inf = step_with_age(std::numeric_limits<double>::infinity());
  CHECK((inf.mode & kModeStale) != 0);
  CHECK(inf.tau == Vector3d::Zero());
}

TEST_CASE("A lost neighbour leaves the consensus but stays an obstacle", "[onboard][faults]") {
  OnboardConfig cfg = BaseConfig(2);
  cfg.senses = {1, 3};
  // Drone 1 exactly in its slot; drone 3 1 m ahead of drone 2: far off its
  // relative slot δ_3 − δ_2 = (0, −10), and inside d_in = 4 m.
  const Vector2d p3(1.0, 0.0);
  auto measure = [&](bool three_lost) {
    Measurement m = At(0);
    m.n_neighbours = 2;
    m.neighbours[0] = LeaderInSlot(0.0);
    m.neighbours[1].id = 3;
    m.neighbours[1].p_ij_b = p3;
    if (three_lost) SetLost(m, {3});
    return m;
  };
  const Vector3d expected_ca =
      CollisionAvoidanceForce(std::array<Vector2d, 1>{p3}, cfg.collision_avoidance, 1.0);
  REQUIRE(expected_ca[0] < -1.0);  // repelled backwards, away from drone 3

  OnboardController with_lost(cfg), all_live(cfg);
  OnboardOutput a, b;
  with_lost.Step(measure(true), a);
  all_live.Step(measure(false), b);

  CHECK(a.neighbours_used == 1);
  CHECK(a.active_leader == 1);
  // Only drone 1 (in its slot) is in e_i.
  CHECK(a.terms.e.norm() < 1e-9);
  CHECK(a.terms.u_c.norm() < 1e-9);
  // Drone 3 still repels.
  CHECK(a.terms.u_ca.isApprox(expected_ca, 1e-12));
  CHECK(a.tau.norm() > 1.0);

  // The same picture with drone 3 live: it is a neighbour as well.
  CHECK(b.neighbours_used == 2);
  CHECK(b.terms.e[0] == Approx(-1.0));
  CHECK(b.terms.e[1] == Approx(-10.0));
  CHECK(b.terms.u_ca.isApprox(expected_ca, 1e-12));
}

TEST_CASE("ActiveLeader: the leader, else its first live successor", "[onboard][faults]") {
  const std::vector<int> successors = {2, 3};
  auto active = [&](std::vector<int> lost) { return ActiveLeader(1, successors, lost); };
  CHECK(active({}) == 1);
  CHECK(active({2}) == 1);
  CHECK(active({3, 2}) == 1);
  CHECK(active({1}) == 2);
  CHECK(active({1, 2}) == 3);
  CHECK(active({2, 1}) == 3);
  CHECK(active({1, 3}) == 2);
  CHECK(active({1, 2, 3}) == 0);
  CHECK(ActiveLeader(1, std::vector<int>{}, std::vector<int>{1}) == 0);
  CHECK(ActiveLeader(1, std::vector<int>{}, std::vector<int>{}) == 1);
}

TEST_CASE("Leader succession: the first live successor takes over the reference",
          "[onboard][faults]") {
  OnboardController ctrl(SuccessorConfig());
  OnboardOutput out;
  // Drone 2 with a fix 1 m north of its slot about a still reference at (0, 6).
  auto measure = [](int k, bool leader_lost) {
    Measurement m = At(k);
    m.has_fix = true;
    m.eta = Vector3d(0.0 + 1.0, 6.0 + 5.0, 0.0);
    m.has_reference = true;
    m.reference.p_n = Vector2d(0, 6);
    if (leader_lost) SetLost(m, {1});
    return m;
  };
  for (int k = 0; k < 50; ++k) {  // leader alive: drone 2 follows, ignores the fix
    ctrl.Step(measure(k, false), out);
    INFO("step " << k);
    REQUIRE(out.active_leader == 1);
    REQUIRE((out.mode & kModeSuccessor) == 0);
    REQUIRE_FALSE(out.send_acoustic);
    REQUIRE(out.terms.e.norm() == 0.0);
  }
  int sent = 0;
  for (int k = 50; k <= 200; ++k) {  // the leader lost at t = 0.5 s
    const Measurement m = measure(k, true);
    ctrl.Step(m, out);
    INFO("step " << k);
    REQUIRE(out.active_leader == 2);
    REQUIRE((out.mode & kModeSuccessor) != 0);
    REQUIRE((out.mode & kModeNoNeighbour) == 0);  // leading, it needs no neighbour
    REQUIRE(out.neighbours_used == 0);
    if (k == 50) REQUIRE(out.send_acoustic);  // at once
    if (out.send_acoustic) {
      ++sent;
      CHECK(out.acoustic.from == 2);
      CHECK(out.acoustic.sent_s == m.t_s);
      CHECK(out.acoustic.formation_scale == 1.0);
      CHECK(k % 50 == 0);  // every acoustic period
    }
  }
  CHECK(sent == 4);  // t = 0.5, 1, 1.5, 2
  // It tracks the reference: 1 m north of its slot, e_x = +1, pushed back south.
  CHECK(out.terms.e[0] == Approx(1.0).epsilon(1e-9));
  CHECK(out.terms.e[1] == Approx(0.0).margin(1e-9));
  CHECK(out.terms.u_c[0] < -0.1);
}

TEST_CASE("Leader succession: the second successor when the first is lost too",
          "[onboard][faults]") {
  OnboardConfig cfg = BaseConfig(3);
  cfg.senses = {1, 2};
  cfg.successors = {2, 3};
  cfg.waypoints = LeaderConfig().waypoints;
  OnboardController ctrl(cfg);
  OnboardOutput out;
  Measurement m = At(0);
  SetLost(m, {1});
  ctrl.Step(m, out);
  CHECK(out.active_leader == 2);
  CHECK((out.mode & kModeSuccessor) == 0);
  CHECK_FALSE(out.send_acoustic);
  m = At(1);
  SetLost(m, {2, 1});
  ctrl.Step(m, out);
  CHECK(out.active_leader == 3);
  CHECK((out.mode & kModeSuccessor) != 0);
  CHECK(out.send_acoustic);
  CHECK(out.acoustic.from == 3);
  m = At(2);
  SetLost(m, {1, 2, 3});
  ctrl.Step(m, out);
  CHECK(out.active_leader == 0);
  CHECK((out.mode & kModeSuccessor) == 0);
  CHECK_FALSE(out.send_acoustic);
}

TEST_CASE("Followers take the formation scale only from the active leader", "[onboard][faults]") {
  OnboardConfig cfg = BaseConfig(3);
  cfg.senses = {1, 2};
  cfg.successors = {2};
  const double rate = cfg.formation_params.scale_rate;
  OnboardController ctrl(cfg);
  OnboardOutput out;
  int k = 0;
  for (; k < 50; ++k) {  // the leader alive: the successor's messages are ignored
    Measurement m = At(k);
    m.n_acoustic = 1;
    m.acoustic[0] = AcousticMessage{2, m.t_s, 0.6};
    ctrl.Step(m, out);
    REQUIRE(out.active_leader == 1);
    REQUIRE(out.formation_scale == 1.0);
  }
  for (; k < 100; ++k) {  // the leader lost: a (delayed) message from it is ignored
    Measurement m = At(k);
    SetLost(m, {1});
    m.n_acoustic = 1;
    m.acoustic[0] = AcousticMessage{1, m.t_s, 0.5};
    ctrl.Step(m, out);
    REQUIRE(out.active_leader == 2);
    REQUIRE(out.formation_scale == 1.0);
  }
  Measurement m = At(k++);
  SetLost(m, {1});
  m.n_acoustic = 2;
  m.acoustic[0] = AcousticMessage{1, m.t_s, 0.5};
  m.acoustic[1] = AcousticMessage{2, m.t_s, 0.6};  // the successor's is followed
  ctrl.Step(m, out);
  CHECK(out.formation_scale == Approx(1.0 - rate * kDt).margin(1e-12));
  for (int n = 2; n <= 20; ++n) {
    Measurement q = At(k++);
    SetLost(q, {1});
    ctrl.Step(q, out);
    REQUIRE(out.formation_scale == Approx(1.0 - rate * kDt * n).margin(1e-12));
  }
  CHECK((out.mode & kModeShrunk) != 0);
}

TEST_CASE("OnboardConfig::Validate checks the successors", "[onboard][faults][bad-input]") {
  const auto error_of = [](const OnboardConfig& c) -> std::string {
    try {
      c.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  CHECK_NOTHROW(SuccessorConfig().Validate());
  SECTION("a successor without the mission plan") {
    OnboardConfig c = SuccessorConfig();
    c.waypoints.clear();
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(c), Contains("drone 2") && Contains("waypoints"));
    CHECK_THROWS_AS(OnboardController(c), std::invalid_argument);
  }
  SECTION("the leader listed as its own successor") {
    OnboardConfig c = LeaderConfig();
    c.successors = {2, 1};
    CHECK_THROWS_AS(c.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(c), Contains("drone 1") && Contains("successor"));
  }
  SECTION("a follower that is not a successor needs no plan") {
    OnboardConfig c = FollowerConfig();
    c.successors = {3};
    CHECK_NOTHROW(c.Validate());
  }
  SECTION("a non-positive stale limit") {
    OnboardConfig c = FollowerConfig();
    c.stale_after_s = 0.0;
    CHECK_THAT(error_of(c), Contains("stale_after_s"));
  }
}

TEST_CASE("Follower without fresh neighbours holds station on the last estimates",
          "[onboard][faults]") {
  SECTION("displaced from its slot: pushed back toward it") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    m.neighbours[0].p_ij_b += Vector2d(1.0, 0.0);  // the leader 1 m further north: 2 is behind
    ctrl.Step(m, out);
    CHECK((out.mode & kModeHoldStation) == 0);
    for (int k = 1; k <= 150; ++k) ctrl.Step(At(k), out);  // 1.5 s: the track is too old
    CHECK(out.neighbours_used == 0);
    CHECK((out.mode & kModeNoNeighbour) != 0);
    CHECK((out.mode & kModeHoldStation) != 0);
    CHECK(out.terms.e[0] == Approx(-1.0).epsilon(1e-12));
    CHECK(out.terms.e[1] == Approx(0.0).margin(1e-12));
    CHECK(out.terms.u_c[0] > 0.1);  // north, toward the slot
    CHECK(out.tau.norm() > 0.1);
  }
  SECTION("in its slot and still: no force; the neighbour is taken as standing still") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    m.neighbours[0].v_ij_b = Vector2d(0.2, 0.0);  // it was moving north
    ctrl.Step(m, out);
    for (int k = 1; k <= 99; ++k) ctrl.Step(At(k), out);
    // Still predicted at constant velocity: 0.198 m further north.
    REQUIRE((out.mode & kModeHoldStation) == 0);
    REQUIRE(out.terms.e[0] == Approx(-0.198).epsilon(1e-9));
    for (int k = 100; k <= 150; ++k) ctrl.Step(At(k), out);
    CHECK((out.mode & kModeNoNeighbour) != 0);
    CHECK((out.mode & kModeHoldStation) != 0);
    CHECK(out.terms.e.norm() < 1e-9);
    CHECK(out.terms.u_c.norm() < 1e-9);
  }
  SECTION("never seen, or only lost neighbours: no hold") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    ctrl.Step(At(0), out);
    CHECK((out.mode & kModeNoNeighbour) != 0);
    CHECK((out.mode & kModeHoldStation) == 0);
    Measurement m = At(1);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(m.t_s);
    m.neighbours[0].p_ij_b += Vector2d(1.0, 0.0);
    SetLost(m, {1});
    ctrl.Step(m, out);
    for (int k = 2; k <= 150; ++k) {
      Measurement q = At(k);
      SetLost(q, {1});
      ctrl.Step(q, out);
    }
    CHECK((out.mode & kModeNoNeighbour) != 0);
    CHECK((out.mode & kModeHoldStation) == 0);
    CHECK(out.terms.u_c.norm() == 0.0);
  }
}

TEST_CASE("Leader holds the reference in place and resumes where it stopped",
          "[onboard][faults][leader]") {
  const OnboardConfig cfg = LeaderConfig();
  const ReferencePath path(cfg.waypoints, cfg.speed_mps, cfg.corner_radius_m);
  // The leader stands still in its slot at the start of the path (heading
  // east, the first leg); the plant gives the nominal reference of time t.
  auto measure = [&](int k) {
    Measurement m = LeaderAt(k);
    m.has_reference = true;
    m.reference = path.At(m.t_s);
    return m;
  };
  OnboardController held(cfg), nominal(cfg);
  OnboardOutput out, ref_out;
  int k = 0;
  for (; k < 100; ++k) held.Step(measure(k), out);
  // The reference 0.2 m/s east, 0.198 m ahead: e_x = −0.198 (body x is east).
  REQUIRE((out.mode & kModeHoldReference) == 0);
  REQUIRE(out.terms.e[0] == Approx(-0.198).epsilon(1e-9));
  REQUIRE(out.terms.e[3] == Approx(-0.2).epsilon(1e-9));

  held.HoldReference(true);
  Vector6d e_held = Vector6d::Zero();
  for (; k < 300; ++k) {
    held.Step(measure(k), out);
    INFO("step " << k);
    REQUIRE((out.mode & kModeHoldReference) != 0);
    if (k == 100) e_held = out.terms.e;
    // Held at path time 1 s: the position part stays, the velocity part is 0.
    REQUIRE(out.terms.e[0] == Approx(-0.2).epsilon(1e-9));
    REQUIRE(out.terms.e[3] == Approx(0.0).margin(1e-12));
    REQUIRE(out.terms.e[4] == Approx(0.0).margin(1e-12));
    REQUIRE((out.terms.e - e_held).norm() < 1e-12);
  }
  CHECK(e_held[0] == Approx(-0.2).epsilon(1e-9));
  // For comparison, a leader that does not hold sees the reference 0.4 m further on.
  for (int j = 0; j < 300; ++j) nominal.Step(measure(j), ref_out);
  CHECK(ref_out.terms.e[0] == Approx(-0.598).epsilon(1e-9));

  held.HoldReference(false);
  held.Step(measure(k++), out);  // t = 3 s
  CHECK((out.mode & kModeHoldReference) == 0);
  // No jump: from the held point (path time 1 s), moving again.
  CHECK(out.terms.e[0] == Approx(-0.2).epsilon(1e-9));
  CHECK(out.terms.e[3] == Approx(-0.2).epsilon(1e-9));
  for (; k <= 400; ++k) held.Step(measure(k), out);  // t = 4 s: path time 2 s
  CHECK(out.terms.e[0] == Approx(-0.4).epsilon(1e-9));
  CHECK(out.terms.e[3] == Approx(-0.2).epsilon(1e-9));
}

TEST_CASE("HoldReference with the own path, and followers ignore it", "[onboard][faults]") {
  SECTION("leader on its own plan") {
    OnboardController ctrl(LeaderConfig());
    OnboardOutput out;
    int k = 0;
    for (; k < 50; ++k) ctrl.Step(LeaderAt(k), out);  // has_reference false: own path
    REQUIRE(out.terms.e[0] == Approx(-0.098).epsilon(1e-9));
    ctrl.HoldReference(true);
    for (; k < 250; ++k) ctrl.Step(LeaderAt(k), out);
    CHECK((out.mode & kModeHoldReference) != 0);
    CHECK(out.terms.e[0] == Approx(-0.1).epsilon(1e-9));
    CHECK(out.terms.e[3] == Approx(0.0).margin(1e-12));
    ctrl.HoldReference(false);
    for (; k < 350; ++k) ctrl.Step(LeaderAt(k), out);  // 1 s more along the path
    CHECK((out.mode & kModeHoldReference) == 0);
    CHECK(out.terms.e[0] == Approx(-0.298).epsilon(1e-9));
  }
  SECTION("a follower does not hold") {
    OnboardController ctrl(FollowerConfig());
    OnboardOutput out;
    ctrl.HoldReference(true);
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    ctrl.Step(m, out);
    CHECK((out.mode & kModeHoldReference) == 0);
  }
}

// ---- Shapes: δ(t) in consensus, passage fit, moving obstacles, repulsion ----

TEST_CASE("Follower with a formation schedule: δ(t) and δ̇(t) enter e_i mid-transition",
          "[onboard][shapes]") {
  // δ blends from the paper's triangle into a column heading north over
  // t = 0.5 .. 1.5 s; at t = 1 s, τ = 0.5: s(τ) = 0.5, ds/dτ = 1.875.
  const std::vector<Vector2d> column = {Vector2d(0, 0), Vector2d(-6, 0), Vector2d(-12, 0)};
  OnboardConfig cfg = FollowerConfig();
  cfg.schedule = FormationSchedule({kDelta1, kDelta2, kDelta3}, {FormationStage{0.5, 1.0, column}});
  const FormationSchedule& d = cfg.schedule;
  const int k = 100;
  const double t = k * kDt, psi = 0.4;
  REQUIRE(d.InTransition(t));
  const Vector2d p_n = d.Offset(0, t) - d.Offset(1, t);  // δ_1(t) − δ_2(t), NED
  const Vector2d v_n = d.Rate(0, t) - d.Rate(1, t);      // δ̇_1(t) − δ̇_2(t), NED
  REQUIRE(p_n.isApprox(kDelta1 - kDelta2 + 0.5 * ((column[0] - kDelta1) - (column[1] - kDelta2))));
  REQUIRE(v_n.isApprox(1.875 * ((column[0] - kDelta1) - (column[1] - kDelta2))));
  const Matrix2d rt = Rot2(psi).transpose();
  auto measure = [&](const Vector2d& v_ij_n) {
    Measurement m = At(k);
    m.psi = psi;
    m.n_neighbours = 1;
    m.neighbours[0].id = 1;
    m.neighbours[0].stamp_s = t;
    m.neighbours[0].p_ij_b = rt * p_n;
    m.neighbours[0].v_ij_b = rt * v_ij_n;
    return m;
  };

  SECTION("the leader exactly at the scheduled relative slot and rate: e_i = 0") {
    OnboardController ctrl(cfg);
    OnboardOutput out;
    ctrl.Step(measure(v_n), out);
    CHECK(out.neighbours_used == 1);
    CHECK(out.terms.e.norm() < 1e-12);
    CHECK(out.terms.u_c.norm() < 1e-9);
  }
  SECTION("at the slot but not moving with δ̇: e_v = R(ψ)ᵀ(δ̇_1 − δ̇_2)") {
    OnboardController ctrl(cfg);
    OnboardOutput out;
    ctrl.Step(measure(Vector2d::Zero()), out);
    CHECK(out.terms.e.head<3>().norm() < 1e-12);
    const Vector2d ev = rt * v_n;
    CHECK(out.terms.e[3] == Approx(ev.x()).epsilon(1e-12));
    CHECK(out.terms.e[4] == Approx(ev.y()).epsilon(1e-12));
    CHECK(out.terms.e.segment<2>(3).norm() > 1.0);
  }
  SECTION("the fixed offsets instead: the scheduled slot is an error") {
    OnboardController fixed(FollowerConfig());
    OnboardOutput out;
    fixed.Step(measure(v_n), out);
    // e_p = −(δ_1(t) − δ_2(t)) + (δ_1 − δ_2), in the body frame.
    const Vector2d ep = rt * (-p_n + kDelta1 - kDelta2);
    CHECK(out.terms.e[0] == Approx(ep.x()).epsilon(1e-12));
    CHECK(out.terms.e[1] == Approx(ep.y()).epsilon(1e-12));
    CHECK(out.terms.e.head<2>().norm() > 1.0);
  }
}

namespace {

/// A leader heading east with a column behind it along its heading.
OnboardConfig ColumnLeader(FormationParams::PassageFit fit) {
  OnboardConfig c = LeaderConfig();
  c.formation = {{1, Vector2d(0, 0)}, {2, Vector2d(0, -5)}, {3, Vector2d(0, -10)}};
  c.formation_params.passage_fit = fit;
  return c;
}

/// LeaderAt(k) with a 4 m passage (Δ 2 m: 2 m usable) within the look-ahead,
/// its axis axis_psi off the leader's heading.
Measurement LeaderBeforePassage(int k, double axis_psi) {
  Measurement m = LeaderAt(k);
  m.passage.valid = true;
  m.passage.width = 4.0;
  m.passage.delta = 2.0;
  m.passage.to_entrance = 0.5 * FormationParams{}.passage_lookahead;
  m.passage.length = 20.0;
  m.passage.axis_psi = axis_psi;
  return m;
}

}  // namespace

TEST_CASE("passage_fit lateral: a column along the axis keeps its size", "[onboard][shapes]") {
  using Fit = FormationParams::PassageFit;
  const double rate = FormationParams{}.scale_rate;
  OnboardController lateral(ColumnLeader(Fit::kLateral)), pairwise(ColumnLeader(Fit::kPairwise));
  OnboardOutput a, b;
  for (int k = 0; k <= 100; ++k) {
    const Measurement m = LeaderBeforePassage(k, 0.0);
    lateral.Step(m, a);
    pairwise.Step(m, b);
    INFO("step " << k);
    if (k == 0) {
      REQUIRE(a.send_acoustic);
      REQUIRE(b.send_acoustic);
      // Across the axis the column has no width: nothing to cap.
      CHECK(a.acoustic.formation_scale == 1.0);
      // Eq. 30 as printed: the 10 m pair must fit in 2 m.
      CHECK(b.acoustic.formation_scale == Approx(0.2).epsilon(1e-12));
    }
    REQUIRE(a.formation_scale == 1.0);
    REQUIRE((a.mode & kModeShrunk) == 0);
    REQUIRE(b.formation_scale == Approx(1.0 - rate * kDt * (k + 1)).epsilon(1e-12));
  }
  SECTION("the axis 0.3 rad off the column: the lateral extent 10·sin 0.3 is fitted") {
    OnboardController skew(ColumnLeader(Fit::kLateral));
    OnboardOutput out;
    skew.Step(LeaderBeforePassage(0, 0.3), out);
    REQUIRE(out.send_acoustic);
    CHECK(out.acoustic.formation_scale == Approx(2.0 / (10.0 * std::sin(0.3))).epsilon(1e-12));
    CHECK(out.formation_scale == Approx(1.0 - rate * kDt).epsilon(1e-12));
  }
}

TEST_CASE("Leader: a moving obstacle starts no detour, a fixed one does", "[onboard][leader]") {
  // The obstacle at (15, 9) NED, 7 m from the leader (inside r_in = 12 m).
  auto measure = [](int k, const Vector2d& own_uv, const Vector2d& v_obstacle_n) {
    Measurement m = LeaderAt(k);
    m.nu.head<2>() = own_uv;
    const Matrix2d rt = Rot2(m.eta[2]).transpose();
    m.n_obstacles = 1;
    m.obstacles[0].p_io_b = rt * (Vector2d(15, 9) - m.eta.head<2>());
    m.obstacles[0].radius = 0.25;
    // NED velocity difference (obstacle − drone) in the body frame.
    m.obstacles[0].v_io_b = rt * v_obstacle_n - own_uv;
    return m;
  };
  auto detours = [&](const Vector2d& own_uv, const Vector2d& v_obstacle_n) {
    OnboardController ctrl(LeaderConfig());
    OnboardOutput out;
    ctrl.Step(measure(0, own_uv, v_obstacle_n), out);
    REQUIRE(out.tau.allFinite());
    return out.detour_active;
  };
  const Vector2d still = Vector2d::Zero(), surging(0.3, 0.0);
  CHECK(detours(still, Vector2d::Zero()));
  // The leader moving past a fixed obstacle: v_io_b = −ν, still a fixed point.
  CHECK(detours(surging, Vector2d::Zero()));
  // Drifting north at 0.2 m/s: the drones' repulsion handles it.
  CHECK_FALSE(detours(still, Vector2d(0.2, 0.0)));
  CHECK_FALSE(detours(surging, Vector2d(0.0, -0.2)));
  // The threshold is 0.05 m/s of NED speed.
  CHECK(detours(still, Vector2d(0.0, 0.04)));
  CHECK_FALSE(detours(still, Vector2d(0.0, 0.06)));
  // Moving with the leader (v_io_b = 0 while the leader surges): moving.
  CHECK_FALSE(detours(surging, Rot2(kPi / 2) * surging));

  SECTION("skipped while moving, planned once it stops") {
    OnboardController ctrl(LeaderConfig());
    OnboardOutput out;
    ctrl.Step(measure(0, still, Vector2d(0.2, 0.0)), out);
    CHECK_FALSE(out.detour_active);
    ctrl.Step(measure(1, still, Vector2d::Zero()), out);
    CHECK(out.detour_active);
    CHECK((ctrl.detour().obstacle - Vector2d(15, 9)).norm() < 1e-9);
  }
}

TEST_CASE("obstacle_repulsion enabled: u_OA from a contact in the band, added to tau",
          "[onboard][obstacles]") {
  OnboardConfig on = FollowerConfig();
  on.obstacle_repulsion.enabled = true;  // clearance 1, band 3, gain 20, damping 40
  const OnboardConfig off = FollowerConfig();
  // The follower in its slot (e = 0); an obstacle 2.5 m ahead, radius 0.5:
  // ρ = 2.5 − 0.5 − 1 = 1 m, f = 20·(3/1 − 1) = 40 N, pushing astern.
  auto measure = [](const Vector2d& p_io_b, const Vector2d& v_io_b) {
    Measurement m = At(0);
    m.n_neighbours = 1;
    m.neighbours[0] = LeaderInSlot(0.0);
    m.n_obstacles = 1;
    m.obstacles[0].p_io_b = p_io_b;
    m.obstacles[0].radius = 0.5;
    m.obstacles[0].v_io_b = v_io_b;
    return m;
  };
  auto step = [&](const OnboardConfig& cfg, const Measurement& m) {
    OnboardController ctrl(cfg);
    OnboardOutput out;
    ctrl.Step(m, out);
    REQUIRE((out.mode & kModeInvalidInput) == 0);
    return out;
  };

  const Measurement ahead = measure(Vector2d(2.5, 0.0), Vector2d::Zero());
  const OnboardOutput a = step(on, ahead), b = step(off, ahead);
  CHECK(a.terms.e.norm() < 1e-12);
  CHECK(a.terms.u_oa.isApprox(Vector3d(-40.0, 0.0, 0.0), 1e-12));
  CHECK(b.terms.u_oa == Vector3d::Zero());
  CHECK((a.tau - b.tau).isApprox(Vector3d(-40.0, 0.0, 0.0), 1e-12));
  CHECK(a.tau[0] == Approx(-40.0).epsilon(1e-12));  // nothing else acts on a drone in its slot

  // Closing at 0.5 m/s: + damping·0.5·(1 − ρ/band) = 40·0.5·(2/3) N.
  const OnboardOutput c = step(on, measure(Vector2d(2.5, 0.0), Vector2d(-0.5, 0.0)));
  CHECK(c.terms.u_oa[0] == Approx(-(40.0 + 40.0 * 0.5 * 2.0 / 3.0)).epsilon(1e-12));
  CHECK(c.terms.u_oa[1] == Approx(0.0).margin(1e-12));
  CHECK(c.tau[0] == Approx(c.terms.u_oa[0]).epsilon(1e-12));

  // To starboard-ahead at 45°, ρ = 1: the push is along −n̂.
  const Vector2d diag = 2.5 * Vector2d(1, 1).normalized();
  const OnboardOutput d = step(on, measure(diag, Vector2d::Zero()));
  CHECK(d.terms.u_oa.head<2>().isApprox(-40.0 * Vector2d(1, 1).normalized(), 1e-12));
  CHECK(d.terms.u_oa[2] == 0.0);

  // Beyond the band (ρ = 3.5 m >= 3 m): no force.
  const OnboardOutput e = step(on, measure(Vector2d(5.0, 0.0), Vector2d::Zero()));
  CHECK(e.terms.u_oa == Vector3d::Zero());
  CHECK(e.tau.norm() < 1e-9);
}

// Known bug (reported, not fixed): links_ entries are reused from step to
// step, and the hold-station and reference links set delta_j but not
// delta_rate_j, so during a shape change they carry the δ̇ a neighbour link
// left in that entry on an earlier step.

namespace {

/// The triangle blending into a column heading north over t = 0.5 .. 2.5 s.
FormationSchedule TriangleToColumn() {
  return FormationSchedule(
      {kDelta1, kDelta2, kDelta3},
      {FormationStage{0.5, 2.0, {Vector2d(0, 0), Vector2d(-6, 0), Vector2d(-12, 0)}}});
}

/// Drone j seen by drone 2 (heading north) at its scheduled relative slot
/// and rate at time t (member index j − 1).
NeighbourObservation InScheduledSlot(const FormationSchedule& d, int j, double t) {
  NeighbourObservation o;
  o.id = j;
  o.stamp_s = t;
  o.p_ij_b = d.Offset(j - 1, t) - d.Offset(1, t);
  o.v_ij_b = d.Rate(j - 1, t) - d.Rate(1, t);
  return o;
}

}  // namespace

TEST_CASE("Holding station mid-transition: e_v uses the neighbour's current δ̇",
          "[onboard][shapes][faults]") {
  OnboardConfig cfg = FollowerConfig();
  cfg.schedule = TriangleToColumn();
  const FormationSchedule& d = cfg.schedule;
  OnboardController ctrl(cfg);
  OnboardOutput out;
  // Fresh observations of the leader until t = 0.6 s (in the transition),
  // then none: from t > 1.6 s the follower holds station on the track.
  int k = 0;
  for (; k <= 60; ++k) {
    Measurement m = At(k);
    m.n_neighbours = 1;
    m.neighbours[0] = InScheduledSlot(d, 1, m.t_s);
    ctrl.Step(m, out);
  }
  for (; k <= 200; ++k) ctrl.Step(At(k), out);
  const double t = 200 * kDt;  // τ = 0.75
  REQUIRE((out.mode & kModeHoldStation) != 0);
  REQUIRE(d.InTransition(t));
  // The drone is still; the neighbour is taken as standing still: rel.v = 0,
  // so e_v = δ̇_1(t) − δ̇_2(t) (heading north: body = NED), consistent with
  // e_p, which uses δ_1(t) − δ_2(t). The code gives δ̇_1(1.6 s) − δ̇_2(t)
  // (e_u = −4.793 instead of −1.403): the rate of the last step on which the
  // track was fresh, left in links_[0].
  const Vector2d want = d.Rate(0, t) - d.Rate(1, t);
  const Vector2d stale = d.Rate(0, 1.6) - d.Rate(1, t);
  REQUIRE((want - stale).norm() > 1.0);
  CHECK(out.terms.e[3] == Approx(want.x()).epsilon(1e-9));
  CHECK(out.terms.e[4] == Approx(want.y()).epsilon(1e-9));
}

TEST_CASE("A successor taking over mid-transition: the reference link has no δ̇",
          "[onboard][shapes][faults]") {
  OnboardConfig cfg = SuccessorConfig();  // drone 2, senses 1 and 3
  cfg.schedule = TriangleToColumn();
  const FormationSchedule& d = cfg.schedule;
  OnboardController ctrl(cfg);
  OnboardOutput out;
  const Vector2d ref_p(0, 6);  // a still reference
  // Drone 2 exactly at reference + δ_2(t), moving at δ̇_2(t); 1 and 3 seen
  // exactly in their scheduled relative slots: every link is satisfied.
  auto measure = [&](int k, bool leader_lost) {
    Measurement m = At(k);
    m.nu.head<2>() = d.Rate(1, m.t_s);
    m.has_fix = true;
    m.eta.head<2>() = ref_p + d.Offset(1, m.t_s);
    m.has_reference = true;
    m.reference.p_n = ref_p;
    m.n_neighbours = 0;
    if (!leader_lost) m.neighbours[m.n_neighbours++] = InScheduledSlot(d, 1, m.t_s);
    m.neighbours[m.n_neighbours++] = InScheduledSlot(d, 3, m.t_s);
    if (leader_lost) SetLost(m, {1});
    return m;
  };
  int k = 0;
  for (; k < 100; ++k) {
    ctrl.Step(measure(k, false), out);
    REQUIRE(out.terms.e.norm() < 1e-9);  // a follower in its scheduled slot
  }
  ctrl.Step(measure(k, true), out);  // t = 1 s: 2 leads, links: 3, then the reference
  REQUIRE(out.active_leader == 2);
  REQUIRE(out.neighbours_used == 1);
  // Correct: e = 0 (3 in its slot, drone 2 at reference + δ_2 with δ̇_2).
  // The code leaves δ̇_3(0.99 s) of the previous step (drone 3's link sat in
  // links_[1] then) in the reference link: e_v = δ̇_3(0.99 s) = (−6.16, 2.57)
  // m/s, |e_v| = 6.67.
  REQUIRE(d.Rate(2, 0.99).norm() > 1.0);
  CHECK(out.terms.e.head<3>().norm() < 1e-9);
  CHECK(out.terms.e.segment<2>(3).norm() < 1e-9);
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

/// A vehicle seen at p_ij_b (body frame of the observer), still, heading as the observer.
NeighbourObservation Seen(int id, const Vector2d& p_ij_b, double stamp) {
  NeighbourObservation o;
  o.id = id;
  o.p_ij_b = p_ij_b;
  o.stamp_s = stamp;
  return o;
}

constexpr double kHullRadius = 0.3;  // m, a BlueROV's half-length

OnboardConfig WithAvoidance(OnboardConfig c) {
  c.collision_avoidance.enabled = true;
  c.collision_avoidance.d_in = 4.0;
  c.collision_avoidance.d_out = 7.0;
  c.collision_avoidance.sigma = 3.0;
  c.collision_avoidance.gain = 300.0;
  return c;
}

}  // namespace

TEST_CASE("A vehicle outside the graph is kept clear of, but not followed",
          "[onboard][avoidance]") {
  // Drone 2 senses only drone 1; drone 3 appears 3 m to starboard.
  OnboardController graph_only(WithAvoidance(FollowerConfig()));
  OnboardController also_3(WithAvoidance(FollowerConfig()));
  OnboardOutput a, b;
  Measurement m = At(0);
  m.n_neighbours = 1;
  m.neighbours[0] = LeaderInSlot(0.0);
  graph_only.Step(m, a);
  m.n_neighbours = 2;
  m.neighbours[1] = Seen(3, Vector2d(0.0, 3.0), 0.0);
  also_3.Step(m, b);
  // The consensus is the same: drone 3 is no neighbour of drone 2's.
  CHECK(b.neighbours_used == 1);
  CHECK(b.terms.e == a.terms.e);
  CHECK(b.terms.u_c == a.terms.u_c);
  // The avoidance pushes away from drone 3 (to port, −y), by eq. 27 at 3 m.
  CHECK(a.terms.u_ca.isZero());
  const double phi = RepulsionPhi(3.0, 4.0, 7.0, 3.0);
  CHECK(b.terms.u_ca.y() == Approx(300.0 * phi));
  CHECK(b.terms.u_ca.y() < 0.0);
  CHECK(b.terms.u_ca.x() == Approx(0.0).margin(1e-12));
  // Between frames it is predicted like a neighbour, and forgotten after
  // max_observation_age_s.
  OnboardOutput later;
  for (int k = 1; k <= 99; ++k) {
    Measurement n = At(k);
    also_3.Step(n, later);
  }
  CHECK(later.terms.u_ca.y() == Approx(300.0 * phi));
  for (int k = 100; k <= 102; ++k) also_3.Step(At(k), later);
  CHECK(later.terms.u_ca.isZero());
}

TEST_CASE("The leader, sensing nobody, avoids every vehicle it sees", "[onboard][avoidance]") {
  OnboardController leader(WithAvoidance(LeaderConfig()));
  OnboardOutput out;
  Measurement m = LeaderAt(0);
  m.has_reference = true;
  m.reference.p_n = Vector2d(0.0, 6.0);
  m.reference.psi = kPi / 2;
  m.n_neighbours = 1;
  m.neighbours[0] = Seen(2, Vector2d(-2.5, 0.0), 0.0);  // 2.5 m astern
  leader.Step(m, out);
  CHECK(out.terms.u_ca.x() == Approx(300.0 * RepulsionPhi(2.5, 4.0, 7.0, 3.0) * -1.0));
  CHECK(out.terms.u_ca.x() > 0.0);  // pushed ahead, away from it
}

TEST_CASE("More vehicles in view than the table: the stalest non-neighbour gives way",
          "[onboard][avoidance]") {
  // A formation of 40: drone 2 senses drone 1 only and sees the 38 others.
  OnboardConfig c = WithAvoidance(FollowerConfig());
  for (int id = 4; id <= 40; ++id) c.formation.push_back({id, Vector2d(-2.0 * id, 0.0)});
  OnboardController ctrl(c);
  OnboardOutput out;
  Measurement m = At(0);
  m.n_neighbours = 1;
  m.neighbours[0] = LeaderInSlot(0.0);
  ctrl.Step(m, out);
  // 38 others arrive over frames, each 30 m away (no force), then one close.
  int id = 3;
  for (int k = 1; k <= 8; ++k) {
    Measurement n = At(k);
    n.n_neighbours = 1;
    n.neighbours[0] = LeaderInSlot(n.t_s);
    for (int q = 0; q < 5 && id <= 40; ++q, ++id)
      n.neighbours[n.n_neighbours++] = Seen(id, Vector2d(-30.0, 1.0 * id), n.t_s);
    ctrl.Step(n, out);
  }
  CHECK(out.terms.u_ca.isZero());
  CHECK(out.neighbours_used == 1);  // the leader only, all along
  Measurement n = At(9);
  n.n_neighbours = 2;
  n.neighbours[0] = LeaderInSlot(n.t_s);
  n.neighbours[1] = Seen(40, Vector2d(0.0, -3.0), n.t_s);  // drone 40 comes close
  ctrl.Step(n, out);
  CHECK(out.terms.u_ca.y() > 0.0);  // away from it, to starboard
  CHECK(out.neighbours_used == 1);
}

TEST_CASE("A sonar hull is kept clear of unless a vehicle in view stands there",
          "[onboard][avoidance]") {
  OnboardController ctrl(WithAvoidance(FollowerConfig()));
  OnboardOutput out;
  Measurement m = At(0);
  m.n_neighbours = 1;
  m.neighbours[0] = LeaderInSlot(0.0);
  m.n_obstacles = 2;
  m.obstacles[0].p_io_b = Vector2d(-3.0, 0.0);  // a hull astern, out of the camera's view
  m.obstacles[0].radius = 0.3;
  m.obstacles[0].hull = true;
  m.obstacles[1].p_io_b = Vector2d(0.0, 3.0);  // a rock to starboard: no vehicle
  m.obstacles[1].radius = 0.3;
  ctrl.Step(m, out);
  CHECK(out.terms.u_ca.x() == Approx(-300.0 * RepulsionPhi(3.0, 4.0, 7.0, 3.0)));
  CHECK(out.terms.u_ca.y() == Approx(0.0).margin(1e-12));  // the rock is for u_OA, not eq. 27
  // The same hull where the camera sees drone 3: counted once.
  OnboardController twice(WithAvoidance(FollowerConfig()));
  m.n_neighbours = 2;
  m.neighbours[1] = Seen(3, Vector2d(-3.2, 0.1), 0.0);
  twice.Step(m, out);
  CHECK(out.terms.u_ca.x() == Approx(-300.0 * RepulsionPhi(std::hypot(3.2, 0.1), 4.0, 7.0, 3.0) *
                                     3.2 / std::hypot(3.2, 0.1)));
}

TEST_CASE("A live vehicle's hull is no obstacle: no repulsion, no detour", "[onboard][avoidance]") {
  // The same contact 2 m ahead, as a live hull and as an obstacle, with the
  // obstacle repulsion on: only the obstacle gets u_OA, only the hull eq. 27.
  OnboardConfig c = WithAvoidance(FollowerConfig());
  c.obstacle_repulsion.enabled = true;
  Measurement m = At(0);
  m.n_neighbours = 1;
  m.neighbours[0] = LeaderInSlot(0.0);
  m.n_obstacles = 1;
  m.obstacles[0].p_io_b = Vector2d(2.0, 0.0);
  m.obstacles[0].radius = 0.3;
  OnboardOutput as_hull, as_obstacle;
  m.obstacles[0].hull = true;
  OnboardController(c).Step(m, as_hull);
  m.obstacles[0].hull = false;
  OnboardController(c).Step(m, as_obstacle);
  CHECK(as_hull.terms.u_oa.isZero());
  CHECK(as_hull.terms.u_ca.x() < 0.0);
  CHECK(as_obstacle.terms.u_oa.x() < 0.0);
  CHECK(as_obstacle.terms.u_ca.isZero());
  // The leader plans no detour around a live hull on its path.
  OnboardConfig lc = WithAvoidance(LeaderConfig());
  lc.obstacle_avoidance.enabled = true;
  OnboardController leader(lc);
  OnboardOutput out;
  Measurement l = LeaderAt(0);
  l.n_obstacles = 1;
  l.obstacles[0].p_io_b = Vector2d(5.0, 0.0);
  l.obstacles[0].radius = kHullRadius;
  l.obstacles[0].v_io_b = Vector2d::Zero();
  l.obstacles[0].hull = true;
  leader.Step(l, out);
  CHECK_FALSE(out.detour_active);
  l.obstacles[0].hull = false;  // the same contact as an obstacle: planned around
  OnboardController leader2(lc);
  leader2.Step(l, out);
  CHECK(out.detour_active);
}

TEST_CASE("Own-state delay: predicted to the control instant with the commands sent",
          "[onboard][own_state]") {
  // The drone turns under a constant yaw command; its own-state samples
  // arrive 50 ms late. With the prediction the heading it uses is the
  // model's heading now, not the sample's.
  OnboardConfig c = FollowerConfig();
  c.stale_after_s = 0.1;  // 50 ms is not stale here
  OnboardController predicted(c);
  c.predict_own_state = false;
  OnboardController raw(c);
  OwnStatePredictor model(c.own_model);
  OnboardOutput a, b;
  Measurement m = At(10);
  m.own_stamp_s = m.t_s - 0.05;
  m.psi = 0.3;
  m.nu = Vector3d(0.2, 0.0, 0.4);
  m.n_neighbours = 1;
  m.neighbours[0] = LeaderInSlot(m.t_s);
  predicted.Step(m, a);
  raw.Step(m, b);
  CHECK(a.own_predicted);
  CHECK_FALSE(b.own_predicted);
  // No command sent before: the sample coasts 50 ms under damping alone.
  double psi = 0.0;
  Vector3d nu;
  REQUIRE(model.Predict(m.own_stamp_s, m.psi, m.nu, m.t_s, psi, nu));
  CHECK(psi > m.psi + 0.019);  // r ≈ 0.4 rad/s for 50 ms
  // The camera measures relative poses, so e_ψ is the same; the own heading
  // turns the offsets δ_j − δ_i (NED) into the body frame:
  //   e_p = −p_ij_b + R(ψ)ᵀ(δ_1 − δ_2), with ψ the heading used.
  CHECK(a.terms.e[2] == Approx(b.terms.e[2]));
  const Vector2d slot = kDelta1 - kDelta2;
  const Vector2d e_pred = -slot + Rot2(psi).transpose() * slot;
  const Vector2d e_raw = -slot + Rot2(m.psi).transpose() * slot;
  CHECK(a.terms.e.head<2>().isApprox(e_pred, 1e-9));
  CHECK(b.terms.e.head<2>().isApprox(e_raw, 1e-9));
  CHECK((e_pred - e_raw).norm() > 0.1);  // 20 mrad of 8.66 m: the check means something
  // A fresh sample (age 0) is used as it is, by both.
  OnboardController fresh_p(FollowerConfig());
  OnboardController fresh_r(c);
  Measurement f = At(10);
  f.psi = 0.3;
  f.n_neighbours = 1;
  f.neighbours[0] = LeaderInSlot(f.t_s);
  fresh_p.Step(f, a);
  fresh_r.Step(f, b);
  CHECK_FALSE(a.own_predicted);
  CHECK(a.terms.tau == b.terms.tau);
}

}  // namespace shoal
