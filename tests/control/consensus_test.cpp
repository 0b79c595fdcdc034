// SPDX-License-Identifier: Apache-2.0
// Tests of the consensus term (common/control/consensus.hpp): the error of
// eq. 12 at known configurations (including the body-frame rotation and the
// heading wrap), the gains of eq. 35, and the adaptive coupling of eq. 14.

#include "control/consensus.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace shoal {
namespace {

constexpr double kPi = std::numbers::pi;

ConsensusLink Link(const Vector2d& p_n, const Vector2d& delta_j) {
  ConsensusLink l;
  l.rel.p_n = p_n;
  l.delta_j = delta_j;
  return l;
}

TEST_CASE("ConsensusError is zero in formation", "[consensus][eq12]") {
  // Drone j 10 m north of i, δ_j − δ_i = (10, 0): exactly in formation.
  const std::array<ConsensusLink, 1> links{Link({10, 0}, {10, 0})};
  const Vector6d e = ConsensusError(0.0, Vector2d::Zero(), links);
  CHECK(e.norm() == 0.0);
  // Also zero with the offsets shifted together (only differences matter).
  const std::array<ConsensusLink, 1> shifted{Link({10, 0}, {13, -2})};
  CHECK(ConsensusError(0.0, Vector2d(3, -2), shifted).norm() == Approx(0.0).margin(1e-14));
}

TEST_CASE("ConsensusError known answers for position errors", "[consensus][eq12]") {
  SECTION("heading north: 1 m short of the slot gives e_x = -1") {
    // j is 11 m north but should be 10 m: i is 1 m behind, e = x_i − δ_i − (x_j − δ_j).
    const std::array<ConsensusLink, 1> links{Link({11, 0}, {10, 0})};
    const Vector6d e = ConsensusError(0.0, Vector2d::Zero(), links);
    CHECK(e[0] == Approx(-1.0));
    CHECK(e[1] == Approx(0.0).margin(1e-15));
    CHECK(e.tail<4>().norm() == 0.0);
  }
  SECTION("heading east: the NED error is rotated into the body frame") {
    // NED error (−1, 0), i.e. 1 m to the south; heading east, south is starboard.
    const std::array<ConsensusLink, 1> links{Link({11, 0}, {10, 0})};
    const Vector6d e = ConsensusError(kPi / 2, Vector2d::Zero(), links);
    CHECK(e[0] == Approx(0.0).margin(1e-15));
    CHECK(e[1] == Approx(1.0));
  }
  SECTION("arbitrary heading: e_body = R(psi)^T e_ned") {
    const std::array<ConsensusLink, 1> links{Link({3, 4}, {1, 1})};
    const double psi = 0.7;
    const Vector2d e_ned = -Vector2d(3, 4) + Vector2d(1, 1) - Vector2d(0.5, -0.5);
    const Vector6d e = ConsensusError(psi, Vector2d(0.5, -0.5), links);
    const Vector2d e_body = Rot2(psi).transpose() * e_ned;
    CHECK(e[0] == Approx(e_body.x()));
    CHECK(e[1] == Approx(e_body.y()));
    CHECK(e.head<2>().norm() == Approx(e_ned.norm()));
  }
  SECTION("links are summed with their weights a_ij") {
    std::vector<ConsensusLink> links{Link({11, 0}, {10, 0}), Link({0, -4}, {0, -5})};
    links[1].a = 2.0;
    // (−1, 0) + 2·(0, −1) = (−1, −2)
    const Vector6d e = ConsensusError(0.0, Vector2d::Zero(), links);
    CHECK(e[0] == Approx(-1.0));
    CHECK(e[1] == Approx(-2.0));
    links[0].a = 0.0;
    CHECK(ConsensusError(0.0, Vector2d::Zero(), links)[0] == Approx(0.0).margin(1e-15));
  }
  SECTION("no links: zero error") {
    const std::vector<ConsensusLink> none;
    CHECK(ConsensusError(1.0, Vector2d(5, 5), none).norm() == 0.0);
  }
}

TEST_CASE("ConsensusError velocity and yaw parts", "[consensus][eq12]") {
  ConsensusLink l;
  l.rel.v_n = Vector2d(0.2, 0.0);  // j moves 0.2 m/s faster to the north
  l.rel.psi = 0.3;
  l.rel.r = -0.05;
  const std::array<ConsensusLink, 1> links{l};
  SECTION("heading north") {
    const Vector6d e = ConsensusError(0.0, Vector2d::Zero(), links);
    CHECK(e[2] == Approx(-0.3));
    CHECK(e[3] == Approx(-0.2));
    CHECK(e[4] == Approx(0.0).margin(1e-15));
    CHECK(e[5] == Approx(0.05));
    CHECK(e.head<2>().norm() == 0.0);
  }
  SECTION("heading east: velocity error rotated like the position error") {
    const Vector6d e = ConsensusError(kPi / 2, Vector2d::Zero(), links);
    CHECK(e[3] == Approx(0.0).margin(1e-15));
    CHECK(e[4] == Approx(0.2));
    CHECK(e[2] == Approx(-0.3));  // heading and yaw-rate errors do not rotate
    CHECK(e[5] == Approx(0.05));
  }
}

TEST_CASE("ConsensusError wraps the heading difference", "[consensus][eq12]") {
  // ψ_i = 3.1, ψ_j = −3.1: the raw difference −6.2 is a turn of only 0.083 rad.
  ConsensusLink l;
  l.rel.psi = -3.1 - 3.1;
  const std::array<ConsensusLink, 1> links{l};
  const Vector6d e = ConsensusError(3.1, Vector2d::Zero(), links);
  CHECK(std::abs(e[2]) < 0.1);
  CHECK(e[2] == Approx(-(2.0 * kPi - 6.2)));
}

TEST_CASE("ComputeConsensusGains reproduces eq. 35", "[consensus][paper]") {
  const ConsensusGains g = ComputeConsensusGains(Vector3d(12.81, 20.01, 0.12), Vector6d::Ones());
  Matrix36d k35;
  k35 << -1, 0, 0, -5.1595, 0, 0,  //
      0, -1, 0, 0, -6.4047, 0,     //
      0, 0, -1, 0, 0, -1.1136;
  CHECK((g.K - k35).cwiseAbs().maxCoeff() < 5e-5);
  CHECK((g.K + g.B.transpose() * g.P).norm() < 1e-14);
  // B = [0; M⁻¹]: 1/20.01 = 0.0500 (the paper's 0.0050 is a typo).
  CHECK(g.B.topRows<3>().norm() == 0.0);
  CHECK(g.B(3, 0) == Approx(1.0 / 12.81));
  CHECK(g.B(4, 1) == Approx(0.049975).epsilon(1e-4));
  CHECK(g.B(5, 2) == Approx(1.0 / 0.12));
  CHECK(g.P(3, 3) == Approx(66.0926).margin(5e-5));
  // Per axis the gains are K = −(√q_p, √(q_v + 2m√q_p)); with q_p = 4 in surge:
  Vector6d q = Vector6d::Ones();
  q[0] = 4.0;
  const ConsensusGains g4 = ComputeConsensusGains(Vector3d(12.81, 20.01, 0.12), q);
  CHECK(g4.K(0, 0) == Approx(-2.0).epsilon(1e-10));
  CHECK(g4.K(0, 3) == Approx(-std::sqrt(1.0 + 2.0 * 12.81 * 2.0)).epsilon(1e-10));
  CHECK(g4.K(1, 1) == Approx(-1.0).epsilon(1e-10));  // other axes unchanged
  CHECK(g4.K(1, 4) == Approx(-6.404685784642366).epsilon(1e-10));
}

TEST_CASE("ComputeConsensusGains rejects bad masses", "[consensus][bad-input]") {
  CHECK_THROWS_AS(ComputeConsensusGains(Vector3d(0.0, 1, 1), Vector6d::Ones()),
                  std::invalid_argument);
  CHECK_THROWS_AS(ComputeConsensusGains(Vector3d(1, -2.0, 1), Vector6d::Ones()),
                  std::invalid_argument);
  CHECK_THROWS_AS(ComputeConsensusGains(Vector3d(1, 1, std::numeric_limits<double>::quiet_NaN()),
                                        Vector6d::Ones()),
                  std::invalid_argument);
}

TEST_CASE("AdaptiveCoupling: constant at zero error, grows with error, bounded",
          "[consensus][eq14]") {
  SECTION("zero error keeps c") {
    AdaptiveCoupling c(0.002, 1.3, 1.0, 2.0);
    for (int k = 0; k < 1000; ++k) c.Update(Vector3d::Zero(), 0.01);
    CHECK(c.value() == 1.3);
  }
  SECTION("first step is Gamma_c·|B^T P e|^2·dt inside the bounds") {
    AdaptiveCoupling c(0.002, 1.0, 1.0, 2.0);
    c.Update(Vector3d(3, 0, 4), 0.01);
    CHECK(c.value() == Approx(1.0 + 0.002 * 25.0 * 0.01).epsilon(1e-15));
  }
  SECTION("grows monotonically and stays between c_min and c_max under a large drive") {
    AdaptiveCoupling c(0.002, 1.0, 1.0, 2.0);
    double prev = c.value();
    for (int k = 0; k < 20000; ++k) {
      c.Update(Vector3d(300, -200, 100), 0.01);  // huge errors: Euler step far too big
      // Non-decreasing up to rounding at c_max (f = 1 ± 1 ulp times a huge drive).
      REQUIRE(c.value() >= prev - 1e-12);
      REQUIRE(c.value() >= 1.0);
      REQUIRE(c.value() <= 2.0);
      prev = c.value();
    }
    CHECK(c.value() > 1.9);
  }
  SECTION("moderate drive converges towards c_max without overshoot") {
    AdaptiveCoupling c(0.002, 1.0, 1.0, 2.0);
    for (int k = 0; k < 100000; ++k) {
      c.Update(Vector3d(10, 0, 0), 0.01);
      REQUIRE(c.value() <= 2.0);
    }
    CHECK(c.value() == Approx(2.0).margin(1e-3));
  }
  SECTION("Reset and set_value") {
    AdaptiveCoupling c(0.002, 1.2, 1.0, 2.0);
    c.Update(Vector3d(5, 5, 5), 0.01);
    CHECK(c.value() > 1.2);
    c.Reset();
    CHECK(c.value() == 1.2);
    c.set_value(5.0);
    CHECK(c.value() == 2.0);
    c.set_value(0.0);
    CHECK(c.value() == 1.0);
  }
}

}  // namespace
}  // namespace shoal
