// Tests of the on-board logic (common/control/onboard_controller.hpp): holding
// and dropping neighbour observations, rejecting non-finite ones, the leader's
// acoustic broadcasts and passage scale, the follower's rate-limited adoption
// of the leader's scale, and configuration validation.

#include "control/onboard_controller.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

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

}  // namespace
}  // namespace shoal
