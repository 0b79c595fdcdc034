// SPDX-License-Identifier: Apache-2.0
// Tests of the reference trajectory (common/control/reference_path.hpp): the
// paper's path with and without rounded corners, the arc geometry, constant
// speed and continuous heading along it, the hold at the end, and bad input.

#include "control/reference_path.hpp"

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
// The paper's waypoints (NED, m): east 6 m, north 30 m, west 6 m.
const std::array<Vector2d, 4> kPaperPath{Vector2d(0, 6), Vector2d(0, 12), Vector2d(30, 12),
                                         Vector2d(30, 6)};

TEST_CASE("ReferencePath length: sharp corners and rounded corners", "[reference]") {
  CHECK(ReferencePath(kPaperPath, 0.2, 0.0).length() == Approx(42.0).epsilon(1e-14));
  // Each 90° corner replaces 2R of straight line by an arc of πR/2.
  const double r = 2.0;
  CHECK(ReferencePath(kPaperPath, 0.2, r).length() ==
        Approx(42.0 - 2.0 * (2.0 * r - kPi * r / 2.0)).epsilon(1e-13));
  // A radius too big for the 6 m legs is reduced to fit half a leg (3 m).
  CHECK(ReferencePath(kPaperPath, 0.2, 10.0).length() ==
        Approx(42.0 - 2.0 * (2.0 * 3.0 - kPi * 3.0 / 2.0)).epsilon(1e-13));
  // Two points: one straight line; collinear points: no arc.
  const std::array<Vector2d, 2> two{Vector2d(0, 0), Vector2d(3, 4)};
  CHECK(ReferencePath(two, 1.0, 2.0).length() == Approx(5.0));
  const std::array<Vector2d, 3> straight{Vector2d(0, 0), Vector2d(5, 0), Vector2d(9, 0)};
  CHECK(ReferencePath(straight, 1.0, 2.0).length() == Approx(9.0));
  CHECK(ReferencePath(kPaperPath, 0.2, 2.0).speed() == 0.2);
}

TEST_CASE("ReferencePath starts at (0, 6) heading east", "[reference]") {
  const ReferencePath path(kPaperPath, 0.2, 2.0);
  const ReferenceState r0 = path.At(0.0);
  CHECK(r0.p_n.x() == Approx(0.0).margin(1e-15));
  CHECK(r0.p_n.y() == Approx(6.0));
  CHECK(r0.psi == Approx(kPi / 2));
  CHECK(r0.v_n.x() == Approx(0.0).margin(1e-15));
  CHECK(r0.v_n.y() == Approx(0.2));
  CHECK(r0.r == 0.0);
  CHECK(r0.s == 0.0);
  // Negative time holds the start (no motion before the mission).
  CHECK(path.At(-5.0).p_n.isApprox(r0.p_n));
}

TEST_CASE("ReferencePath corner arc geometry", "[reference]") {
  // First corner at (0, 12), radius 2: the arc runs from (0, 10) heading east
  // to (2, 12) heading north, a port turn about the centre (2, 10).
  const ReferencePath path(kPaperPath, 0.2, 2.0);
  Vector2d p;
  double psi, kappa;
  path.Geometry(4.0, p, psi, kappa);
  CHECK(p.x() == Approx(0.0).margin(1e-12));
  CHECK(p.y() == Approx(10.0));
  CHECK(psi == Approx(kPi / 2));
  path.Geometry(4.0 + kPi / 2.0, p, psi, kappa);  // arc midpoint
  CHECK(p.x() == Approx(2.0 - std::sqrt(2.0)));
  CHECK(p.y() == Approx(10.0 + std::sqrt(2.0)));
  CHECK(psi == Approx(kPi / 4));
  CHECK(kappa == Approx(-0.5));  // port turn: heading decreasing
  CHECK((p - Vector2d(2, 10)).norm() == Approx(2.0));
  path.Geometry(4.0 + kPi, p, psi, kappa);  // arc end
  CHECK(p.x() == Approx(2.0));
  CHECK(p.y() == Approx(12.0));
  CHECK(psi == Approx(0.0).margin(1e-12));
  // Heading rate on the arc is speed·κ.
  const ReferenceState on_arc = path.At((4.0 + kPi / 2.0) / 0.2);
  CHECK(on_arc.r == Approx(0.2 * -0.5));
  // Second leg heading north, last leg heading west.
  path.Geometry(20.0, p, psi, kappa);
  CHECK(psi == Approx(0.0).margin(1e-12));
  CHECK(kappa == 0.0);
  CHECK(p.y() == Approx(12.0));
  path.Geometry(path.length() - 1.0, p, psi, kappa);
  CHECK(psi == Approx(-kPi / 2));
  CHECK(p.x() == Approx(30.0));
  CHECK(p.y() == Approx(7.0));
}

