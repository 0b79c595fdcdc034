// SPDX-License-Identifier: Apache-2.0
#pragma once
// 6-DOF model of the Blue Robotics BlueROV2 Heavy (8 thrusters) after Fossen's
// vectorial equations [Fossen 2021] with the parameter set of [von Benzon 2022],
// and its thrust allocation.
//
// [Fossen 2021]  T. I. Fossen, Handbook of Marine Craft Hydrodynamics and Motion
//                Control, 2nd ed., Wiley, 2021.
// [von Benzon 2022]  M. von Benzon, F. F. Sørensen, E. Uth, J. Jouffroy, J. Liniger,
//                S. Pedersen, "An Open-Source Benchmark Simulator: Control of a
//                BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10(12), 1898, 2022,
//                Table A1 (BlueROV2 Heavy).
//
// Frames and notation (SNAME): NED is a local North-East-Down frame (z positive
// down, metres). The body frame b has its origin CO at the centre of gravity of
// [von Benzon 2022], x forward, y starboard, z down.
//   eta = (x, y, z, phi, theta, psi): position of CO in NED (m) and ZYX Euler
//         angles roll, pitch, yaw (rad).
//   nu  = (u, v, w, p, q, r): linear (m/s) and angular (rad/s) velocity of b
//         relative to NED, expressed in b.
//   tau = (X, Y, Z, K, M, N): generalised force on b about CO, in b (N, N·m).

#include <Eigen/Core>

#include "model/types.hpp"

