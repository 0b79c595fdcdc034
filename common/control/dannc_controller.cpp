// SPDX-License-Identifier: Apache-2.0
#include "control/dannc_controller.hpp"

namespace shoal {
namespace {

bool InputFinite(const ControllerInput& in) {
  if (!std::isfinite(in.t_s) || !std::isfinite(in.psi) || !in.nu.allFinite() ||
      !in.delta_i.allFinite() || !in.delta_rate_i.allFinite() ||
      !std::isfinite(in.formation_scale)) {
    return false;
  }
  for (const ConsensusLink& l : in.links) {
    if (!std::isfinite(l.a) || !l.rel.p_n.allFinite() || !std::isfinite(l.rel.psi) ||
        !l.rel.v_n.allFinite() || !std::isfinite(l.rel.r) || !l.delta_j.allFinite() ||
        !l.delta_rate_j.allFinite()) {
      return false;
    }
  }
  for (const Vector2d& p : in.neighbours_b) {
    if (!p.allFinite()) return false;
  }
  for (const ObstacleObservation& o : in.obstacles) {
    if (!o.p_io_b.allFinite() || !o.v_io_b.allFinite() || !std::isfinite(o.radius)) return false;
  }
  return true;
}

}  // namespace

DanncController::DanncController(const ControllerParams& params, const CollisionAvoidanceParams& ca,
                                 const Vector3d& mass_diag, const ObstacleRepulsionParams& oa)
    : params_((params.Validate(), params)),
      ca_((ca.Validate(), ca)),
      oa_((oa.Validate(), oa)),
      gains_(ComputeConsensusGains(mass_diag, params.q_diag)),
      coupling_(params.gamma_c, params.c0, params.c_min, params.c_max),
      nn_(params.basis, params.gamma_w, params.w_bound, params.w_epsilon),
      robust_(params.gamma_s, params.s_max, params.robust_floor) {}

void DanncController::Reset() {
  coupling_.Reset();
  nn_.Reset();
  robust_.Reset();
}

StepStatus DanncController::Step(const ControllerInput& in, double dt, ControlTerms& out) {
  if (!InputFinite(in) || !(dt > 0.0)) {
    out = ControlTerms{};
    out.c = coupling_.value();
    out.w_norm = nn_.WeightNorm();
    out.s = robust_.value();
    return StepStatus::kInvalidInput;
  }
  const Vector6d e = ConsensusError(in.psi, in.delta_i, in.delta_rate_i, in.links);
  const Vector3d btpe = gains_.B.transpose() * gains_.P * e;  // BᵀPe = −K e

  Vector6d x_nn;  // network input: pose part of e_i and own velocity
  x_nn << e.head<3>(), in.nu;

  out.e = e;
  out.u_c = coupling_.value() * (gains_.K * e);                                  // eq. 13
  out.u_nn = nn_.Output(x_nn);                                                   // eq. 17
  out.u_r = robust_.Output(btpe, in.t_s);                                        // eq. 23
  out.u_ca = CollisionAvoidanceForce(in.neighbours_b, ca_, in.formation_scale);  // eq. 27
  out.u_oa = ObstacleRepulsionForce(in.obstacles, oa_);
  out.tau = out.u_c - out.u_nn - out.u_r + out.u_ca;  // eq. 28
  if (oa_.enabled) out.tau += out.u_oa;

  coupling_.Update(btpe, dt);  // eq. 14
  nn_.Update(x_nn, btpe, dt);  // eq. 18
  robust_.Update(btpe, dt);    // eq. 24
  out.c = coupling_.value();
  out.w_norm = nn_.WeightNorm();
  out.s = robust_.value();
  return StepStatus::kOk;
}

}  // namespace shoal
