// SPDX-License-Identifier: Apache-2.0
// Tests of the neural-network term (common/control/neural_network.hpp): basis
// values and known points of both kinds, the bounded update (eq. 18–21) under
// adversarial input, and the sign of the update direction.

#include "control/neural_network.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

namespace shoal {
namespace {

TEST_CASE("Gaussian basis: size s, 0 < phi <= 1, 1 at a centre", "[nn][basis]") {
  BasisParams p;  // Gaussian, s = 10, b = 2
  const Basis basis(p);
  CHECK(basis.size() == 10);
  std::mt19937 rng(17);
  std::normal_distribution<double> g(0.0, 2.0);
  NeuronVector phi;
  for (int trial = 0; trial < 1000; ++trial) {
    Vector6d x;
    for (int k = 0; k < 6; ++k) x[k] = g(rng) * p.input_scale[k];
    basis.Evaluate(x, phi);
    REQUIRE(phi.size() == 10);
    REQUIRE(phi.minCoeff() > 0.0);
    REQUIRE(phi.maxCoeff() <= 1.0);
  }
  // Centre k is c_k·1 in normalised units, c_k = −1 + 2k/(s − 1).
  for (int k : {0, 4, 9}) {
    const double c = -1.0 + 2.0 * k / 9.0;
    const Vector6d x = c * p.input_scale;
    basis.Evaluate(x, phi);
    INFO("neuron " << k);
    CHECK(phi[k] == Approx(1.0).epsilon(1e-15));
    // Its neighbour is one spacing 2/9 away on all six inputs.
    const int j = k == 9 ? 8 : k + 1;
    const double span = 2.0 / 9.0;
    CHECK(phi[j] == Approx(std::exp(-6.0 * span * span / (2.0 * 2.0 * 2.0))).epsilon(1e-14));
  }
  // One neuron: centred at 0.
  BasisParams one = p;
  one.neurons = 1;
  Basis(one).Evaluate(Vector6d::Zero(), phi);
  REQUIRE(phi.size() == 1);
  CHECK(phi[0] == 1.0);
}

TEST_CASE("Log-sigmoid basis: 0.5 at its offset, logistic slope kappa", "[nn][basis]") {
  BasisParams p;
  p.kind = BasisKind::kLogSigmoid;
  p.kappa = 2.0;
  const Basis basis(p);
  NeuronVector phi;
  // Neuron 3 reads input 3 (k mod 6) with offset o_3 = −1 + 2·3/9 = −1/3.
  Vector6d x = Vector6d::Zero();
  x[3] = (-1.0 / 3.0) * p.input_scale[3];
  basis.Evaluate(x, phi);
  REQUIRE(phi.size() == 10);
  CHECK(phi[3] == Approx(0.5).epsilon(1e-15));
  // Neuron 7 reads input 1 (7 mod 6) with offset o_7 = −1 + 14/9 = 5/9.
  x[1] = 1.0 * p.input_scale[1];
  basis.Evaluate(x, phi);
  CHECK(phi[7] == Approx(1.0 / (1.0 + std::exp(-2.0 * (1.0 - 5.0 / 9.0)))).epsilon(1e-14));
  // Values strictly inside (0, 1) over the operating range.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 1000; ++trial) {
    Vector6d z;
    for (int k = 0; k < 6; ++k) z[k] = u(rng) * p.input_scale[k];
    basis.Evaluate(z, phi);
    REQUIRE(phi.minCoeff() > 0.0);
    REQUIRE(phi.maxCoeff() < 1.0);
  }
}

TEST_CASE("NeuralNetworkTerm output is W^T phi(x)", "[nn]") {
  const BasisParams bp;
  NeuralNetworkTerm nn(bp, 5.0, Vector3d(10.0, 5.5, 0.3), 0.1);
  REQUIRE(nn.weights().rows() == 10);
  REQUIRE(nn.weights().cols() == 3);
  CHECK(nn.WeightNorm() == 0.0);
  const Vector6d x = (Vector6d() << 1.0, -2.0, 0.3, 0.1, 0.05, -0.2).finished();
  CHECK(nn.Output(x).norm() == 0.0);

  WeightMatrix w(10, 3);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 3; ++j) w(i, j) = 0.1 * (i + 1) - 0.2 * j;
  nn.set_weights(w);
  NeuronVector phi;
  Basis(bp).Evaluate(x, phi);
  const Vector3d expected = w.transpose() * phi;
  CHECK((nn.Output(x) - expected).norm() < 1e-14);
  CHECK(nn.WeightNorm() == Approx(w.norm()));
  nn.Reset();
  CHECK(nn.WeightNorm() == 0.0);
}

