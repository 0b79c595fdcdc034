// SPDX-License-Identifier: Apache-2.0
// Tests of the DANNC composition (common/control/dannc_controller.hpp, eq.
// 28): zero in formation, u_C = c·K·e, each term equal to its unit, the sum
// u_C − u_NN − u_R + u_CA, and invalid input leaving the state untouched.

#include "control/dannc_controller.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace shoal {
namespace {

const Vector3d kMass(12.81, 20.01, 0.12);
constexpr double kDt = 0.01;

DanncController MakeController() {
  return DanncController(ControllerParams{}, CollisionAvoidanceParams{}, kMass);
}

/// Random links and neighbours for drone i (fixed-capacity storage).
struct RandomInput {
  std::array<ConsensusLink, 2> links;
  std::array<Vector2d, 2> neighbours;
  ControllerInput in;

  explicit RandomInput(std::mt19937& rng, double t) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (ConsensusLink& l : links) {
      l.rel.p_n = Vector2d(8 * u(rng), 8 * u(rng));
      l.rel.psi = 2 * u(rng);
      l.rel.v_n = Vector2d(0.3 * u(rng), 0.3 * u(rng));
      l.rel.r = 0.2 * u(rng);
      l.delta_j = Vector2d(5 * u(rng), 5 * u(rng));
    }
    // Neighbours 2–6 m away: inside the avoidance band.
    for (Vector2d& n : neighbours) {
      const double a = 3.2 * u(rng), d = 4.0 + 2.0 * u(rng);
      n = d * Vector2d(std::cos(a), std::sin(a));
    }
    in.t_s = t;
    in.psi = 3 * u(rng);
    in.nu = Vector3d(0.3 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
    in.delta_i = Vector2d(5 * u(rng), 5 * u(rng));
    in.links = links;
    in.neighbours_b = neighbours;
    in.formation_scale = 1.0;
  }
};

TEST_CASE("DanncController gains are eq. 35", "[dannc][paper]") {
  const DanncController c = MakeController();
  Matrix36d k35;
  k35 << -1, 0, 0, -5.1595, 0, 0,  //
      0, -1, 0, 0, -6.4047, 0,     //
      0, 0, -1, 0, 0, -1.1136;
  CHECK((c.gains().K - k35).cwiseAbs().maxCoeff() < 5e-5);
  CHECK(c.coupling() == ControllerParams{}.c0);
  CHECK(c.network().WeightNorm() == 0.0);
  CHECK(c.robust_gain() == 0.0);
}

TEST_CASE("DanncController: zero error and zero velocity give zero force", "[dannc]") {
  DanncController c = MakeController();
  ConsensusLink l;
  l.rel.p_n = Vector2d(-8.660254, 5);  // exactly at the slot
  l.delta_j = Vector2d(0, 5);
  const std::array<ConsensusLink, 1> links{l};
  const std::array<Vector2d, 1> far{Vector2d(10, 0)};  // beyond D_out
  ControllerInput in;
  in.delta_i = Vector2d(8.660254, 0);
  in.links = links;
  in.neighbours_b = far;
  ControlTerms out;
  REQUIRE(c.Step(in, kDt, out) == StepStatus::kOk);
  CHECK(out.e.norm() < 1e-14);
  CHECK(out.tau.norm() < 1e-12);
  CHECK(out.u_c.norm() < 1e-12);
  CHECK(out.u_nn.norm() == 0.0);
  CHECK(out.u_r.norm() == 0.0);
  CHECK(out.u_ca.norm() == 0.0);
  CHECK(out.c == ControllerParams{}.c0);
  CHECK(out.w_norm < 1e-12);
  CHECK(out.s < 1e-12);
}

TEST_CASE("DanncController: u_C = c K e, and it pulls towards the slot", "[dannc][eq13]") {
  DanncController c = MakeController();
  std::mt19937 rng(13);
  for (int step = 0; step < 200; ++step) {
    RandomInput r(rng, step * kDt);
    const double c_before = c.coupling();
    ControlTerms out;
    REQUIRE(c.Step(r.in, kDt, out) == StepStatus::kOk);
    const Vector3d expected = c_before * (c.gains().K * out.e);
    REQUIRE((out.u_c - expected).norm() <= 1e-12 * (1.0 + expected.norm()));
    REQUIRE((out.e - ConsensusError(r.in.psi, r.in.delta_i, r.in.links)).norm() < 1e-12);
  }
  // Drone ahead of its slot in surge (e_x > 0): the consensus force pushes back.
  DanncController fresh = MakeController();
  ConsensusLink l;
  l.rel.p_n = Vector2d(-2, 0);  // the reference is 2 m astern (heading north)
  const std::array<ConsensusLink, 1> links{l};
  ControllerInput in;
  in.links = links;
  ControlTerms out;
  REQUIRE(fresh.Step(in, kDt, out) == StepStatus::kOk);
  CHECK(out.e[0] == Approx(2.0));
  CHECK(out.u_c[0] == Approx(-2.0).epsilon(1e-4));  // c0 = 1, K(0,0) = −1
  CHECK(out.u_c[1] == Approx(0.0).margin(1e-12));
}

TEST_CASE("DanncController: tau = u_C - u_NN - u_R + u_CA, each term from its unit",
          "[dannc][eq28]") {
  const ControllerParams params;
  const CollisionAvoidanceParams ca;
  DanncController c(params, ca, kMass);
  // Shadow units fed with the same signals, to check each term independently.
  NeuralNetworkTerm nn(params.basis, params.gamma_w, params.w_bound, params.w_epsilon);
  RobustTerm robust(params.gamma_s, params.s_max, params.robust_floor);
  std::mt19937 rng(28);
  int nonzero_terms = 0;
  for (int step = 0; step < 500; ++step) {
    RandomInput r(rng, step * kDt);
    ControlTerms out;
    REQUIRE(c.Step(r.in, kDt, out) == StepStatus::kOk);
    INFO("step " << step);
    REQUIRE((out.tau - (out.u_c - out.u_nn - out.u_r + out.u_ca)).norm() < 1e-12);

    const Vector3d btpe = c.gains().B.transpose() * c.gains().P * out.e;
    Vector6d x;
    x << out.e.head<3>(), r.in.nu;
    REQUIRE((out.u_nn - nn.Output(x)).norm() < 1e-12);
    REQUIRE((out.u_r - robust.Output(btpe, r.in.t_s)).norm() < 1e-12);
    REQUIRE((out.u_ca - CollisionAvoidanceForce(r.in.neighbours_b, ca, 1.0)).norm() < 1e-12);
    nn.Update(x, btpe, kDt);
    robust.Update(btpe, kDt);
    REQUIRE(out.w_norm == Approx(nn.WeightNorm()).epsilon(1e-12));
    REQUIRE(out.s == Approx(robust.value()).epsilon(1e-12));
    REQUIRE(out.c == c.coupling());
    if (out.u_nn.norm() > 1e-3 && out.u_r.norm() > 1e-3 && out.u_ca.norm() > 1e-3) ++nonzero_terms;
  }
  CHECK(nonzero_terms > 100);  // the composition was exercised with all terms active
}

TEST_CASE("DanncController: non-finite input is rejected without touching the state",
          "[dannc][bad-input]") {
  DanncController c = MakeController();
  std::mt19937 rng(5);
  for (int step = 0; step < 100; ++step) {
    RandomInput r(rng, step * kDt);
    ControlTerms out;
    REQUIRE(c.Step(r.in, kDt, out) == StepStatus::kOk);
  }
  const double c_before = c.coupling();
  const WeightMatrix w_before = c.network().weights();
  const double s_before = c.robust_gain();
  REQUIRE(c_before > ControllerParams{}.c0);
  REQUIRE(s_before > 0.0);
  REQUIRE(c.network().WeightNorm() > 0.0);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int which = 0; which < 9; ++which) {
    RandomInput r(rng, 1.0);
    double dt = kDt;
    switch (which) {
      case 0:
        r.in.psi = nan;
        break;
      case 1:
        r.in.nu[2] = nan;
        break;
      case 2:
        r.in.t_s = inf;
        break;
      case 3:
        r.in.delta_i[0] = nan;
        break;
      case 4:
        r.links[1].rel.p_n[1] = nan;
        break;
      case 5:
        r.links[0].rel.r = inf;
        break;
      case 6:
        r.neighbours[0][0] = nan;
        break;
      case 7:
        r.in.formation_scale = nan;
        break;
      default:
        dt = 0.0;
        break;  // a non-positive period is invalid too
    }
    INFO("case " << which);
    ControlTerms out;
    out.tau = Vector3d(1, 2, 3);
    CHECK(c.Step(r.in, dt, out) == StepStatus::kInvalidInput);
    CHECK(out.tau == Vector3d::Zero());
    CHECK(out.u_c == Vector3d::Zero());
    CHECK(out.c == c_before);
    CHECK(out.s == s_before);
    CHECK(c.coupling() == c_before);
    CHECK(c.network().weights() == w_before);
    CHECK(c.robust_gain() == s_before);
  }
}

