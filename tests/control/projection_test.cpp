// SPDX-License-Identifier: Apache-2.0
// Tests of the projection operator (common/control/projection.hpp): the
// property of eq. 22 on random samples inside the ball and in the boundary
// layer, identity inside the ball, no outward component at the outer
// boundary, and the scalar form under Euler integration.

#include "control/projection.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

namespace shoal {
namespace {

using VectorXd = Eigen::VectorXd;

VectorXd RandomDirection(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  VectorXd v(n);
  for (int k = 0; k < n; ++k) v[k] = g(rng);
  return v.normalized();
}

TEST_CASE("ProjectionBound f is 0 on the ball and 1 on the outer radius", "[projection]") {
  const ProjectionBound b{2.0, 0.1};
  const Eigen::Vector3d on_ball(2.0, 0.0, 0.0);
  CHECK(b.F(on_ball) == Approx(0.0).margin(1e-15));
  CHECK(b.F(Eigen::Vector3d::Zero()) == Approx(-1.0 / 0.1));
  CHECK(b.OuterRadius() == Approx(2.0 * std::sqrt(1.1)));
  const Eigen::Vector3d outer(0.0, b.OuterRadius(), 0.0);
  CHECK(b.F(outer) == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("Projection property eq. 22 holds on random samples", "[projection][eq22]") {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 10;
  int modified = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const ProjectionBound b{0.5 + 4.0 * unit(rng), 0.05 + 0.5 * unit(rng)};
    // Half inside the ball, half in the boundary layer θ_M < ‖θ‖ ≤ θ_M√(1+ε).
    const double radius = trial % 2 == 0
                              ? b.theta_max * unit(rng)
                              : b.theta_max + (b.OuterRadius() - b.theta_max) * unit(rng);
    const VectorXd theta = radius * RandomDirection(rng, n);
    VectorXd y(n);
    for (int k = 0; k < n; ++k) y[k] = 10.0 * g(rng);
    const VectorXd theta_star = b.theta_max * unit(rng) * RandomDirection(rng, n);

    const VectorXd pr = Project(theta, y, b);
    const double lhs = (theta - theta_star).dot(pr - y);
    INFO("trial " << trial << " |theta| " << theta.norm() << " f " << b.F(theta));
    REQUIRE(lhs <= 1e-12);
    if ((pr - y).norm() > 0.0) ++modified;
    // Pr only removes a component along θ: Pr − y ∥ θ.
    const VectorXd d = pr - y;
    REQUIRE((d - theta * (theta.dot(d) / theta.squaredNorm())).norm() <= 1e-12 * (1 + y.norm()));
  }
  // The boundary-layer half with θᵀy > 0 (about a quarter of all samples) was projected.
  CHECK(modified > 1000);
}

TEST_CASE("Projection is the identity inside the ball", "[projection]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const ProjectionBound b{3.0, 0.1};
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector3d theta = b.theta_max * unit(rng) * RandomDirection(rng, 3);
    const Eigen::Vector3d y = 5.0 * RandomDirection(rng, 3);
    const Eigen::Vector3d pr = Project(theta, y, b);
    REQUIRE(pr == y);
  }
}

TEST_CASE("Projection at the outer boundary has no outward component", "[projection]") {
  const ProjectionBound b{2.0, 0.1};
  std::mt19937 rng(99);
  for (int trial = 0; trial < 1000; ++trial) {
    const VectorXd theta = b.OuterRadius() * RandomDirection(rng, 6);  // f = 1
    VectorXd y = 3.0 * RandomDirection(rng, 6);
    if (theta.dot(y) < 0.0) y = -y;  // outward drive
    const VectorXd pr = Project(theta, y, b);
    REQUIRE(theta.dot(pr) <= 1e-12);
    REQUIRE(theta.dot(pr) == Approx(0.0).margin(1e-12));
    // An inward drive is left alone.
    const VectorXd pr_in = Project(theta, VectorXd(-y), b);
    REQUIRE(pr_in == -y);
  }
}

TEST_CASE("Projection in the boundary layer scales the outward part by 1 - f", "[projection]") {
  const ProjectionBound b{1.0, 0.2};
  const double r = 0.5 * (b.theta_max + b.OuterRadius());
  const Eigen::Vector2d theta(r, 0.0);
  const Eigen::Vector2d y(2.0, 3.0);
  const double f = b.F(theta);
  REQUIRE(f > 0.0);
  REQUIRE(f < 1.0);
  const Eigen::Vector2d pr = Project(theta, y, b);
  CHECK(pr.x() == Approx(2.0 * (1.0 - f)));
  CHECK(pr.y() == Approx(3.0));
  // Beyond the outer radius (f > 1) the outward drive is reversed: pulled back in.
  const Eigen::Vector2d far(2.0, 0.0);
  CHECK(Project(far, y, b).x() < 0.0);
}

TEST_CASE("ProjectScalar keeps c in bounds under Euler with a large drive", "[projection]") {
  const double lo = 1.0, hi = 2.0, eps = 0.1;
  // Inside the inner interval it is the identity.
  CHECK(ProjectScalar(1.5, 3.0, lo, hi, eps) == 3.0);
  CHECK(ProjectScalar(1.5, -3.0, lo, hi, eps) == -3.0);
  // At the ends of [lo, hi] (f = 1) an outward drive vanishes, an inward one stays.
  CHECK(ProjectScalar(hi, 50.0, lo, hi, eps) == Approx(0.0).margin(1e-12));
  CHECK(ProjectScalar(lo, -50.0, lo, hi, eps) == Approx(0.0).margin(1e-12));
  CHECK(ProjectScalar(hi, -50.0, lo, hi, eps) == -50.0);
  CHECK(ProjectScalar(lo, 50.0, lo, hi, eps) == 50.0);
  // Degenerate interval: no motion.
  CHECK(ProjectScalar(1.0, 5.0, 1.0, 1.0, eps) == 0.0);

  // Euler c += dt·Pr(c, y): the step dt·y·2(1+ε)/(ε·half) = 0.44 is below 1,
  // so the discrete map approaches hi monotonically without overshoot.
  for (const double sign : {1.0, -1.0}) {
    double c = 1.5;
    const double y = sign * 100.0, dt = 1e-4;
    double prev = c;
    for (int k = 0; k < 20000; ++k) {
      c += dt * ProjectScalar(c, y, lo, hi, eps);
      REQUIRE(c >= lo);
      REQUIRE(c <= hi);
      REQUIRE(sign * (c - prev) >= 0.0);
      prev = c;
    }
    CHECK(c == Approx(sign > 0 ? hi : lo).margin(1e-6));
  }
}

}  // namespace
}  // namespace shoal
