// SPDX-License-Identifier: Apache-2.0
#pragma once
// 3-DOF model of the BlueROV-1 in the horizontal plane (Pham et al. 2020,
// eq. 2–3 reduced by Assumption 1, eq. 9–10, 31 and 33).

#include "model/types.hpp"

namespace shoal {

/// Physical parameters of one vehicle. Defaults are the paper's BlueROV-1
/// (eq. 31, after Skaalvik 2016) and thrust limits for its thrusters.
struct VehicleParams {
  /// M = M_RB + M_A, diagonal (surge kg, sway kg, yaw kg·m²), eq. 31.
  Vector3d mass_diag{12.81, 20.01, 0.12};
  /// Linear damping D, diagonal (N·s/m, N·s/m, N·m·s), eq. 31. The paper prints
  /// the entries negative; here D is positive and the force is −D·nu_r, i.e.
  /// damping always opposes the velocity through the water.
  Vector3d damping_diag{28.27, 134.74, 0.07};
  /// Actuator limits |tau| <= tau_max per body axis (N, N, N·m). Default: the
  /// BlueROV-1 carries six Blue Robotics T100 thrusters, two pushing in surge,
  /// one in sway and three vertical (unused in 3 DOF). A T100 gives about
  /// 2.36 kgf forward and 1.82 kgf reverse at 12 V; with ~2 kgf ≈ 20 N as the
  /// symmetric usable figure: surge 2·20 = 40 N, sway 1·20 = 20 N, yaw from the
  /// two surge thrusters in differential at about 0.1 m lever arm: 2·20·0.1 = 4 N·m.
  Vector3d tau_max{40.0, 20.0, 4.0};
  /// Adds the unmodelled dynamics f_i(nu) of eq. 33.
  bool unmodelled_dynamics = true;
  /// Adds the disturbance w_i(t) of eq. 33.
  bool disturbance = true;
  /// Constant ocean current, NED (m/s). Enters through nu_r = nu − nu_c.
  Vector2d current_ned{0.0, 0.0};

  /// Throws std::invalid_argument naming the field and value when a
  /// parameter is non-finite, a mass/inertia is not positive, damping is
  /// negative or a thrust limit is not positive.
  void Validate() const;
};

/// State of one vehicle: x = (eta, nu) with eta = (x, y, psi) in NED and
/// nu = (u, v, r) in the body frame: the horizontal-plane state every model
/// has. A 6-DOF vehicle (model/bluerov2.hpp) also has the vertical and
/// attitude part below, zero for the 3-DOF model.
struct VehicleState {
  Vector3d eta = Vector3d::Zero();
  Vector3d nu = Vector3d::Zero();
  double z = 0.0;      ///< depth, NED z (m, positive down)
  double phi = 0.0;    ///< roll (rad)
  double theta = 0.0;  ///< pitch (rad)
  double w = 0.0;      ///< heave velocity, body frame (m/s)
  double p = 0.0;      ///< roll rate, body frame (rad/s)
  double q = 0.0;      ///< pitch rate, body frame (rad/s)
};

/// Rigid-body model of eq. 9 written in physical coordinates:
///   eta_dot = R(psi) nu                                   (eq. 2)
///   M nu_dot = tau + f(nu_r) + w(t) − D nu_r              (eq. 3, 9, 31, 33)
/// with nu_r = nu − nu_c, nu_c = (R(psi)ᵀ V_c, 0) the current in the body
/// frame. Coriolis terms are neglected at low speed as in the paper
/// (Assumption 1); the unmodelled f is the paper's eq. 33 surrogate.
class VehicleModel {
 public:
  /// Validates params (see VehicleParams::Validate).
  explicit VehicleModel(const VehicleParams& params);

  const VehicleParams& params() const { return params_; }

  /// Clamps each axis of a commanded force to ±tau_max. Non-finite entries
  /// become 0 (a non-finite command is invalid and produces no thrust).
  Vector3d Saturate(const Vector3d& tau_cmd) const;

  /// Unmodelled dynamics of eq. 33: f(nu) = (−0.01 u v², −0.02 u v, −0.01 r u).
  static Vector3d Unmodelled(const Vector3d& nu);
  /// Disturbance of eq. 33, w(t) = −0.1·(sin .5t cos .3t, sin .2t cos .5t,
  /// sin .1t cos .6t) (N, N, N·m).
  static Vector3d Disturbance(double t_s);

  /// Time derivative of x = (eta, nu) under the applied force tau (already
  /// saturated), at time t (s).
  Vector6d Derivative(double t_s, const Vector6d& x, const Vector3d& tau_applied) const;

  /// Advances the state by h seconds with one RK4 step, tau held constant
  /// (zero-order hold). Heading is wrapped to (−pi, pi].
  VehicleState Step(double t_s, const VehicleState& s, const Vector3d& tau_applied, double h) const;

 private:
  VehicleParams params_;
  Vector3d inv_mass_;
};

}  // namespace shoal
