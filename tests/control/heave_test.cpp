// SPDX-License-Identifier: Apache-2.0
// Tests of the depth (heave) control of a 6-DOF vehicle (control/heave.hpp):
// the closed-form Riccati gains (they solve the ARE), the vertical
// consensus error and force, the reference's depth profile, and in closed
// loop on the 6-DOF BlueROV2 Heavy that a commanded depth is reached.

#include "control/heave.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "model/bluerov2.hpp"

namespace shoal {
namespace {

TEST_CASE("Heave gains are the LQR gains of the vertical double integrator", "[heave]") {
  const double m = 32.18;
  for (const auto& [qz, qw] : {std::pair{1.0, 1.0}, std::pair{25.0, 1.0}, std::pair{4.0, 9.0}}) {
    const HeaveGains k = ComputeHeaveGains(m, qz, qw);
    // P from the closed form solves AᵀP + PA − PBBᵀP + Q = 0 (B = (0, 1/m)).
    const double p2 = m * std::sqrt(qz), p3 = m * std::sqrt(2.0 * m * std::sqrt(qz) + qw);
    const double p1 = p2 * p3 / (m * m);
    Eigen::Matrix2d P, A, Q;
    P << p1, p2, p2, p3;
    A << 0, 1, 0, 0;
    Q << qz, 0, 0, qw;
    Eigen::Vector2d B(0.0, 1.0 / m);
    const Eigen::Matrix2d res = A.transpose() * P + P * A - P * B * B.transpose() * P + Q;
    INFO("q = " << qz << ", " << qw);
    CHECK(res.cwiseAbs().maxCoeff() < 1e-9);
    CHECK(k.k_z == Approx(p2 / m).epsilon(1e-12));
    CHECK(k.k_w == Approx(p3 / m).epsilon(1e-12));
  }
  // The documented numbers: Q = I gives (1, 8.09); (25, 1) gives (5, 17.97).
  CHECK(ComputeHeaveGains(m, 1, 1).k_w == Approx(8.0852).epsilon(1e-4));
  CHECK(ComputeHeaveGains(m, 25, 1).k_z == Approx(5.0));
  CHECK(ComputeHeaveGains(m, 25, 1).k_w == Approx(17.966).epsilon(1e-4));
}

TEST_CASE("Heave force: consensus error, gains and the buoyancy feed-forward", "[heave]") {
  const HeaveGains k{5.0, 18.0};
  // In formation (z_j − z_i = δz_j − δz_i) and at rest: only −(W − B).
  std::array<HeaveLink, 2> in_formation{HeaveLink{1.0, 1.0, 0.0, 1.0},
                                        HeaveLink{1.0, -2.0, 0.0, -2.0}};
  HeaveOutput h = HeaveForce(0.0, in_formation, k, 0.98);
  CHECK(h.e_z == Approx(0.0).margin(1e-15));
  CHECK(h.tau_z == Approx(-0.98));
  // The reference 2 m deeper (z down) and sinking at 0.1 m/s: e_z = −2,
  // e_w = −0.1, so Z = 5·2 + 18·0.1 − 0.98 pushes down.
  std::array<HeaveLink, 1> deeper{HeaveLink{1.0, 2.0, 0.1, 0.0}};
  h = HeaveForce(0.0, deeper, k, 0.98);
  CHECK(h.e_z == Approx(-2.0));
  CHECK(h.e_w == Approx(-0.1));
  CHECK(h.tau_z == Approx(10.0 + 1.8 - 0.98));
  // Own offset 1 m below the neighbour it keeps level with: e_z = −1 when level.
  std::array<HeaveLink, 1> level{HeaveLink{1.0, 0.0, 0.0, 0.0}};
  CHECK(HeaveForce(1.0, level, k, 0.0).e_z == Approx(-1.0));
  // No link at all: hover.
  CHECK(HeaveForce(0.0, {}, k, 0.98).tau_z == Approx(-0.98));
}

TEST_CASE("Depth profile: smooth changes, holds in between", "[heave]") {
  DepthProfile p;
  p.initial_m = 3.0;
  p.changes = {{80.0, 8.0, 40.0}, {150.0, 5.0, 30.0}};
  double z = 0, zr = 0;
  p.At(0.0, z, zr);
  CHECK(z == 3.0);
  CHECK(zr == 0.0);
  p.At(80.0, z, zr);
  CHECK(z == Approx(3.0));
  CHECK(zr == Approx(0.0).margin(1e-12));
  p.At(100.0, z, zr);  // half-way: s(0.5) = 0.5, rate 30/16 · 5/40
  CHECK(z == Approx(5.5));
  CHECK(zr == Approx(1.875 * 5.0 / 40.0));
  p.At(130.0, z, zr);
  CHECK(z == 8.0);
  CHECK(zr == 0.0);
  p.At(165.0, z, zr);
  CHECK(z == Approx(6.5));
  CHECK(zr < 0.0);
  p.At(1000.0, z, zr);
  CHECK(z == 5.0);
  // The rate is the derivative of the depth.
  for (double t = 79.0; t < 190.0; t += 0.37) {
    double z0, z1, r0;
    p.At(t - 1e-5, z0, r0);
    p.At(t + 1e-5, z1, r0);
    p.At(t, z, zr);
    INFO("t " << t);
    CHECK(zr == Approx((z1 - z0) / 2e-5).margin(1e-6));
  }
  // Non-finite time: the initial depth, no rate.
  p.At(std::numeric_limits<double>::quiet_NaN(), z, zr);
  CHECK(z == 3.0);
  CHECK(zr == 0.0);
}

TEST_CASE("Heave law on the 6-DOF model reaches a commanded depth", "[heave][closed_loop]") {
  const Bluerov2Params params;
  const Bluerov2Model model(params);
  const ThrusterAllocation alloc(params);
  const HeaveGains k = ComputeHeaveGains(model.MassMatrix()(2, 2), 25.0, 1.0);
  Vehicle6State s;
  s.eta[2] = 2.0;
  const double target = 6.0;
  double overshoot = 0.0;
  for (int step = 0; step < 90 * 100; ++step) {
    const double z_rate = (JacobianEta(s.eta) * s.nu)[2];
    std::array<HeaveLink, 1> ref{HeaveLink{1.0, target - s.eta[2], -z_rate, 0.0}};
    const HeaveOutput h = HeaveForce(0.0, ref, k, params.weight - params.buoyancy);
    Vector6d want = Vector6d::Zero();
    want[2] = h.tau_z;
    const Vector6d tau = alloc.Applied(alloc.Allocate(want));
    for (int j = 0; j < 10; ++j) s = model.Step(s, tau, 0.001);
    overshoot = std::max(overshoot, s.eta[2] - target);
  }
  INFO("depth after 90 s " << s.eta[2] << " m, overshoot " << overshoot << " m");
  CHECK(s.eta[2] == Approx(target).margin(0.01));
  CHECK(overshoot < 0.3);
  // Passive roll and pitch stay level in a pure dive.
  CHECK(std::abs(s.eta[3]) < 1e-6);
  CHECK(std::abs(s.eta[4]) < 1e-6);
}

}  // namespace
}  // namespace shoal
