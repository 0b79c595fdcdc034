// SPDX-License-Identifier: Apache-2.0
#pragma once
// Consensus (formation) term of the DANNC law: error e_i (eq. 12), gain
// K = −BᵀP (eq. 13, 15) and adaptive coupling c_i (eq. 14).

#include <algorithm>

#include "control/projection.hpp"
#include "model/types.hpp"

namespace shoal {

/// State of a neighbour (or of the reference) relative to drone i, with NED
/// orientation and origin at drone i: the difference x_j − x_i that drone i
/// can form from its own heading and a camera observation. No absolute
/// position appears.
struct RelativeState {
  Vector2d p_n = Vector2d::Zero();  ///< p_j − p_i, NED axes (m)
  double psi = 0.0;                 ///< ψ_j − ψ_i, wrapped (rad)
  Vector2d v_n = Vector2d::Zero();  ///< ṗ_j − ṗ_i, NED axes (m/s)
  double r = 0.0;                   ///< r_j − r_i (rad/s)
};

/// One term of the sum in eq. 12.
struct ConsensusLink {
  double a = 1.0;                            ///< a_ij (or a_iL for the reference)
  RelativeState rel;                         ///< x_j − x_i
  Vector2d delta_j = Vector2d::Zero();       ///< δ_j, NED (m); zero for the reference
  Vector2d delta_rate_j = Vector2d::Zero();  ///< δ̇_j, NED (m/s), of a time-varying formation
};

/// Eq. 12 in the vessel-parallel (body) frame of drone i:
///   e_i = Σ_j a_ij (x_i − δ_i − (x_j − δ_j)) + a_iL (x_i − δ_i − x_L)
///       = Σ_links a (−(x_j − x_i) + δ_j − δ_i)
/// evaluated with NED-axis differences, then rotated by R(ψ_i)ᵀ: position and
/// linear-velocity parts into i's body frame (the vessel-parallel coordinates
/// of eq. 4). Heading offsets δ_ψ are zero as in the paper.
/// With a time-varying formation δ(t) (eq. 29) the velocity part carries its
/// rate: e_v = Σ a (−(v_j − v_i) + δ̇_j − δ̇_i); the rates are zero for a fixed
/// shape, and the slow passage scale is left out of them (as before).
/// Returns e = (e_x, e_y, e_ψ, e_u, e_v, e_r) (m, m, rad, m/s, m/s, rad/s).
template <typename Links>
Vector6d ConsensusError(double psi_i, const Vector2d& delta_i, const Vector2d& delta_rate_i,
                        const Links& links) {
  Vector2d ep = Vector2d::Zero(), ev = Vector2d::Zero();
  double epsi = 0.0, er = 0.0;
  const bool varying = !delta_rate_i.isZero(0.0) ||
                       std::any_of(links.begin(), links.end(), [](const ConsensusLink& l) {
                         return !l.delta_rate_j.isZero(0.0);
                       });
  for (const ConsensusLink& l : links) {
    ep += l.a * (-l.rel.p_n + l.delta_j - delta_i);
    if (varying) {
      ev += l.a * (-l.rel.v_n + l.delta_rate_j - delta_rate_i);
    } else {
      ev += l.a * (-l.rel.v_n);
    }
    epsi += l.a * (-WrapAngle(l.rel.psi));
    er += l.a * (-l.rel.r);
  }
  const Matrix2d rt = Rot2(psi_i).transpose();
  Vector6d e;
  e << rt * ep, epsi, rt * ev, er;
  return e;
}

/// Eq. 12 for a fixed formation (δ̇ = 0).
template <typename Links>
Vector6d ConsensusError(double psi_i, const Vector2d& delta_i, const Links& links) {
  return ConsensusError(psi_i, delta_i, Vector2d::Zero(), links);
}

/// Riccati-based gains of the consensus law for the double-integrator model
/// of eq. 9–10: A = [0 I; 0 0], B = [0; M⁻¹].
struct ConsensusGains {
  Matrix6d P;   ///< solution of eq. 15
  Matrix36d K;  ///< K = −BᵀP (eq. 13, 35)
  Matrix63d B;  ///< B of eq. 10
};

/// Builds A and B from the diagonal inertia M and solves eq. 15 with
/// the given Q diagonal. Throws std::invalid_argument on bad input.
ConsensusGains ComputeConsensusGains(const Vector3d& mass_diag, const Vector6d& q_diag);

/// Adaptive coupling weight (eq. 14):
///   c_dot = Γ_c · Pr(c, eᵀ P B Bᵀ P e)
/// with Pr keeping c in [c_min, c_max]; explicit Euler at the control period,
/// then clamped to the interval (discrete-time safeguard).
class AdaptiveCoupling {
 public:
  AdaptiveCoupling(double gamma, double c0, double c_min, double c_max)
      : gamma_(gamma), c0_(c0), c_min_(c_min), c_max_(c_max), c_(c0) {}
  double value() const { return c_; }
  /// btpe = BᵀPe; the driving signal is ‖BᵀPe‖² = eᵀPBBᵀPe.
  void Update(const Vector3d& btpe, double dt) {
    const double y = btpe.squaredNorm();
    c_ += gamma_ * dt * ProjectScalar(c_, y, c_min_, c_max_);
    c_ = std::clamp(c_, c_min_, c_max_);
  }
  void Reset() { c_ = c0_; }
  void set_value(double c) { c_ = std::clamp(c, c_min_, c_max_); }

 private:
  double gamma_, c0_, c_min_, c_max_, c_;
};

}  // namespace shoal