namespace shoal {

using Vector8d = Eigen::Matrix<double, 8, 1>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix38d = Eigen::Matrix<double, 3, 8>;
using Matrix68d = Eigen::Matrix<double, 6, 8>;
using Matrix86d = Eigen::Matrix<double, 8, 6>;

/// Thruster positions r_k (columns, metres, body frame, from CO) of the Heavy
/// layout, [von Benzon 2022] Table A1: r_k = R_z(alpha_k)·r_0 with
/// r_0 = (0.156, 0.111, 0.085) for the horizontal thrusters T1..T4
/// (alpha = 0, 5.05, 1.91, pi) and r_0 = (0.120, 0.218, 0) for the vertical
/// ones T5..T8 (alpha = 0, 4.15, 1.01, pi). Evaluated, this is
///   T1 (+0.156, +0.111, 0.085) front right    T5 (+0.120, +0.218, 0)
///   T2 (+0.156, −0.111, 0.085) front left     T6 (+0.120, −0.218, 0)
///   T3 (−0.156, +0.111, 0.085) rear right     T7 (−0.120, +0.218, 0)
///   T4 (−0.156, −0.111, 0.085) rear left      T8 (−0.120, −0.218, 0)
/// (the rotations, with alpha rounded to two decimals in the paper, reproduce
/// the ± pattern to < 1.5 mm; the exact ± values are stored). The horizontal
/// thrusters sit 8.5 cm below CO.
Matrix38d Bluerov2HeavyThrusterPositions();

/// Unit thrust directions d_k (columns, body frame) of the Heavy layout: the
/// direction a positive (forward-rated) thrust pushes the vehicle.
/// Horizontal, [von Benzon 2022] Table A1: d_k = R_z(beta_k)·(1, −1, 0)/√2 with
/// beta = 0, pi/2, 3pi/2, pi, i.e. T1 (1, −1), T2 (1, 1), T3 (−1, −1), T4 (−1, 1)
/// (/√2): vectored at ±45°, front pair pushing forward, rear pair backward.
/// How it was read: one public transcription of the table prints beta_3 = 3pi/4,
/// which would turn T3 to point straight to starboard, (0, 1, 0), and break the
/// 45° symmetry of the vehicle; 3pi/2 is used.
/// Vertical T5..T8: (0, 0, −1), positive thrust pushes up, as in the public
/// implementations of [von Benzon 2022] (the paper's sign could not be checked).
Matrix38d Bluerov2HeavyThrusterDirections();

/// Physical parameters of the BlueROV2 Heavy. Defaults: [von Benzon 2022]
/// Table A1 (values cross-checked against several public implementations of
/// that table; the paper's own text could not be consulted), except where a
/// field says otherwise. Hydrodynamic coefficients are stored as positive
/// magnitudes: the paper's X_udot, X_u, X_u|u| … are the negatives of these.
struct Bluerov2Params {
  /// Rigid-body mass m (kg). [von Benzon 2022]: 13.5.
  double mass = 13.5;
  /// Weight W = m·g (N), acting down in NED through the CG. With the paper's
  /// g = 9.82 m/s²: 13.5·9.82 = 132.57 N.
  double weight = 13.5 * 9.82;
  /// Buoyancy B = rho·g·V (N), acting up in NED through the CB. Paper: fresh
  /// water rho = 1000 kg/m³, displaced volume V = 0.0134 m³: 131.588 N, i.e. the
  /// vehicle is 0.98 N heavy (it sinks slowly when idle).
  double buoyancy = 1000.0 * 9.82 * 0.0134;
  /// CG position r_g from CO, body frame (m). Paper: the origin is the CG, 0.
  Vector3d r_g_b{0.0, 0.0, 0.0};
  /// CB position r_b from CO, body frame (m). Paper: 1 cm above the CG (z down,
  /// so −0.01): the metacentric height BG = 0.01 m gives passive roll and pitch
  /// stability.
  Vector3d r_b_b{0.0, 0.0, -0.01};
  /// Principal moments of inertia about the CG, (Ix, Iy, Iz) (kg·m²), paper
  /// (from CAD): 0.26, 0.23, 0.37. Products of inertia are neglected.
  Vector3d inertia_diag{0.26, 0.23, 0.37};
  /// Added mass magnitudes (−X_udot, −Y_vdot, −Z_wdot, −K_pdot, −M_qdot, −N_rdot)
  /// (kg, kg, kg, kg·m², kg·m², kg·m²), paper: 6.36, 7.12, 18.68, 0.189, 0.135,
  /// 0.222. M_A = diag(added_mass) (off-diagonal terms neglected, as in the paper).
  Vector6d added_mass{6.36, 7.12, 18.68, 0.189, 0.135, 0.222};
  /// Linear damping magnitudes (−X_u, −Y_v, −Z_w, −K_p, −M_q, −N_r)
  /// (N·s/m ×3, N·m·s ×3), paper: 13.7, 0, 33.0, 0, 0.8, 0.
  Vector6d linear_damping{13.7, 0.0, 33.0, 0.0, 0.8, 0.0};
  /// Quadratic damping magnitudes (−X_u|u|, …, −N_r|r|) (N·s²/m² ×3, N·m·s² ×3),
  /// paper: 141.0, 217.0, 190.0, 1.19, 0.47, 1.5.
  Vector6d quadratic_damping{141.0, 217.0, 190.0, 1.19, 0.47, 1.5};
  /// Thruster positions from CO, body frame (m), one column per thruster.
  Matrix38d thruster_positions_b = Bluerov2HeavyThrusterPositions();
  /// Thrust directions, body frame, one column per thruster; normalised by
  /// ThrusterAllocation, so any non-zero length is accepted.
  Matrix38d thruster_directions_b = Bluerov2HeavyThrusterDirections();
  /// Largest forward (positive) thrust per thruster (N). Not from the paper
  /// (its thruster model is a normalised-voltage polynomial): Blue Robotics T200
  /// published performance data at 16 V, 5.25 kgf = 51.5 N (as quoted by
  /// several public BlueROV2 simulators; the datasheet itself was not read).
  Vector8d thrust_fwd_max = Vector8d::Constant(51.5);
  /// Largest reverse thrust magnitude per thruster (N), positive. T200 at 16 V:
  /// 4.1 kgf = 40.2 N (same source as thrust_fwd_max).
  Vector8d thrust_rev_max = Vector8d::Constant(40.2);
  /// Constant, irrotational ocean current in NED (m/s). Enters through
  /// nu_r = nu − nu_c.
  Vector3d current_ned{0.0, 0.0, 0.0};