TEST_CASE("NeuralNetworkTerm weights stay bounded under adversarial input", "[nn][eq21]") {
  const BasisParams bp;
  const Vector3d theta_m(10.0, 5.5, 0.3);
  NeuralNetworkTerm nn(bp, 5.0, theta_m, 0.1);
  const double frobenius_bound =
      std::sqrt(std::pow(nn.bound(0).OuterRadius(), 2) + std::pow(nn.bound(1).OuterRadius(), 2) +
                std::pow(nn.bound(2).OuterRadius(), 2));
  CHECK(nn.bound(1).OuterRadius() == Approx(5.5 * std::sqrt(1.1)));

  std::mt19937 rng(2020);
  std::normal_distribution<double> gx(0.0, 2.0);
  std::uniform_real_distribution<double> gy(-1000.0, 1000.0);
  const double dt = 0.01;
  double largest[3] = {0, 0, 0};
  for (int step = 0; step < 100000; ++step) {
    Vector6d x;
    for (int k = 0; k < 6; ++k) x[k] = gx(rng) * bp.input_scale[k];
    const Vector3d btpe(gy(rng), gy(rng), gy(rng));
    nn.Update(x, btpe, dt);
    for (int j = 0; j < 3; ++j) {
      const double n = nn.weights().col(j).norm();
      largest[j] = std::max(largest[j], n);
      if (!(n <= nn.bound(j).OuterRadius() + 1e-9)) {
        FAIL("step " << step << " column " << j << " norm " << n << " > "
                     << nn.bound(j).OuterRadius());
      }
    }
    if (!(nn.WeightNorm() <= frobenius_bound + 1e-9)) FAIL("step " << step << " Frobenius");
  }
  // The drive was strong enough to push every column to its bound.
  for (int j = 0; j < 3; ++j) CHECK(largest[j] > 0.9 * nn.bound(j).OuterRadius());
  CHECK(nn.weights().allFinite());
  // Hence |u_NN,k| ≤ θ_M,k·√(1+ε)·‖phi‖ ≤ θ_M,k·√(1+ε)·√s.
  const Vector6d x = Vector6d::Zero();
  const Vector3d u = nn.Output(x);
  for (int j = 0; j < 3; ++j)
    CHECK(std::abs(u[j]) <= nn.bound(j).OuterRadius() * std::sqrt(10.0) + 1e-9);
}

TEST_CASE("NeuralNetworkTerm update direction: positive B^T P e raises u_NN", "[nn][eq18]") {
  // u = u_C − u_NN − …, and u_C = −c·BᵀPe: a positive BᵀPe calls for less
  // force, so the network must learn a larger u_NN on that axis.
  const BasisParams bp;
  NeuralNetworkTerm nn(bp, 5.0, Vector3d(10.0, 5.5, 0.3), 0.1);
  const Vector6d x = (Vector6d() << 0.5, -0.5, 0.1, 0.2, 0.0, 0.0).finished();
  const Vector3d btpe(2.0, 0.0, 0.0);
  double prev = nn.Output(x)[0];
  for (int step = 0; step < 2000; ++step) {
    nn.Update(x, btpe, 0.01);
    const Vector3d u = nn.Output(x);
    REQUIRE(u[0] >= prev);
    REQUIRE(u[1] == 0.0);
    REQUIRE(u[2] == 0.0);
    prev = u[0];
  }
  // First step is exactly Γ·dt·‖phi‖²·btpe_x (the weights start inside the ball).
  NeuralNetworkTerm fresh(bp, 5.0, Vector3d(10.0, 5.5, 0.3), 0.1);
  fresh.Update(x, btpe, 0.01);
  NeuronVector phi;
  Basis(bp).Evaluate(x, phi);
  CHECK(fresh.Output(x)[0] == Approx(5.0 * 0.01 * phi.squaredNorm() * 2.0).epsilon(1e-13));
  // Converges to the column bound along phi: u_NN,x → θ_M√(1+ε)·‖phi‖.
  CHECK(prev > 0.0);
  CHECK(prev == Approx(nn.bound(0).OuterRadius() * phi.norm()).epsilon(1e-3));
  CHECK(prev <= nn.bound(0).OuterRadius() * phi.norm() + 1e-9);
  // A negative drive lowers it again; zero drive leaves the weights alone.
  const WeightMatrix w = nn.weights();
  nn.Update(x, Vector3d::Zero(), 0.01);
  CHECK(nn.weights() == w);
  nn.Update(x, -btpe, 0.01);
  CHECK(nn.Output(x)[0] < prev);
}

}  // namespace
}  // namespace shoal
