// SPDX-License-Identifier: Apache-2.0
// Tests of the CARE solver (common/control/care.hpp): the paper's known answer
// (eq. 34, 35), the closed form of the double integrator and of the scalar
// equation, random stabilisable systems with R ≠ I, and bad input.

#include "control/care.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace shoal {
namespace {

using Eigen::MatrixXd;

/// The paper's design model (eq. 10): A = [0 I; 0 0], B = [0; M⁻¹].
void PaperSystem(MatrixXd& A, MatrixXd& B) {
  const Eigen::Vector3d m(12.81, 20.01, 0.12);
  A = MatrixXd::Zero(6, 6);
  A.topRightCorner(3, 3).setIdentity();
  B = MatrixXd::Zero(6, 3);
  B.bottomRows(3) = m.cwiseInverse().asDiagonal();
}

double Residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                const MatrixXd& P) {
  return (A.transpose() * P + P * A + Q - P * B * R.inverse() * B.transpose() * P).norm();
}

double MaxRealEigenvalue(const MatrixXd& F) {
  Eigen::EigenSolver<MatrixXd> es(F);
  REQUIRE(es.info() == Eigen::Success);
  return es.eigenvalues().real().maxCoeff();
}

double MinSymmetricEigenvalue(const MatrixXd& P) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(P);
  REQUIRE(es.info() == Eigen::Success);
  return es.eigenvalues().minCoeff();
}

TEST_CASE("CARE reproduces the paper's P (eq. 34) and K (eq. 35)", "[care][paper]") {
  MatrixXd A, B;
  PaperSystem(A, B);
  const MatrixXd Q = MatrixXd::Identity(6, 6);
  const CareResult r = SolveCare(A, B, Q);
  const MatrixXd& P = r.P;
  REQUIRE(P.rows() == 6);
  REQUIRE(P.cols() == 6);

  // The paper prints four decimals: agree to half a unit of the last digit.
  const double printed = 5e-5;
  CHECK(P(0, 0) == Approx(5.1595).margin(printed));
  CHECK(P(1, 1) == Approx(6.4047).margin(printed));
  CHECK(P(2, 2) == Approx(1.1136).margin(printed));
  CHECK(P(0, 3) == Approx(12.8100).margin(printed));
  CHECK(P(1, 4) == Approx(20.0100).margin(printed));
  CHECK(P(2, 5) == Approx(0.1200).margin(printed));
  CHECK(P(3, 3) == Approx(66.0926).margin(printed));
  CHECK(P(4, 4) == Approx(128.1578).margin(printed));
  CHECK(P(5, 5) == Approx(0.1336).margin(printed));
  // Zeros elsewhere: only the (k, k), (k, k+3), (k+3, k), (k+3, k+3) pattern.
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (i % 3 == j % 3) continue;
      INFO("P(" << i << ", " << j << ")");
      CHECK(std::abs(P(i, j)) < 1e-9);
    }
  }

  const MatrixXd K = -B.transpose() * P;
  MatrixXd K35(3, 6);
  K35 << -1, 0, 0, -5.1595, 0, 0,  //
      0, -1, 0, 0, -6.4047, 0,     //
      0, 0, -1, 0, 0, -1.1136;
  CHECK((K - K35).cwiseAbs().maxCoeff() < printed);

  CHECK(r.residual < 1e-9);
  CHECK(Residual(A, B, Q, MatrixXd::Identity(3, 3), P) < 1e-9);
  CHECK((P - P.transpose()).norm() < 1e-12 * P.norm());
  CHECK(MinSymmetricEigenvalue(P) > 0.0);
  CHECK(MaxRealEigenvalue(A - B * B.transpose() * P) < 0.0);
}

TEST_CASE("CARE matches the double-integrator closed form to machine precision", "[care]") {
  // Per axis with mass m: p12 = m, p11 = √(2m+1), p22 = m√(2m+1).
  MatrixXd A, B;
  PaperSystem(A, B);
  const CareResult r = SolveCare(A, B, MatrixXd::Identity(6, 6));
  const double masses[3] = {12.81, 20.01, 0.12};
  for (int k = 0; k < 3; ++k) {
    const double m = masses[k], root = std::sqrt(2 * m + 1);
    INFO("axis " << k);
    CHECK(r.P(k, k) == Approx(root).epsilon(1e-10));
    CHECK(r.P(k, k + 3) == Approx(m).epsilon(1e-10));
    CHECK(r.P(k + 3, k) == Approx(m).epsilon(1e-10));
    CHECK(r.P(k + 3, k + 3) == Approx(m * root).epsilon(1e-10));
  }
}

TEST_CASE("CARE scalar case: 2ap - b^2 p^2 / r + q = 0", "[care]") {
  // Stabilising root p = r (a + √(a² + b² q / r)) / b²; closed loop a − b² p / r.
  struct Case {
    double a, b, q, r;
  };
  for (const Case c : {Case{2.0, 3.0, 5.0, 0.5}, Case{-1.0, 1.0, 1.0, 1.0},
                       Case{0.0, 2.0, 4.0, 3.0}, Case{10.0, 0.1, 1.0, 1.0}}) {
    INFO("a " << c.a << " b " << c.b << " q " << c.q << " r " << c.r);
    MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
    A << c.a;
    B << c.b;
    Q << c.q;
    R << c.r;
    const double root = std::sqrt(c.a * c.a + c.b * c.b * c.q / c.r);
    const double p = c.r * (c.a + root) / (c.b * c.b);
    const CareResult res = SolveCare(A, B, Q, R);
    CHECK(res.P(0, 0) == Approx(p).epsilon(1e-10));
    CHECK(res.P(0, 0) > 0.0);
    CHECK(c.a - c.b * c.b * res.P(0, 0) / c.r == Approx(-root).epsilon(1e-10));
  }
}

