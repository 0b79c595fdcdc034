// SPDX-License-Identifier: Apache-2.0
// Tests of the 3-DOF BlueROV-1 model (common/model/vehicle_model.hpp):
// damping opposes velocity (exact exponential decay), steady state tau = D·nu,
// NED kinematics, the eq. 33 terms at known points, the ocean current through
// nu_r = nu − nu_c, actuator saturation and parameter validation.

#include "model/vehicle_model.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shoal {
namespace {

using Catch::Matchers::Contains;
constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The paper's vehicle without f(nu) and w(t): a pure linear mass-damper.
VehicleParams LinearParams() {
  VehicleParams p;
  p.unmodelled_dynamics = false;
  p.disturbance = false;
  return p;
}

VehicleState Simulate(const VehicleModel& model, VehicleState s, const Vector3d& tau, double h,
                      int steps) {
  for (int k = 0; k < steps; ++k) s = model.Step(k * h, s, tau, h);
  return s;
}

TEST_CASE("Default parameters are the paper's BlueROV-1 (eq. 31)", "[vehicle]") {
  const VehicleParams p;
  CHECK(p.mass_diag == Vector3d(12.81, 20.01, 0.12));
  // Printed negative in eq. 31; stored positive, the force is −D·nu_r.
  CHECK(p.damping_diag == Vector3d(28.27, 134.74, 0.07));
  CHECK((p.tau_max.array() > 0).all());
  CHECK(p.unmodelled_dynamics);
  CHECK(p.disturbance);
  CHECK_NOTHROW(p.Validate());
}

TEST_CASE("Damping opposes velocity: free deceleration is u0·exp(-D/M t)", "[vehicle]") {
  const VehicleModel model(LinearParams());
  const VehicleParams& p = model.params();
  VehicleState s;
  s.nu = Vector3d(1.0, 0.5, 0.2);
  const double h = 0.001;
  const int steps = 2000;  // 2 s
  const VehicleState end = Simulate(model, s, Vector3d::Zero(), h, steps);
  const double t = h * steps;
  for (int k = 0; k < 3; ++k) {
    INFO("axis " << k);
    const double exact = s.nu[k] * std::exp(-p.damping_diag[k] / p.mass_diag[k] * t);
    CHECK(end.nu[k] == Approx(exact).margin(1e-6));
    CHECK(std::abs(end.nu[k]) < std::abs(s.nu[k]));  // decelerates, never reverses
    CHECK(end.nu[k] > 0.0);
  }
  // The instantaneous acceleration opposes the velocity on every axis.
  Vector6d x;
  x << 0, 0, 0, 0.3, -0.4, 0.5;
  const Vector6d dx = model.Derivative(0.0, x, Vector3d::Zero());
  for (int k = 0; k < 3; ++k) CHECK(dx[3 + k] * x[3 + k] < 0.0);
  CHECK(dx[3] == Approx(-28.27 * 0.3 / 12.81));
  CHECK(dx[4] == Approx(134.74 * 0.4 / 20.01));
  CHECK(dx[5] == Approx(-0.07 * 0.5 / 0.12));
}

TEST_CASE("Steady state under constant thrust is nu = tau / D", "[vehicle]") {
  const VehicleModel model(LinearParams());
  const Vector3d tau(10.0, 5.0, 0.1);
  const Vector3d nu_ss = tau.cwiseQuotient(model.params().damping_diag);
  // At the steady state the acceleration is exactly zero.
  Vector6d x;
  x << 1.0, 2.0, 0.3, nu_ss;
  CHECK(model.Derivative(0.0, x, tau).tail<3>().norm() < 1e-14);
  // From rest it converges there (slowest time constant M/D = 0.12/0.07 ≈ 1.7 s).
  const VehicleState end = Simulate(model, VehicleState{}, tau, 0.01, 5000);
  for (int k = 0; k < 3; ++k) CHECK(end.nu[k] == Approx(nu_ss[k]).epsilon(1e-6));
}

TEST_CASE("Kinematics: eta_dot = R(psi) nu in NED", "[vehicle]") {
  const VehicleModel model(LinearParams());
  const double d_u = model.params().damping_diag[0];
  SECTION("heading east (psi = pi/2) at u = 1 moves east") {
    Vector6d x;
    x << 0, 0, kPi / 2, 1.0, 0, 0;
    const Vector6d dx = model.Derivative(0.0, x, Vector3d::Zero());
    CHECK(dx[0] == Approx(0.0).margin(1e-15));
    CHECK(dx[1] == Approx(1.0));
    CHECK(dx[2] == 0.0);
    // Thrust balancing the damping holds u = 1: one second later, 1 m east.
    VehicleState s;
    s.eta = Vector3d(0, 0, kPi / 2);
    s.nu = Vector3d(1, 0, 0);
    const VehicleState end = Simulate(model, s, Vector3d(d_u, 0, 0), 0.01, 100);
    CHECK(end.eta[0] == Approx(0.0).margin(1e-12));
    CHECK(end.eta[1] == Approx(1.0).epsilon(1e-12));
    CHECK(end.eta[2] == Approx(kPi / 2));
    CHECK(end.nu[0] == Approx(1.0).epsilon(1e-12));
  }
  SECTION("heading north, surge goes north and sway goes east (starboard)") {
    Vector6d x;
    x << 0, 0, 0, 0.5, 0.25, 0;
    const Vector6d dx = model.Derivative(0.0, x, Vector3d::Zero());
    CHECK(dx[0] == Approx(0.5));
    CHECK(dx[1] == Approx(0.25));
  }
  SECTION("yaw rate turns the heading clockwise and the heading is wrapped") {
    VehicleState s;
    s.eta = Vector3d(0, 0, kPi - 0.01);
    s.nu = Vector3d(0, 0, 1.0);
    const double tau_r = model.params().damping_diag[2];  // holds r = 1
    const VehicleState end = Simulate(model, s, Vector3d(0, 0, tau_r), 0.01, 2);
    CHECK(end.eta[2] == Approx(-kPi + 0.01).margin(1e-9));
  }
}

TEST_CASE("Unmodelled dynamics and disturbance of eq. 33 at known points", "[vehicle][eq33]") {
  // f(nu) = (−0.01 u v², −0.02 u v, −0.01 r u)
  const Vector3d f = VehicleModel::Unmodelled(Vector3d(2.0, 3.0, 0.5));
  CHECK(f[0] == Approx(-0.18));
  CHECK(f[1] == Approx(-0.12));
  CHECK(f[2] == Approx(-0.01));
  CHECK(VehicleModel::Unmodelled(Vector3d::Zero()).norm() == 0.0);
  // w(t) = −0.1·(sin .5t cos .3t, sin .2t cos .5t, sin .1t cos .6t)
  CHECK(VehicleModel::Disturbance(0.0).norm() == 0.0);
  const Vector3d w1 = VehicleModel::Disturbance(1.0);
  CHECK(w1[0] == Approx(-0.0458012710847292).epsilon(1e-12));
  CHECK(w1[1] == Approx(-0.017434874028817576).epsilon(1e-12));
  CHECK(w1[2] == Approx(-0.008239607431674404).epsilon(1e-12));
  const Vector3d w10 = VehicleModel::Disturbance(10.0);
  CHECK(w10[0] == Approx(-0.09493278367245317).epsilon(1e-12));
  CHECK(w10[1] == Approx(-0.025793329532946094).epsilon(1e-12));
  CHECK(w10[2] == Approx(-0.08079554366909639).epsilon(1e-12));
  // Bounded by 0.1 on every axis.
  for (double t = 0.0; t < 200.0; t += 0.37)
    CHECK(VehicleModel::Disturbance(t).cwiseAbs().maxCoeff() <= 0.1);
}

TEST_CASE("Derivative adds f(nu) and w(t) when enabled", "[vehicle][eq33]") {
  const VehicleParams p;  // both enabled
  const VehicleModel model(p);
  Vector6d x;
  x << 1, 2, 0.4, 0.3, -0.2, 0.1;
  const Vector3d tau(5, -3, 0.2);
  const double t = 7.5;
  const Vector3d nu = x.tail<3>();
  const Vector3d force = tau - p.damping_diag.cwiseProduct(nu) + VehicleModel::Unmodelled(nu) +
                         VehicleModel::Disturbance(t);
  const Vector6d dx = model.Derivative(t, x, tau);
  for (int k = 0; k < 3; ++k) CHECK(dx[3 + k] == Approx(force[k] / p.mass_diag[k]).epsilon(1e-14));
  CHECK((dx.head<3>() - Rot3(0.4) * nu).norm() < 1e-15);
}

TEST_CASE("Ocean current: damping pushes a still vehicle along with the water",
          "[vehicle][current]") {
  VehicleParams p = LinearParams();
  p.current_ned = Vector2d(0.1, 0.0);  // 0.1 m/s towards north
  const VehicleModel model(p);
  SECTION("heading north: surge force along the current") {
    Vector6d x = Vector6d::Zero();
    const Vector6d dx = model.Derivative(0.0, x, Vector3d::Zero());
    CHECK(dx[3] == Approx(p.damping_diag[0] * 0.1 / p.mass_diag[0]));
    CHECK(dx[4] == Approx(0.0).margin(1e-15));
    CHECK(dx[5] == 0.0);
    const VehicleState end = Simulate(model, VehicleState{}, Vector3d::Zero(), 0.01, 2000);
    CHECK(end.nu[0] == Approx(0.1).epsilon(1e-6));
    CHECK(end.nu[1] == Approx(0.0).margin(1e-9));
    CHECK(end.eta[0] > 1.5);  // drifted north with the water
  }
  SECTION("heading east: the current enters as sway, NED velocity still approaches it") {
    VehicleState s;
    s.eta = Vector3d(0, 0, kPi / 2);
    Vector6d x;
    x << s.eta, s.nu;
    const Vector6d dx = model.Derivative(0.0, x, Vector3d::Zero());
    // North is port when heading east: sway (starboard positive) is pushed negative.
    CHECK(dx[3] == Approx(0.0).margin(1e-15));
    CHECK(dx[4] < 0.0);
    const VehicleState end = Simulate(model, s, Vector3d::Zero(), 0.01, 2000);
    const Vector2d v_n = Rot2(end.eta[2]) * end.nu.head<2>();
    CHECK(v_n.x() == Approx(0.1).epsilon(1e-6));
    CHECK(v_n.y() == Approx(0.0).margin(1e-9));
    CHECK(end.eta[2] == Approx(kPi / 2));  // irrotational current: no yaw
  }
  SECTION("moving with the water feels no damping") {
    Vector6d x;
    x << 0, 0, 0, 0.1, 0, 0;
    CHECK(model.Derivative(0.0, x, Vector3d::Zero()).tail<3>().norm() < 1e-15);
  }
}

TEST_CASE("Saturate clamps each axis to tau_max and maps non-finite to 0", "[vehicle][saturate]") {
  const VehicleModel model{VehicleParams{}};  // tau_max = (40, 20, 4)
  CHECK(model.Saturate(Vector3d(100.0, -30.0, 2.0)) == Vector3d(40.0, -20.0, 2.0));
  CHECK(model.Saturate(Vector3d(-100.0, 30.0, -5.0)) == Vector3d(-40.0, 20.0, -4.0));
  CHECK(model.Saturate(Vector3d(40.0, -20.0, 4.0)) == Vector3d(40.0, -20.0, 4.0));
  CHECK(model.Saturate(Vector3d(1.5, -2.5, 0.5)) == Vector3d(1.5, -2.5, 0.5));
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(model.Saturate(Vector3d(kNaN, 5.0, kNaN)) == Vector3d(0.0, 5.0, 0.0));
  CHECK(model.Saturate(Vector3d(inf, -inf, 1.0)) == Vector3d(0.0, 0.0, 1.0));
}

TEST_CASE("VehicleParams::Validate names the bad field", "[vehicle][validate]") {
  const auto error_of = [](const VehicleParams& p) -> std::string {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  VehicleParams p;
  SECTION("non-positive mass") {
    p.mass_diag[1] = 0.0;
    CHECK_THROWS_AS(p.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(p), Contains("mass_diag"));
    p.mass_diag[1] = -3.0;
    CHECK_THAT(error_of(p), Contains("mass_diag") && Contains("-3"));
    CHECK_THROWS_AS(VehicleModel(p), std::invalid_argument);
  }
  SECTION("NaN damping") {
    p.damping_diag[2] = kNaN;
    CHECK_THROWS_AS(p.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(p), Contains("damping_diag"));
  }
  SECTION("negative damping") {
    p.damping_diag[0] = -1.0;
    CHECK_THAT(error_of(p), Contains("damping_diag"));
  }
  SECTION("zero damping is allowed (undamped axis)") {
    p.damping_diag[0] = 0.0;
    CHECK_NOTHROW(p.Validate());
  }
  SECTION("zero thrust limit") {
    p.tau_max[0] = 0.0;
    CHECK_THROWS_AS(p.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(p), Contains("tau_max"));
  }
  SECTION("non-finite current") {
    p.current_ned[1] = std::numeric_limits<double>::infinity();
    CHECK_THAT(error_of(p), Contains("current_ned"));
  }
}

}  // namespace
}  // namespace shoal