TEST_CASE("ReferencePath: constant speed, continuous position and heading", "[reference]") {
  const double speed = 0.2, radius = 2.0, kappa_max = 1.0 / radius;
  const ReferencePath path(kPaperPath, speed, radius);
  const double dt = 0.05;
  const double t_end = path.length() / speed;
  ReferenceState prev = path.At(0.0);
  for (double t = dt; t < t_end - dt; t += dt) {
    const ReferenceState r = path.At(t);
    INFO("t " << t << " s " << r.s);
    REQUIRE(r.v_n.norm() == Approx(speed).epsilon(1e-12));
    REQUIRE(r.s == Approx(speed * t).epsilon(1e-12));
    // Velocity is along the heading.
    REQUIRE(std::abs(WrapAngle(std::atan2(r.v_n.y(), r.v_n.x()) - r.psi)) < 1e-12);
    const double step = (r.p_n - prev.p_n).norm();
    REQUIRE(step <= speed * dt + 1e-12);
    REQUIRE(step >= speed * dt * (1.0 - 1e-4));  // chord of an arc: barely shorter
    REQUIRE(std::abs(WrapAngle(r.psi - prev.psi)) <= speed * kappa_max * dt + 1e-12);
    REQUIRE(std::abs(r.r) <= speed * kappa_max + 1e-12);
    prev = r;
  }
}

TEST_CASE("ReferencePath holds still at the end", "[reference]") {
  const ReferencePath path(kPaperPath, 0.2, 2.0);
  const double t_end = path.length() / 0.2;
  for (double t : {t_end + 1e-6, t_end + 10.0, 1e6}) {
    const ReferenceState r = path.At(t);
    CHECK(r.p_n.x() == Approx(30.0));
    CHECK(r.p_n.y() == Approx(6.0));
    CHECK(r.psi == Approx(-kPi / 2));
    CHECK(r.v_n.norm() == 0.0);
    CHECK(r.r == 0.0);
    CHECK(r.s == Approx(path.length()));
  }
}

TEST_CASE("ReferencePath rejects bad input", "[reference][bad-input]") {
  using Catch::Matchers::Contains;
  const std::array<Vector2d, 1> one{Vector2d(0, 0)};
  CHECK_THROWS_AS(ReferencePath(one, 0.2, 2.0), std::invalid_argument);
  CHECK_THROWS_AS(ReferencePath(std::span<const Vector2d>(), 0.2, 2.0), std::invalid_argument);
  const std::array<Vector2d, 3> repeated{Vector2d(0, 0), Vector2d(5, 0), Vector2d(5, 0)};
  CHECK_THROWS_AS(ReferencePath(repeated, 0.2, 2.0), std::invalid_argument);
  CHECK_THROWS_WITH(ReferencePath(repeated, 0.2, 2.0), Contains("1 and 2"));
  CHECK_THROWS_AS(ReferencePath(kPaperPath, 0.0, 2.0), std::invalid_argument);
  CHECK_THROWS_WITH(ReferencePath(kPaperPath, 0.0, 2.0), Contains("speed"));
  CHECK_THROWS_AS(ReferencePath(kPaperPath, -0.2, 2.0), std::invalid_argument);
  CHECK_THROWS_AS(ReferencePath(kPaperPath, std::numeric_limits<double>::quiet_NaN(), 2.0),
                  std::invalid_argument);
  CHECK_THROWS_AS(ReferencePath(kPaperPath, 0.2, -1.0), std::invalid_argument);
  const std::array<Vector2d, 2> nan{Vector2d(0, 0),
                                    Vector2d(std::numeric_limits<double>::quiet_NaN(), 1)};
  CHECK_THROWS_AS(ReferencePath(nan, 0.2, 2.0), std::invalid_argument);
}

}  // namespace
}  // namespace shoal
