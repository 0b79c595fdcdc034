// SPDX-License-Identifier: Apache-2.0
// Tests of the repulsive potential (common/control/collision_avoidance.hpp,
// eq. 26–27): continuity of phi at the band edges, its sign and support, the
// paper's maximum 1/(2√σ), the potential as the integral of phi, and the
// force's direction, disabling and band scaling.

#include "control/collision_avoidance.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

namespace shoal {
namespace {

constexpr double kDin = 4.0, kDout = 7.0, kSigma = 3.0;

double Phi(double d) { return RepulsionPhi(d, kDin, kDout, kSigma); }

TEST_CASE("RepulsionPhi is continuous at d_in and D_out", "[collision][eq26]") {
  const double h = 1e-10;
  CHECK(Phi(kDin - h) == Approx(Phi(kDin + h)).margin(1e-9));
  CHECK(Phi(kDin) == Approx(-kDin / (kSigma + kDin * kDin)).epsilon(1e-14));
  CHECK(Phi(kDout - h) == Approx(Phi(kDout + h)).margin(1e-9));
  CHECK(Phi(kDout) == Approx(0.0).margin(1e-15));
  // Also smooth (C¹) at d_in: one-sided slopes agree.
  const double s = 1e-6;
  const double left = (Phi(kDin) - Phi(kDin - s)) / s;
  const double right = (Phi(kDin + s) - Phi(kDin)) / s;
  CHECK(left == Approx(right).margin(1e-5));
}

TEST_CASE("RepulsionPhi support and sign", "[collision][eq26]") {
  CHECK(Phi(0.0) == 0.0);
  CHECK(Phi(-1.0) == 0.0);
  CHECK(Phi(kDout + 1e-9) == 0.0);
  CHECK(Phi(10.0) == 0.0);
  CHECK(Phi(1e6) == 0.0);
  for (double d = 0.001; d < kDout - 1e-3; d += 0.001) {
    INFO("d " << d);
    REQUIRE(Phi(d) < 0.0);
  }
  // Inside d_in it is the plain −d/(σ + d²).
  CHECK(Phi(2.0) == Approx(-2.0 / 7.0));
  // Midway through the band the cosine factor is 1/2.
  CHECK(Phi(5.5) == Approx(-0.5 * 5.5 / (kSigma + 5.5 * 5.5)).epsilon(1e-14));
}

TEST_CASE("RepulsionPhi maximum is 1/(2 sqrt(sigma)) at d = sqrt(sigma)", "[collision][paper]") {
  double best = 0.0, at = 0.0;
  for (double d = 1e-4; d < kDout; d += 1e-4) {
    if (std::abs(Phi(d)) > best) {
      best = std::abs(Phi(d));
      at = d;
    }
  }
  CHECK(best == Approx(1.0 / (2.0 * std::sqrt(3.0))).epsilon(1e-7));  // 0.2887 N per unit gain
  CHECK(best == Approx(0.2887).margin(1e-4));
  CHECK(at == Approx(std::sqrt(3.0)).margin(2e-4));
}

TEST_CASE("RepulsionPotential is the integral of phi", "[collision][eq26]") {
  CHECK(RepulsionPotential(kDout, kDin, kDout, kSigma) == 0.0);
  CHECK(RepulsionPotential(9.0, kDin, kDout, kSigma) == 0.0);
  const double h = 1e-3;
  for (double d : {1.0, 2.5, 3.9, 4.5, 6.0, 6.9}) {
    INFO("d " << d);
    const double dpsi = (RepulsionPotential(d + h, kDin, kDout, kSigma) -
                         RepulsionPotential(d - h, kDin, kDout, kSigma)) /
                        (2 * h);
    CHECK(dpsi == Approx(Phi(d)).margin(1e-6));
    // ψ(d) = −∫_d^{D_out} phi > 0 and grows as the vehicles close in.
    CHECK(RepulsionPotential(d, kDin, kDout, kSigma) > 0.0);
    CHECK(RepulsionPotential(d - 0.5, kDin, kDout, kSigma) >
          RepulsionPotential(d, kDin, kDout, kSigma));
  }
  // Inside d_in the closed form is ½ ln((σ + d_in²)/(σ + d²)) + ψ(d_in).
  const double psi_in = RepulsionPotential(kDin, kDin, kDout, kSigma);
  CHECK(RepulsionPotential(1.0, kDin, kDout, kSigma) ==
        Approx(0.5 * std::log((kSigma + 16.0) / (kSigma + 1.0)) + psi_in).epsilon(1e-9));
}

TEST_CASE("CollisionAvoidanceForce pushes away from the neighbour", "[collision][eq27]") {
  CollisionAvoidanceParams p;  // gain 300
  SECTION("single neighbour inside the band") {
    for (const Vector2d& rel : {Vector2d(3, 0), Vector2d(0, -2), Vector2d(-3, 4), Vector2d(5, 1)}) {
      const std::array<Vector2d, 1> n{rel};
      const Vector3d f = CollisionAvoidanceForce(n, p, 1.0);
      INFO("rel " << rel.transpose());
      CHECK(f.head<2>().dot(rel) < 0.0);
      CHECK(f.head<2>().norm() == Approx(p.gain * std::abs(Phi(rel.norm()))).epsilon(1e-13));
      CHECK(std::abs(f.head<2>().normalized().dot(rel.normalized()) + 1.0) <
            1e-12);  // antiparallel
      CHECK(f[2] == 0.0);
    }
  }
  SECTION("disabled: zero") {
    p.enabled = false;
    const std::array<Vector2d, 1> n{Vector2d(2, 0)};
    CHECK(CollisionAvoidanceForce(n, p, 1.0).norm() == 0.0);
  }
  SECTION("beyond D_out: zero; coincident: skipped, no NaN") {
    const std::array<Vector2d, 3> n{Vector2d(7.01, 0), Vector2d(0, -10), Vector2d(0, 0)};
    const Vector3d f = CollisionAvoidanceForce(n, p, 1.0);
    CHECK(f.allFinite());
    CHECK(f.norm() == 0.0);
  }
  SECTION("symmetric neighbours cancel, forces add") {
    const std::vector<Vector2d> sym{Vector2d(3, 0), Vector2d(-3, 0)};
    CHECK(CollisionAvoidanceForce(sym, p, 1.0).norm() < 1e-12);
    const std::vector<Vector2d> two{Vector2d(3, 0), Vector2d(0, 3)};
    const std::array<Vector2d, 1> a{two[0]}, b{two[1]};
    CHECK((CollisionAvoidanceForce(two, p, 1.0) -
           (CollisionAvoidanceForce(a, p, 1.0) + CollisionAvoidanceForce(b, p, 1.0)))
              .norm() < 1e-12);
  }
  SECTION("scale shrinks the band") {
    const std::array<Vector2d, 1> n{Vector2d(5, 0)};
    CHECK(CollisionAvoidanceForce(n, p, 1.0).norm() > 0.0);
    // Scale 0.6 (the paper's passage): band (2.4, 4.2), 5 m is outside it.
    CHECK(CollisionAvoidanceForce(n, p, 0.6).norm() == 0.0);
    const std::array<Vector2d, 1> near{Vector2d(3, 0)};
    const Vector3d f = CollisionAvoidanceForce(near, p, 0.6);
    CHECK(f.x() == Approx(p.gain * RepulsionPhi(3.0, 2.4, 4.2, p.sigma)).epsilon(1e-13));
    CHECK(f.x() < 0.0);
  }
}

}  // namespace
}  // namespace shoal