TEST_CASE("DanncController: Reset restores c0, W = 0, S = 0", "[dannc]") {
  DanncController c = MakeController();
  std::mt19937 rng(9);
  for (int step = 0; step < 50; ++step) {
    RandomInput r(rng, step * kDt);
    ControlTerms out;
    c.Step(r.in, kDt, out);
  }
  c.Reset();
  CHECK(c.coupling() == ControllerParams{}.c0);
  CHECK(c.network().WeightNorm() == 0.0);
  CHECK(c.robust_gain() == 0.0);
}

TEST_CASE("DanncController validates its parameters", "[dannc][bad-input]") {
  ControllerParams bad;
  bad.c_max = 0.5;  // below c_min
  CHECK_THROWS_AS(DanncController(bad, CollisionAvoidanceParams{}, kMass), std::invalid_argument);
  CollisionAvoidanceParams bad_ca;
  bad_ca.d_out = 3.0;  // below d_in
  CHECK_THROWS_AS(DanncController(ControllerParams{}, bad_ca, kMass), std::invalid_argument);
  CHECK_THROWS_AS(
      DanncController(ControllerParams{}, CollisionAvoidanceParams{}, Vector3d(12.81, 0.0, 0.12)),
      std::invalid_argument);
}

}  // namespace
}  // namespace shoal
