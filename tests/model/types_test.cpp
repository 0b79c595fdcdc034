// SPDX-License-Identifier: Apache-2.0
// Tests of the angle helpers in common/model/types.hpp: WrapAngle maps onto
// (−π, π] (edge cases at ±π and multiples of 2π), and the NED rotations take
// body-frame vectors to NED (heading clockwise from north).

#include "model/types.hpp"

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace shoal {
namespace {

constexpr double kPi = std::numbers::pi;

TEST_CASE("WrapAngle keeps angles already inside -pi < a <= pi", "[types][wrap]") {
  CHECK(WrapAngle(0.0) == 0.0);
  CHECK(WrapAngle(1.0) == Approx(1.0).margin(1e-15));
  CHECK(WrapAngle(-1.0) == Approx(-1.0).margin(1e-15));
  CHECK(WrapAngle(kPi / 2) == Approx(kPi / 2).margin(1e-15));
  CHECK(WrapAngle(-kPi / 2) == Approx(-kPi / 2).margin(1e-15));
}

TEST_CASE("WrapAngle edge cases at +-pi and multiples of 2 pi", "[types][wrap]") {
  // The interval is half-open: +pi stays, -pi maps to +pi.
  CHECK(WrapAngle(kPi) == Approx(kPi).margin(1e-15));
  CHECK(WrapAngle(-kPi) == Approx(kPi).margin(1e-15));
  CHECK(WrapAngle(3.0 * kPi) == Approx(kPi).margin(1e-12));
  CHECK(WrapAngle(-3.0 * kPi) == Approx(kPi).margin(1e-12));
  CHECK(WrapAngle(2.0 * kPi) == Approx(0.0).margin(1e-12));
  CHECK(WrapAngle(-2.0 * kPi) == Approx(0.0).margin(1e-12));
  // Just past the ends wraps to the other end.
  CHECK(WrapAngle(kPi + 1e-6) == Approx(-kPi + 1e-6).margin(1e-12));
  CHECK(WrapAngle(-kPi - 1e-6) == Approx(kPi - 1e-6).margin(1e-12));
  // Heading difference across the ±pi seam: 3.1 − (−3.1) = 6.2 is a small turn.
  CHECK(WrapAngle(3.1 - (-3.1)) == Approx(6.2 - 2.0 * kPi).margin(1e-12));
  CHECK(WrapAngle(7.0 * kPi / 2) == Approx(-kPi / 2).margin(1e-12));
}

TEST_CASE("WrapAngle result satisfies -pi < w <= pi and differs by a multiple of 2 pi",
          "[types][wrap]") {
  std::mt19937 rng(20200301);
  std::uniform_real_distribution<double> angle(-1000.0, 1000.0);
  for (int k = 0; k < 10000; ++k) {
    const double a = angle(rng);
    const double w = WrapAngle(a);
    REQUIRE(w > -kPi);
    REQUIRE(w <= kPi);
    const double turns = (a - w) / (2.0 * kPi);
    REQUIRE(turns == Approx(std::round(turns)).margin(1e-9));
    REQUIRE(std::remainder(a - w, 2.0 * kPi) == Approx(0.0).margin(1e-9));
  }
}

TEST_CASE("Rot2 and Rot3 take body vectors to NED", "[types][rotation]") {
  // Heading east (psi = pi/2): the bow (body x) points east, starboard (body y) south.
  const Matrix2d r = Rot2(kPi / 2);
  const Vector2d bow = r * Vector2d(1, 0);
  const Vector2d starboard = r * Vector2d(0, 1);
  CHECK(bow.x() == Approx(0.0).margin(1e-15));
  CHECK(bow.y() == Approx(1.0));
  CHECK(starboard.x() == Approx(-1.0));
  CHECK(starboard.y() == Approx(0.0).margin(1e-15));
  // Orthonormal with determinant +1.
  const Matrix2d r2 = Rot2(0.7);
  CHECK((r2.transpose() * r2 - Matrix2d::Identity()).norm() < 1e-15);
  CHECK(r2.determinant() == Approx(1.0));
  // Rot3 leaves the yaw rate alone.
  const Matrix3d j = Rot3(0.7);
  CHECK((j.topLeftCorner<2, 2>() - r2).norm() == 0.0);
  CHECK(j(2, 2) == 1.0);
  CHECK(j(0, 2) == 0.0);
  CHECK(j(2, 0) == 0.0);
}

TEST_CASE("AllFinite detects NaN and infinity", "[types]") {
  CHECK(AllFinite(Vector3d(1, 2, 3)));
  CHECK_FALSE(AllFinite(Vector3d(1, std::nan(""), 3)));
  CHECK_FALSE(AllFinite(Vector2d(std::numeric_limits<double>::infinity(), 0)));
}

}  // namespace
}  // namespace shoal