  /// Throws std::invalid_argument naming the field and value when a parameter
  /// is non-finite, mass, weight, buoyancy or an inertia is not positive, an
  /// added mass or damping coefficient is negative, a thrust limit is not
  /// positive or a thrust direction has zero length.
  void Validate() const;
};

/// 6-DOF state: eta = (x, y, z, phi, theta, psi) in NED (m, rad), z down, ZYX
/// Euler angles; nu = (u, v, w, p, q, r) in the body frame (m/s, rad/s).
struct Vehicle6State {
  Vector6d eta = Vector6d::Zero();
  Vector6d nu = Vector6d::Zero();
};

/// Kinematic transformation eta_dot = J(eta)·nu, [Fossen 2021] eq. 2.40:
///   J(eta) = blkdiag(R_nb(Θ), T(Θ)),
/// R_nb = R_z(psi)·R_y(theta)·R_x(phi) the ZYX rotation taking body vectors to
/// NED, T(Θ) the Euler-rate matrix [1 sφtθ cφtθ; 0 cφ −sφ; 0 sφ/cθ cφ/cθ].
/// T is singular at theta = ±pi/2 (not guarded: callers keep |theta| < pi/2;
/// the restoring moment keeps the vehicle far from it in normal operation).
Matrix6d JacobianEta(const Vector6d& eta);

/// Fossen's 6-DOF equations of motion of the BlueROV2 Heavy with a constant
/// irrotational current ([Fossen 2021], equations of motion in the relative
/// velocity nu_r):
///   eta_dot = J(eta)·nu                                             (eq. 2.40)
///   M·nu_r_dot + C(nu_r)·nu_r + D(nu_r)·nu_r + g(eta) = tau
///   nu_dot = nu_r_dot + nu_c_dot,   nu_c_dot = (−S(omega)·v_c_b, 0)
/// with nu_r = nu − nu_c, nu_c = (R_nbᵀ·V_c, 0) the current in the body frame,
/// M = M_RB + M_A and C = C_RB + C_A. This is the equation
///   M_RB·nu_dot + C_RB(nu)·nu + M_A·nu_r_dot + C_A(nu_r)·nu_r + D(nu_r)·nu_r
///     + g(eta) = tau
/// rewritten in the relative velocity: for a current constant in NED,
/// d/dt(R_nbᵀ V_c) = −S(omega)·R_nbᵀ V_c, and with C_RB in its
/// linear-velocity-independent form M_RB·nu_c_dot + C_RB(nu)·nu_c = 0, so
/// M_RB·nu_dot + C_RB(nu)·nu = M_RB·nu_r_dot + C_RB(nu_r)·nu_r exactly
/// ([Fossen 2021] Property "irrotational constant current"). The rotation of
/// the current in the body frame is therefore kept, not neglected.
/// Thrust enters as tau (already allocated and saturated).
class Bluerov2Model {
 public:
  /// Validates params (see Bluerov2Params::Validate) and precomputes M and M⁻¹.
  explicit Bluerov2Model(const Bluerov2Params& params);

  const Bluerov2Params& params() const { return params_; }

  /// M = M_RB + M_A (symmetric, positive definite), with ([Fossen 2021] eq. 3.44)
  ///   M_RB = [ m·I3       −m·S(r_g) ]      I_b = I_g − m·S(r_g)²
  ///          [ m·S(r_g)    I_b      ],     (parallel-axis theorem)
  /// I_g = diag(inertia_diag) about the CG, and M_A = diag(added_mass).
  const Matrix6d& MassMatrix() const { return mass_; }

  /// C_RB(nu) in the linear-velocity-independent form ([Fossen 2021] §3.3):
  ///   C_RB = [ m·S(omega)          −m·S(omega)·S(r_g) ]
  ///          [ m·S(r_g)·S(omega)   −S(I_b·omega)      ],  omega = (p, q, r).
  /// Skew-symmetric; C_RB(nu)·nu is the rigid-body Coriolis-centripetal force.
  Matrix6d CoriolisRigidBody(const Vector6d& nu) const;
  /// C_A(nu_r) from M_A ([Fossen 2021] Thm. 3.2, the added-mass form of §6):
  ///   C_A = [ 0               −S(A11·nu1 + A12·nu2) ]
  ///         [ −S(A11·nu1 + A12·nu2)  −S(A21·nu1 + A22·nu2) ],  nu1, nu2 = linear,
  /// angular parts of nu_r. Skew-symmetric; includes the Munk moments.
  Matrix6d CoriolisAddedMass(const Vector6d& nu_r) const;
  /// C(nu_r) = C_RB(nu_r) + C_A(nu_r), skew-symmetric: nu_rᵀ·C·nu_r = 0.
  Matrix6d Coriolis(const Vector6d& nu_r) const;

