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

TEST_CASE("HoldReference with the own path, and followers ignore it",
          "[onboard][faults]") {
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

}  // namespace
}  // namespace shoal
