// SPDX-License-Identifier: Apache-2.0
#pragma once
// Plain parameter structs of the DANNC control law (Pham et al. 2020). Loaded
// from a scenario file, validated once at start-up (Validate() throws
// std::invalid_argument naming the field and value), then read-only.

#include <string>

#include "model/types.hpp"

namespace shoal {

/// Largest number of RBF neurons a controller may have (fixed capacity so the
/// control step never allocates).
inline constexpr int kMaxNeurons = 64;

enum class BasisKind { kGaussian, kLogSigmoid };

/// Basis of the neural network term (eq. 17). The paper names a log-sigmoid
/// "1/(1+e^{−κt})"; it is read as a function of the network input. Default is
/// the Gaussian RBF the paper's section 2.1.2 describes.
///   Gaussian:    phi_k(z) = exp(−‖z − c_k‖² / (2 b²)), c_k = (−1 + 2k/(s−1))·1
///   log-sigmoid: phi_k(z) = 1 / (1 + exp(−κ (z_{k mod 6} − o_k))),
///                o_k evenly spaced in [−1, 1]
/// with z = x ⊘ input_scale the network input normalised per component.
struct BasisParams {
  BasisKind kind = BasisKind::kGaussian;
  int neurons = 10;  ///< s (paper: 10)
  /// b, Gaussian width in normalised units. Broad (2) so that some neurons
  /// are active over the whole operating range, including the large errors
  /// of the initial convergence; narrow widths leave the network silent there.
  double width = 2.0;
  double kappa = 2.0;  ///< κ, log-sigmoid slope (paper: 2)
  /// Normalisation of the 6 network inputs (e_x m, e_y m, e_psi rad, u m/s,
  /// v m/s, r rad/s).
  Vector6d input_scale = (Vector6d() << 5.0, 5.0, 1.0, 0.5, 0.5, 0.5).finished();
};

struct ControllerParams {
  Vector6d q_diag = Vector6d::Ones();  ///< Q of the Riccati equation (eq. 15, paper: I)
  /// Q = diag(q_z, q_w) of the vertical Riccati design (6-DOF depth control,
  /// control/heave.hpp). Stiffer than the horizontal Q = I: with m_z = 32 kg,
  /// Q = I leaves a 5 s rise and 2 m of lag on a 5 m depth change in 40 s;
  /// (25, 1) gives k = (5, 18), a natural frequency of 0.39 rad/s.
  Vector2d heave_q{25.0, 1.0};
  BasisParams basis;

  double gamma_c = 0.002;  ///< Γ_c, coupling adaptation rate (eq. 14)
  double c0 = 1.0;         ///< initial coupling weight c_i(0)
  double c_min = 1.0;      ///< projection bounds of c_i
  double c_max = 2.0;

  double gamma_w = 5.0;  ///< Γ_W, weight adaptation rate (eq. 18)
  /// θ_M per column of Ŵ, i.e. per output axis (surge, sway, yaw) (eq. 19–21
  /// allow one bound function per column). The network must learn the damping
  /// D·ν, which the double-integrator design of eq. 9 leaves out (28.27·0.2 ≈
  /// 6 N in surge at cruise). Since |u_NN,k| ≤ θ_M,k·√(1+ε)·‖phi‖ ≤ θ_M,k·√(1.1·s),
  /// the bound also keeps the network from winding up past the thrusters:
  /// sway 5.5·√11 ≈ 18 N under the 20 N limit, surge 10·√11 ≈ 33 N under 40 N,
  /// yaw 0.3·√11 ≈ 1 N·m.
  Vector3d w_bound{10.0, 5.5, 0.3};
  double w_epsilon = 0.1;  ///< ε_θ, projection tolerance (eq. 21)

  double gamma_s = 0.01;       ///< Γ_S (eq. 24)
  double s_max = 0.5;          ///< bound on S_i (the paper's S_i is unbounded)
  double robust_floor = 0.05;  ///< lower bound on the e^{−t} term of eq. 23

  void Validate() const;
};

/// Repulsive potential between vehicles (eq. 26–27).
struct CollisionAvoidanceParams {
  bool enabled = true;
  double d_in = 4.0;   ///< m
  double d_out = 7.0;  ///< D_out, m
  double sigma = 3.0;  ///< σ_ij, m²
  /// Gain on eq. 27 (N per unit of phi). Eq. 27 as printed yields at most
  /// 1/(2√σ) ≈ 0.29 N, negligible beside the formation force; the gain makes it
  /// effective (docs/paper.md, "Readings").
  double gain = 300.0;

  void Validate() const;
};

/// Bézier obstacle detour of the reference (Algorithm 1).
struct ObstacleAvoidanceParams {
  bool enabled = true;
  double r_in = 12.0;      ///< plan a detour when an obstacle is this close to the leader, m
  double clearance = 3.3;  ///< wanted distance from every formation slot to the obstacle surface, m
  double ramp_length = 6.0;  ///< along-track length of each Bézier ramp, m
  /// Largest lateral shift of the reference a detour may take, m (at most
  /// 30). In a field of obstacles a wide formation would otherwise swing far
  /// off its track for each one; beyond this the drones' own repulsion
  /// (ObstacleRepulsionParams) keeps them clear.
  double max_shift = 30.0;

  void Validate() const;
};

/// Per-drone repulsion from obstacles (beyond the paper, whose Algorithm 1
/// moves only the reference): every drone pushes itself away from each sonar
/// contact whose surface is closer than clearance + band, so no drone comes
/// closer than `clearance` to an obstacle even where the detour cannot clear
/// the whole formation (a field of obstacles, a moving one). See
/// control/obstacle_repulsion.hpp for the law.
struct ObstacleRepulsionParams {
  bool enabled = false;    ///< off in the paper's scenarios (they have the detour only)
  double clearance = 1.0;  ///< m from the obstacle surface no drone may come closer than
  double band = 3.0;       ///< m: the force acts from clearance + band inward
  double gain =
      20.0;  ///< N at the middle of the band (it grows without bound towards the clearance)
  double damping = 40.0;  ///< N·s/m on the speed of approach inside the band

  void Validate() const;
};

/// Time-varying formation and passage capping (eq. 29–30).
struct FormationParams {
  /// Largest rate of change of the formation scale (1/s): offsets change
  /// smoothly, never by a jump.
  /// 0.02/s: 1 → 0.6 in 20 s. With world-fixed offsets the leader, 8.66 m
  /// ahead of the reference, moves back 3.5 m relative to it while shrinking;
  /// at 0.02/s that is 0.17 m/s, about the cruise speed, so it never reverses.
  double scale_rate = 0.02;
  /// The leader starts shrinking when a passage entrance is this far ahead, m.
  /// While it shrinks the leader hardly advances (it falls back in the
  /// formation), so a few metres suffice.
  double passage_lookahead = 4.0;
  /// The leader restores the formation this far past the passage exit,
  /// in addition to the formation's length behind it, m.
  double passage_exit_margin = 0.5;
  /// The leader holds its shrink decision this long after it last sensed the
  /// passage (s).
  double passage_memory_s = 5.0;
  /// How the formation is fitted to a passage's width h − Δ:
  ///   kPairwise: eq. 30 as printed, every pair ‖δ_i − δ_j‖ ≤ h − Δ (the paper);
  ///   kLateral:  only the extent across the passage axis ≤ h − Δ (any shape;
  ///              a column along the axis needs no shrinking at all).
  enum class PassageFit { kPairwise, kLateral };
  PassageFit passage_fit = PassageFit::kPairwise;

  void Validate() const;
};

}  // namespace shoal