  /// D(nu_r) = D_L + D_NL·|nu_r| = diag(linear_damping + quadratic_damping ∘
  /// |nu_r|), positive semi-definite; the damping force is −D(nu_r)·nu_r.
  Matrix6d Damping(const Vector6d& nu_r) const;

  /// Restoring force g(eta) (body, on the left-hand side), [Fossen 2021] eq. 4.6:
  ///   g = [ (W−B)·sθ,  −(W−B)·cθ·sφ,  −(W−B)·cθ·cφ,
  ///         −(y_g W − y_b B)·cθcφ + (z_g W − z_b B)·cθsφ,
  ///          (z_g W − z_b B)·sθ   + (x_g W − x_b B)·cθcφ,
  ///         −(x_g W − x_b B)·cθsφ − (y_g W − y_b B)·sθ ]
  /// with W acting down and B up in NED. g(eta) = J(eta)ᵀ·∂U/∂eta.
  Vector6d Restoring(const Vector6d& eta) const;

  /// Potential energy (J) of gravity and buoyancy, zero at z = 0 with the CG
  /// and CB at CO depth: U(eta) = −W·z_g_n + B·z_b_n, z_g_n = z + (R_nb·r_g)_z,
  /// z_b_n = z + (R_nb·r_b)_z (NED z down, so weight lowers U as the CG sinks).
  double PotentialEnergy(const Vector6d& eta) const;

  /// Kinetic energy T = ½·nuᵀ·M·nu (J), rigid body plus added mass.
  double KineticEnergy(const Vector6d& nu) const;

  /// Time derivative of x = (eta, nu) (12 states) under the body force tau.
  /// With no current, d/dt(T + U) = −nuᵀ·D(nu)·nu + nuᵀ·tau exactly.
  Vector12d Derivative(const Vector12d& x, const Vector6d& tau) const;

  /// One RK4 step of length h (s) with tau held (zero-order hold). phi and psi
  /// are wrapped to (−pi, pi]. Non-finite entries of tau are treated as 0 (an
  /// invalid command produces no force). No allocation, no throw.
  Vehicle6State Step(const Vehicle6State& s, const Vector6d& tau, double h) const;

 private:
  Bluerov2Params params_;
  Matrix3d inertia_b_;  // I_b about CO
  Matrix6d mass_;
  Matrix6d mass_inv_;
};

/// Thrust allocation for the 8 thrusters: tau = T·f, f the thrust of each
/// thruster (N, positive along its direction d_k).
class ThrusterAllocation {
 public:
  /// Validates params and builds T and its pseudo-inverse T⁺ (complete
  /// orthogonal decomposition, once). Throws std::invalid_argument if T does
  /// not have rank 6 (the layout cannot act in every axis).
  explicit ThrusterAllocation(const Bluerov2Params& params);

  /// Configuration matrix T (6×8), column k = (d_k; r_k × d_k), d_k normalised.
  const Matrix68d& Configuration() const { return config_; }
  /// Minimum-norm right inverse T⁺ = Tᵀ(T·Tᵀ)⁻¹ (8×6).
  const Matrix86d& PseudoInverse() const { return pinv_; }

  /// f = T⁺·tau_wanted (minimum-norm thrusts). If a thrust exceeds its limit
  /// (f_k > fwd_max_k or −f_k > rev_max_k) the whole vector is scaled by
  /// 1/max_k(ratio_k), so the largest ratio is 1 and T·f keeps the direction
  /// of tau_wanted; then each f_k is clamped to [−rev_max_k, fwd_max_k].
  /// Non-finite entries of tau_wanted are treated as 0. No allocation.
  Vector8d Allocate(const Vector6d& tau_wanted) const;

  /// Body force of thrusts f: tau = T·f.
  Vector6d Applied(const Vector8d& f) const { return config_ * f; }

  /// Per body axis k, the largest |tau_k| (N or N·m) that Allocate delivers
  /// without scaling when tau is ±|tau_k|·e_k alone: min over both signs of
  /// 1 / max_j(ratio_j(±T⁺·e_k)).
  Vector6d Capacity() const { return capacity_; }

 private:
  /// Largest thrust-to-limit ratio of f (0 for f = 0).
  double MaxRatio(const Vector8d& f) const;

  Vector8d fwd_max_;
  Vector8d rev_max_;
  Matrix68d config_;
  Matrix86d pinv_;
  Vector6d capacity_;
};

}  // namespace shoal
