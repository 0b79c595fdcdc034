// SPDX-License-Identifier: Apache-2.0
#pragma once
// Robust term of the DANNC law (paper eq. 23–24).

#include <algorithm>
#include <cmath>

#include "model/types.hpp"

namespace shoal {

/// u_R = S² BᵀPe / (S ‖BᵀPe‖ + max(e^{−t}, floor))                   (eq. 23)
/// S_dot = Γ_S ‖eᵀPB‖, S ∈ [0, S_max]                                 (eq. 24)
///
/// Readings (docs/paper.md): the paper's B⁺ is read as Bᵀ, consistent with eq. 24.
/// Eq. 24 makes S grow without bound and eq. 23 tends to S·sign(BᵀPe) as
/// e^{−t} → 0, which chatters under sampling. shoal bounds S by S_max (the
/// scalar projection of eq. 19 reduces to a clamp for a monotone S) and keeps a
/// boundary layer: the e^{−t} term never falls below `floor`.
class RobustTerm {
 public:
  RobustTerm(double gamma_s, double s_max, double floor)
      : gamma_s_(gamma_s), s_max_(s_max), floor_(floor) {}

  /// u_R for y = BᵀPe at run time t (s).
  Vector3d Output(const Vector3d& btpe, double t_s) const {
    const double den = s_ * btpe.norm() + std::max(std::exp(-t_s), floor_);
    return (s_ * s_ / den) * btpe;
  }
  void Update(const Vector3d& btpe, double dt) {
    s_ = std::min(s_max_, s_ + gamma_s_ * btpe.norm() * dt);
  }
  double value() const { return s_; }
  void set_value(double s) { s_ = std::clamp(s, 0.0, s_max_); }
  void Reset() { s_ = 0.0; }

 private:
  double gamma_s_, s_max_, floor_;
  double s_ = 0.0;
};

}  // namespace shoal
