// SPDX-License-Identifier: Apache-2.0
// Tests of the robust term (common/control/robust_term.hpp, eq. 23–24): zero
// at S = 0, the integration and saturation of S, the direction and size of
// u_R, and the boundary-layer floor that keeps it finite for large t.

#include "control/robust_term.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>

namespace shoal {
namespace {

TEST_CASE("RobustTerm output is zero while S = 0", "[robust][eq23]") {
  const RobustTerm r(0.01, 0.5, 0.05);
  CHECK(r.value() == 0.0);
  CHECK(r.Output(Vector3d(10, -20, 3), 0.0).norm() == 0.0);
  CHECK(r.Output(Vector3d(10, -20, 3), 100.0).norm() == 0.0);
  CHECK(r.Output(Vector3d::Zero(), 100.0).norm() == 0.0);
}

TEST_CASE("RobustTerm S integrates Gamma_S |y| dt and saturates at S_max", "[robust][eq24]") {
  RobustTerm r(0.01, 0.5, 0.05);
  const Vector3d y(3, 0, 4);  // ‖y‖ = 5
  r.Update(y, 0.01);
  CHECK(r.value() == Approx(0.01 * 5.0 * 0.01).epsilon(1e-15));
  for (int k = 1; k < 100; ++k) r.Update(y, 0.01);
  CHECK(r.value() == Approx(100 * 0.01 * 5.0 * 0.01).epsilon(1e-12));  // 0.05
  double prev = r.value();
  for (int k = 0; k < 100000; ++k) {
    r.Update(y, 0.01);
    REQUIRE(r.value() >= prev);
    REQUIRE(r.value() <= 0.5);
    prev = r.value();
  }
  CHECK(r.value() == 0.5);
  // Zero error: S stays.
  RobustTerm z(0.01, 0.5, 0.05);
  z.set_value(0.2);
  z.Update(Vector3d::Zero(), 0.01);
  CHECK(z.value() == 0.2);
  // set_value clamps to [0, S_max]; Reset returns to 0.
  z.set_value(3.0);
  CHECK(z.value() == 0.5);
  z.set_value(-1.0);
  CHECK(z.value() == 0.0);
  z.set_value(0.3);
  z.Reset();
  CHECK(z.value() == 0.0);
}

TEST_CASE("RobustTerm output is parallel to B^T P e with magnitude below S", "[robust][eq23]") {
  RobustTerm r(0.01, 0.5, 0.05);
  r.set_value(0.4);
  for (const Vector3d& y : {Vector3d(1, 0, 0), Vector3d(-3, 2, 0.5), Vector3d(1e-3, 1e-3, 0),
                            Vector3d(100, -200, 50)}) {
    for (double t : {0.0, 1.0, 10.0, 1000.0}) {
      const Vector3d u = r.Output(y, t);
      INFO("y " << y.transpose() << " t " << t);
      // Same direction: u = g·y with g > 0.
      CHECK(u.cross(y).norm() <= 1e-12 * u.norm() * y.norm() + 1e-300);
      CHECK(u.dot(y) > 0.0);
      CHECK(u.norm() < 0.4);
      // Known value: S²‖y‖ / (S‖y‖ + max(e^{−t}, floor)).
      const double den = 0.4 * y.norm() + std::max(std::exp(-t), 0.05);
      CHECK(u.norm() == Approx(0.16 * y.norm() / den).epsilon(1e-13));
    }
  }
  // For large errors it tends to S·sign(y).
  const Vector3d big(1e6, 0, 0);
  CHECK(r.Output(big, 1000.0).x() == Approx(0.4).epsilon(1e-6));
}

TEST_CASE("RobustTerm floor: at t = 100 the gain is S^2 / floor, finite", "[robust][eq23]") {
  RobustTerm r(0.01, 0.5, 0.05);
  r.set_value(0.5);
  const Vector3d tiny(1e-12, -2e-12, 0);
  const Vector3d u = r.Output(tiny, 100.0);  // e^{−100} ≈ 4e-44 ≪ floor
  REQUIRE(u.allFinite());
  const double gain = 0.25 / 0.05;  // S² / floor = 5
  CHECK(u.x() == Approx(gain * tiny.x()).epsilon(1e-9));
  CHECK(u.y() == Approx(gain * tiny.y()).epsilon(1e-9));
  // Exactly zero error at a late time: zero, not NaN.
  const Vector3d zero = r.Output(Vector3d::Zero(), 1e6);
  REQUIRE(zero.allFinite());
  CHECK(zero.norm() == 0.0);
  // Early on the e^{−t} term dominates the floor: at t = 0 the gain is S²/1.
  CHECK(r.Output(tiny, 0.0).x() == Approx(0.25 * tiny.x()).epsilon(1e-9));
}

}  // namespace
}  // namespace shoal
