// SPDX-License-Identifier: Apache-2.0
#include "control/care.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shoal {
namespace {

using Eigen::MatrixXd;

double Residual(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& P) {
  return (A.transpose() * P + P * A + Q - P * G * P).norm();
}

/// Solves the Lyapunov equation Fᵀ X + X F + C = 0 through its Kronecker form
/// (I ⊗ Fᵀ + Fᵀ ⊗ I) vec X = −vec C. O(n⁶): meant for the small n of a vehicle.
MatrixXd SolveLyapunov(const MatrixXd& F, const MatrixXd& C) {
  const Eigen::Index n = F.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd L = MatrixXd::Zero(n * n, n * n);
  const MatrixXd Ft = F.transpose();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      // Block (i, j) of I ⊗ Fᵀ is I(i,j)·Fᵀ; of Fᵀ ⊗ I is Fᵀ(i,j)·I.
      L.block(i * n, j * n, n, n) = I(i, j) * Ft + Ft(i, j) * I;
    }
  }
  const Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(C.data(), n * n);
  const Eigen::VectorXd x = L.fullPivLu().solve(-c);
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

}  // namespace

CareResult SolveCare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != B.cols() ||
      R.cols() != B.cols() || n == 0) {
    std::ostringstream msg;
    msg << "SolveCare: inconsistent sizes A " << A.rows() << "x" << A.cols() << ", B " << B.rows()
        << "x" << B.cols() << ", Q " << Q.rows() << "x" << Q.cols() << ", R " << R.rows() << "x"
        << R.cols();
    throw std::invalid_argument(msg.str());
  }
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite()) {
    throw std::invalid_argument("SolveCare: A, B, Q and R must be finite");
  }
  const MatrixXd Rinv = R.inverse();
  const MatrixXd G = B * Rinv * B.transpose();

  MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();

  CareResult out;
  MatrixXd Z = H;
  const double dim = static_cast<double>(2 * n);
  for (int k = 0; k < 100; ++k) {
    Eigen::PartialPivLU<MatrixXd> lu(Z);
    const double det_abs = std::abs(lu.determinant());
    if (!(det_abs > 0.0) || !std::isfinite(det_abs)) {
      throw std::runtime_error(
          "SolveCare: the Hamiltonian has eigenvalues on the imaginary axis (no stabilising "
          "solution)");
    }
    const double c = std::pow(det_abs, -1.0 / dim);  // determinant scaling
    const MatrixXd Zn = 0.5 * (c * Z + lu.inverse() / c);
    const double change = (Zn - Z).norm() / std::max(1.0, Z.norm());
    Z = Zn;
    out.sign_iterations = k + 1;
    if (change < 1e-13) break;
  }
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + I;
  rhs << Z.topLeftCorner(n, n) + I, Z.bottomLeftCorner(n, n);
  MatrixXd P = lhs.colPivHouseholderQr().solve(-rhs);
  P = 0.5 * (P + P.transpose());

  // Kleinman–Newton refinement from the (stabilising) sign-function estimate.
  for (int k = 0; k < 20; ++k) {
    const MatrixXd K = Rinv * B.transpose() * P;
    const MatrixXd F = A - B * K;
    const MatrixXd Pn = SolveLyapunov(F, Q + K.transpose() * R * K);
    const double change = (Pn - P).norm() / std::max(1.0, P.norm());
    P = Pn;
    out.newton_iterations = k + 1;
    if (change < 1e-15) break;
  }

  out.residual = Residual(A, G, Q, P);
  if (!P.allFinite() || out.residual > 1e-6 * std::max(1.0, Q.norm())) {
    std::ostringstream msg;
    msg << "SolveCare: did not converge (residual " << out.residual << ")";
    throw std::runtime_error(msg.str());
  }
  // A solution of the equation is not enough: it must stabilise A − G P (an
  // uncontrollable unstable mode yields a non-stabilising solution).
  const Eigen::VectorXcd poles = (A - G * P).eigenvalues();
  const double worst = poles.real().maxCoeff();
  if (!(worst < 0.0)) {
    std::ostringstream msg;
    msg << "SolveCare: no stabilising solution ((A, B) not stabilisable: closed-loop "
           "eigenvalue with real part "
        << worst << ")";
    throw std::runtime_error(msg.str());
  }
  out.P = P;
  return out;
}

CareResult SolveCare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q) {
  return SolveCare(A, B, Q, MatrixXd::Identity(B.cols(), B.cols()));
}

}  // namespace shoal
