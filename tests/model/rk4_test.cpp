// SPDX-License-Identifier: Apache-2.0
// Tests of the classical RK4 step (common/model/rk4.hpp) against exact
// solutions: exponential decay, the harmonic oscillator, and a time-dependent
// right-hand side; fourth-order convergence (halving h divides the global
// error by about 2^4 = 16).

#include "model/rk4.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>

namespace shoal {
namespace {

using Scalar1 = Eigen::Matrix<double, 1, 1>;

/// x' = −x from x(0) = 1 to t_end with step h; returns |x_h(t_end) − e^{−t_end}|.
double DecayError(double h, double t_end) {
  const auto f = [](double, const Scalar1& x) { return Scalar1(-x); };
  Scalar1 x;
  x << 1.0;
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int k = 0; k < n; ++k) x = Rk4Step(f, k * h, x, h);
  return std::abs(x[0] - std::exp(-t_end));
}

/// x'' = −ω² x, x(0) = 1, x'(0) = 0, to t_end; returns the error norm of (x, x')
/// against (cos ωt, −ω sin ωt).
double OscillatorError(double omega, double h, double t_end) {
  const auto f = [omega](double, const Eigen::Vector2d& s) {
    return Eigen::Vector2d(s[1], -omega * omega * s[0]);
  };
  Eigen::Vector2d s(1.0, 0.0);
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int k = 0; k < n; ++k) s = Rk4Step(f, k * h, s, h);
  const Eigen::Vector2d exact(std::cos(omega * t_end), -omega * std::sin(omega * t_end));
  return (s - exact).norm();
}

TEST_CASE("RK4 one step of x' = -x matches the 4th-order Taylor polynomial", "[rk4]") {
  // For a linear system RK4 multiplies by 1 + z + z²/2 + z³/6 + z⁴/24, z = −h.
  const auto f = [](double, const Scalar1& x) { return Scalar1(-x); };
  const double h = 0.1;
  Scalar1 x0;
  x0 << 2.0;
  const Scalar1 x1 = Rk4Step(f, 0.0, x0, h);
  const double z = -h;
  const double growth = 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24;
  CHECK(x1[0] == Approx(2.0 * growth).epsilon(1e-15));
  // Local error O(h^5): |growth − e^{−h}| ≈ h^5/120.
  CHECK(std::abs(growth - std::exp(-h)) == Approx(std::pow(h, 5) / 120).epsilon(0.1));
}

TEST_CASE("RK4 integrates x' = -x to 1e-6 and converges at 4th order", "[rk4]") {
  const double e1 = DecayError(0.1, 2.0);
  const double e2 = DecayError(0.05, 2.0);
  const double e3 = DecayError(0.025, 2.0);
  CHECK(e1 < 1e-6);
  CHECK(e2 < e1);
  CHECK(e1 / e2 == Approx(16.0).epsilon(0.06));
  CHECK(e2 / e3 == Approx(16.0).epsilon(0.03));
}

TEST_CASE("RK4 integrates the harmonic oscillator at 4th order", "[rk4]") {
  const double omega = 2.0;
  const double t_end = 5.0;  // a bit under two periods
  const double e1 = OscillatorError(omega, 0.02, t_end);
  const double e2 = OscillatorError(omega, 0.01, t_end);
  const double e3 = OscillatorError(omega, 0.005, t_end);
  CHECK(e1 < 1e-5);
  CHECK(e1 / e2 == Approx(16.0).epsilon(0.05));
  CHECK(e2 / e3 == Approx(16.0).epsilon(0.05));
}

TEST_CASE("RK4 uses the time argument: exact for x' = 3t^2 (cubic)", "[rk4]") {
  // RK4 reduces to Simpson's rule for x' = g(t): exact for polynomials up to
  // degree 3. x(t) = t³.
  const auto f = [](double t, const Scalar1&) { return Scalar1(3.0 * t * t); };
  Scalar1 x = Scalar1::Zero();
  const double h = 0.25;
  for (int k = 0; k < 8; ++k) x = Rk4Step(f, k * h, x, h);
  CHECK(x[0] == Approx(8.0).epsilon(1e-14));
}

TEST_CASE("RK4 with h = 0 returns the state unchanged", "[rk4]") {
  const auto f = [](double, const Eigen::Vector2d& s) { return Eigen::Vector2d(s[1], -s[0]); };
  const Eigen::Vector2d s(0.3, -0.7);
  CHECK((Rk4Step(f, 1.0, s, 0.0) - s).norm() == 0.0);
}

}  // namespace
}  // namespace shoal
