// SPDX-License-Identifier: Apache-2.0
#pragma once
// Continuous-time algebraic Riccati equation (paper eq. 15).

#include <Eigen/Core>

namespace shoal {

struct CareResult {
  Eigen::MatrixXd P;    ///< stabilising solution, symmetric positive semi-definite
  double residual = 0;  ///< ‖AᵀP + PA + Q − P B R⁻¹ Bᵀ P‖_F
  int sign_iterations = 0;
  int newton_iterations = 0;
};

/// Solves AᵀP + PA + Q − P B R⁻¹ Bᵀ P = 0 (eq. 15 with R = I) for the
/// stabilising P, for any (A, B) stabilisable and (A, Q^½) detectable.
///
/// Method: the matrix sign function of the Hamiltonian
/// H = [A, −BR⁻¹Bᵀ; −Q, −Aᵀ] with determinant scaling (Roberts 1971; Byers
/// 1987) gives the stable invariant subspace, P from
/// [W12; W22 + I] P = −[W11 + I; W21] in the least-squares sense; then
/// Kleinman–Newton steps (Kleinman 1968) refine P to machine precision.
/// Throws std::invalid_argument on mismatched or non-finite inputs and
/// std::runtime_error if the iteration does not converge (no stabilising
/// solution).
CareResult SolveCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R);

/// R = I.
CareResult SolveCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q);

}  // namespace shoal
