// SPDX-License-Identifier: Apache-2.0
#pragma once
// The DANNC control law for one vehicle: the composition of eq. 28,
//   u_i = u_C − u_NN − u_R + u_CA,
// with u_C = c_i K e_i (eq. 13), u_NN = Ŵᵢᵀ phi(x_i) (eq. 17),
// u_R (eq. 23) and u_CA (eq. 27), plus (beyond the paper) the per-drone
// obstacle repulsion u_OA (control/obstacle_repulsion.hpp) when enabled.
// Pure math: no I/O, no allocation in Step.

#include <span>

#include "control/collision_avoidance.hpp"
#include "control/consensus.hpp"
#include "control/neural_network.hpp"
#include "control/obstacle_repulsion.hpp"
#include "control/params.hpp"
#include "control/robust_term.hpp"

namespace shoal {

struct ControllerInput {
  double t_s = 0.0;                        ///< run time (s); enters eq. 23 through e^{−t}
  double psi = 0.0;                        ///< own heading, NED (rad)
  Vector3d nu = Vector3d::Zero();          ///< own body velocity (u, v, r)
  Vector2d delta_i = Vector2d::Zero();     ///< own (scaled) formation offset, NED (m)
  std::span<const ConsensusLink> links;    ///< neighbours and, for the leader, the reference
  std::span<const Vector2d> neighbours_b;  ///< relative positions p_j − p_i, body (m), for eq. 27
  std::span<const ObstacleObservation> obstacles;  ///< sonar contacts, body frame, for u_OA
  /// δ̇_i (NED, m/s) of a time-varying formation (eq. 29); enters the
  /// velocity part of e_i with the neighbours' δ̇_j.
  Vector2d delta_rate_i = Vector2d::Zero();
  double formation_scale = 1.0;  ///< scales the avoidance band with δ(t)
};

/// Everything one step computed, for the command and the telemetry.
struct ControlTerms {
  Vector3d tau = Vector3d::Zero();  ///< u_i, body frame (N, N, N·m), before saturation
  Vector3d u_c = Vector3d::Zero();
  Vector3d u_nn = Vector3d::Zero();
  Vector3d u_r = Vector3d::Zero();
  Vector3d u_ca = Vector3d::Zero();
  Vector3d u_oa = Vector3d::Zero();  ///< obstacle repulsion (beyond the paper)
  Vector6d e = Vector6d::Zero();     ///< consensus error e_i (eq. 12)
  double c = 0.0;                    ///< c_i after the step
  double w_norm = 0.0;               ///< ‖Ŵ_i‖_F after the step
  double s = 0.0;                    ///< S_i after the step
};

enum class StepStatus { kOk, kInvalidInput };

class DanncController {
 public:
  /// Computes the Riccati gains from mass_diag and q_diag (eq. 15). Params are
  /// validated (std::invalid_argument).
  DanncController(const ControllerParams& params, const CollisionAvoidanceParams& ca,
                  const Vector3d& mass_diag, const ObstacleRepulsionParams& oa = {});

  /// One control step over dt: outputs from the current adaptive state, then
  /// Euler updates of c_i (eq. 14), Ŵ_i (eq. 18), S_i (eq. 24). A non-finite
  /// input returns kInvalidInput with zero force and leaves the state as is.
  StepStatus Step(const ControllerInput& in, double dt, ControlTerms& out);

  const ConsensusGains& gains() const { return gains_; }
  double coupling() const { return coupling_.value(); }
  const NeuralNetworkTerm& network() const { return nn_; }
  double robust_gain() const { return robust_.value(); }
  const ControllerParams& params() const { return params_; }

  /// Restores the documented defaults: c = c0, Ŵ = 0, S = 0.
  void Reset();

 private:
  ControllerParams params_;
  CollisionAvoidanceParams ca_;
  ObstacleRepulsionParams oa_;
  ConsensusGains gains_;
  AdaptiveCoupling coupling_;
  NeuralNetworkTerm nn_;
  RobustTerm robust_;
};

}  // namespace shoal