TEST_CASE("CARE solves random stabilisable systems with R != I", "[care]") {
  std::mt19937 rng(1732);  // the paper's page number, as a fixed seed
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto random = [&](int rows, int cols) {
    MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) m(i, j) = gauss(rng);
    return m;
  };
  int unstable_open_loop = 0;
  for (int trial = 0; trial < 20; ++trial) {
    INFO("trial " << trial);
    const int n = 4, m = 2;
    const MatrixXd A = random(n, n);
    const MatrixXd B = random(n, m);
    const MatrixXd Lq = random(n, n), Lr = random(m, m);
    const MatrixXd Q = Lq * Lq.transpose() + 0.1 * MatrixXd::Identity(n, n);
    const MatrixXd R = Lr * Lr.transpose() + 0.5 * MatrixXd::Identity(m, m);
    if (MaxRealEigenvalue(A) > 0.0) ++unstable_open_loop;

    const CareResult res = SolveCare(A, B, Q, R);
    const MatrixXd& P = res.P;
    CHECK(Residual(A, B, Q, R, P) < 1e-8);
    CHECK(res.residual < 1e-8);
    CHECK((P - P.transpose()).norm() < 1e-10 * P.norm());
    CHECK(MinSymmetricEigenvalue(P) > 0.0);
    CHECK(MaxRealEigenvalue(A - B * R.inverse() * B.transpose() * P) < 0.0);
  }
  CHECK(unstable_open_loop > 0);  // the sample includes genuinely unstable plants
}

TEST_CASE("CARE with R = I overload equals the general form", "[care]") {
  MatrixXd A, B;
  PaperSystem(A, B);
  const MatrixXd Q = MatrixXd::Identity(6, 6);
  const CareResult a = SolveCare(A, B, Q);
  const CareResult b = SolveCare(A, B, Q, MatrixXd::Identity(3, 3));
  CHECK((a.P - b.P).norm() < 1e-12);
}

TEST_CASE("CARE rejects mismatched sizes and non-finite input", "[care][bad-input]") {
  MatrixXd A, B;
  PaperSystem(A, B);
  const MatrixXd Q = MatrixXd::Identity(6, 6);
  const MatrixXd R = MatrixXd::Identity(3, 3);
  CHECK_THROWS_AS(SolveCare(MatrixXd::Zero(6, 5), B, Q, R), std::invalid_argument);
  CHECK_THROWS_AS(SolveCare(A, MatrixXd::Zero(5, 3), Q, R), std::invalid_argument);
  CHECK_THROWS_AS(SolveCare(A, B, MatrixXd::Identity(5, 5), R), std::invalid_argument);
  CHECK_THROWS_AS(SolveCare(A, B, Q, MatrixXd::Identity(2, 2)), std::invalid_argument);
  CHECK_THROWS_AS(SolveCare(MatrixXd(0, 0), MatrixXd(0, 0), MatrixXd(0, 0)), std::invalid_argument);
  CHECK_THROWS_WITH(SolveCare(A, MatrixXd::Zero(5, 3), Q, R), Catch::Matchers::Contains("B 5x3"));

  MatrixXd bad = A;
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(SolveCare(bad, B, Q, R), std::invalid_argument);
  MatrixXd bad_q = Q;
  bad_q(0, 0) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(SolveCare(A, B, bad_q, R), std::invalid_argument);
  MatrixXd bad_b = B;
  bad_b(4, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(SolveCare(A, bad_b, Q, R), std::invalid_argument);
}

TEST_CASE("CARE throws when the Hamiltonian has imaginary-axis eigenvalues", "[care][bad-input]") {
  // A = 0, B = 0, Q = 1: H = [0 0; −1 0] is singular (eigenvalues 0, 0).
  MatrixXd A(1, 1), B(1, 1), Q(1, 1);
  A << 0.0;
  B << 0.0;
  Q << 1.0;
  CHECK_THROWS_AS(SolveCare(A, B, Q), std::runtime_error);
}

}  // namespace
}  // namespace shoal

TEST_CASE("CARE throws for an uncontrollable unstable mode (no stabilising solution)",
          "[care][bad-input]") {
  // A = [1], B = [0]: the equation has the solution P = −1/2, but it does not
  // stabilise A − B Bᵀ P = 1.
  const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(1, 1, 1.0);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(1, 1);
  CHECK_THROWS_WITH(shoal::SolveCare(A, B, Q), Catch::Matchers::Contains("stabilis"));
  // The same inside a larger system: diag(1, −2) with only the stable mode actuated.
  Eigen::MatrixXd A2 = Eigen::MatrixXd::Zero(2, 2);
  A2(0, 0) = 1.0;
  A2(1, 1) = -2.0;
  Eigen::MatrixXd B2 = Eigen::MatrixXd::Zero(2, 1);
  B2(1, 0) = 1.0;
  CHECK_THROWS_AS(shoal::SolveCare(A2, B2, Eigen::MatrixXd::Identity(2, 2)), std::runtime_error);
}
