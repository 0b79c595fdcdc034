// SPDX-License-Identifier: Apache-2.0
#include "control/consensus.hpp"

#include <stdexcept>

#include "control/care.hpp"

namespace shoal {

ConsensusGains ComputeConsensusGains(const Vector3d& mass_diag, const Vector6d& q_diag) {
  if (!mass_diag.allFinite() || (mass_diag.array() <= 0).any()) {
    throw std::invalid_argument("ComputeConsensusGains: mass_diag must be finite and positive");
  }
  Matrix6d A = Matrix6d::Zero();
  A.topRightCorner<3, 3>().setIdentity();
  Matrix63d B = Matrix63d::Zero();
  B.bottomRows<3>() = mass_diag.cwiseInverse().asDiagonal();
  const Matrix6d Q = q_diag.asDiagonal();
  const CareResult care = SolveCare(A, B, Q);
  ConsensusGains g;
  g.P = care.P;
  g.B = B;
  g.K = -B.transpose() * g.P;
  return g;
}

}  // namespace shoal
