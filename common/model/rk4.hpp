// SPDX-License-Identifier: Apache-2.0
#pragma once
// Classical fixed-step fourth-order Runge–Kutta integrator.

namespace shoal {

/// One RK4 step of x_dot = f(t, x) from (t, x) over h:
///   k1 = f(t, x), k2 = f(t + h/2, x + h/2·k1), k3 = f(t + h/2, x + h/2·k2),
///   k4 = f(t + h, x + h·k3),  x(t + h) = x + h/6·(k1 + 2k2 + 2k3 + k4).
/// State is any Eigen fixed-size vector; f returns the same type.
template <typename State, typename Deriv>
State Rk4Step(const Deriv& f, double t, const State& x, double h) {
  const State k1 = f(t, x);
  const State k2 = f(t + 0.5 * h, State(x + 0.5 * h * k1));
  const State k3 = f(t + 0.5 * h, State(x + 0.5 * h * k2));
  const State k4 = f(t + h, State(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace shoal
