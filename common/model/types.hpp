// SPDX-License-Identifier: Apache-2.0
#pragma once
// Fixed-size Eigen aliases used across shoal, and small angle helpers.
//
// Conventions (SNAME / Fossen): eta = (x, y, psi) is the pose in a local NED
// frame (x north, y east, metres; psi heading, radians, clockwise from north
// seen from above). nu = (u, v, r) is the body-frame velocity (surge, sway in
// m/s, yaw rate in rad/s). tau = (X, Y, N) is the body-frame generalised force
// (N, N, N·m).

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace shoal {

using Vector2d = Eigen::Vector2d;
using Vector3d = Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix2d = Eigen::Matrix2d;
using Matrix3d = Eigen::Matrix3d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63d = Eigen::Matrix<double, 6, 3>;
using Matrix36d = Eigen::Matrix<double, 3, 6>;

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a <= 0.0) a += kTwoPi;
  return a - std::numbers::pi;
}

/// Planar rotation R(psi) taking body-frame vectors to NED: v_n = R(psi) v_b.
inline Matrix2d Rot2(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Matrix2d r;
  r << c, -s, s, c;
  return r;
}

/// 3-DOF kinematic rotation J(eta) = R(psi) (paper eq. 2 in the horizontal
/// plane): eta_dot = R(psi) nu.
inline Matrix3d Rot3(double psi) {
  Matrix3d r = Matrix3d::Identity();
  r.topLeftCorner<2, 2>() = Rot2(psi);
  return r;
}

inline bool AllFinite(const auto& m) { return m.allFinite(); }

}  // namespace shoal
